#!/usr/bin/env bash
# Runs the libFuzzer targets of a fuzz build for SECONDS each (default 60), starting from the
# seed corpus in fuzz/corpus. A finding (crash, sanitizer report, an exception other than
# std::invalid_argument) stops the run with a non-zero exit and leaves the input as
# <build>/fuzz-findings/crash-*; replay it with <build>/fuzz/platoon_spec_fuzzer FILE.
#   bash fuzz/run.sh BUILD_DIR [SECONDS]
set -euo pipefail
build=${1:?usage: fuzz/run.sh BUILD_DIR [SECONDS]}
seconds=${2:-60}
here=$(cd "$(dirname "$0")" && pwd)
corpus="$build/fuzz-corpus"   # grows while fuzzing; the repository's seeds stay as they are
findings="$build/fuzz-findings"
mkdir -p "$corpus" "$findings"
# No leak checking: a rejected input unwinds by exception, and the target keeps no state.
ASAN_OPTIONS=detect_leaks=0:${ASAN_OPTIONS:-} \
  "$build/fuzz/platoon_spec_fuzzer" -max_total_time="$seconds" -max_len=4096 -timeout=10 \
  -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$findings/" \
  "$corpus" "$here/corpus"
