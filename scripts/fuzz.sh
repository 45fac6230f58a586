#!/usr/bin/env bash
# Builds the libFuzzer target with clang (ASan and UBSan on) into build-fuzz and fuzzes for
# SECONDS (CI: 60; bench/fuzz.sh: an hour). A finding fails the run (fuzz/run.sh).
#   bash scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang -DPLATOON_BUILD_FUZZERS=ON \
  -DPLATOON_SANITIZE=fuzzer-no-link,address,undefined -DPLATOON_BUILD_TESTS=OFF \
  -DPLATOON_BUILD_BENCHMARKS=OFF -DPLATOON_BUILD_APP=OFF -DPLATOON_BUILD_PYTHON=OFF \
  -DPLATOON_WITH_MPI=OFF >/dev/null
cmake --build build-fuzz --target platoon_spec_fuzzer -j"$(nproc)"
bash fuzz/run.sh build-fuzz "$seconds"
