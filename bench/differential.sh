#!/usr/bin/env bash
# The long randomized differential run against the matrix exponential (CI runs the fixed
# draws 0..39): DRAWS draws (default 2000) starting at seed OFFSET (default 1000).
#   bash bench/differential.sh [BUILD_DIR] [DRAWS] [OFFSET]
set -euo pipefail
build=${1:-build}
PLATOON_DIFFERENTIAL_DRAWS=${2:-2000} PLATOON_TEST_SEED_OFFSET=${3:-1000} \
  "$build/tests/platoon_tests" --gtest_filter='DifferentialTest.*'
