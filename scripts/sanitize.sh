#!/usr/bin/env bash
# The test suite under AddressSanitizer and UndefinedBehaviorSanitizer (with
# float-cast-overflow), in build-sanitize: platoon's own code is instrumented, -O1, and any
# report fails its test.
#   bash scripts/sanitize.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DPLATOON_SANITIZE=address,undefined,float-cast-overflow -DPLATOON_BUILD_BENCHMARKS=OFF \
  >/dev/null
cmake --build build-sanitize -j"$(nproc)"
# Not here: the report in headless chromium, the find_package consumer and the kill -9 of an
# MPI sweep, whose subjects (the page as rendered, an installed tree's CMake files, what a
# killed job leaves on disk) no sanitizer looks at; the code they run runs here in
# ReproduceTest.* and MpiSweepTest.same_bytes. The explorer's page in chromium (label browser)
# neither: its server's code runs here in ExplorerApiTest.* and ExplorerStressTest.*.
ctest --test-dir build-sanitize -j"$(nproc)" --output-on-failure -LE browser \
  -E '^(ReportBrowserTest\.|InstallTest\.|MpiSweepTest\.kill_resume$)'

