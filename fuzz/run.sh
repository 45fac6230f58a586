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
# Leaks count as findings. The resident size grows with the corpus and ASan's quarantine
# (about 900 MB after 5 minutes), hence the quarantine cap and the 4 GB limit.
ASAN_OPTIONS=quarantine_size_mb=64:${ASAN_OPTIONS:-} \
  "$build/fuzz/platoon_spec_fuzzer" -max_total_time="$seconds" -max_len=4096 -timeout=10 \
  -rss_limit_mb=4096 -print_final_stats=1 -artifact_prefix="$findings/" \
  "$corpus" "$here/corpus"
