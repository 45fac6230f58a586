#!/usr/bin/env bash
# Speed-up of `platoon sweep` from 1 to 2 threads on the paper's friction study
# (Fig. sensitivityToFric: 29 points, N = 1200, E to 1e-6). Run from the repository root.
set -euo pipefail
bin=${1:-build/platoon}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for t in 1 2; do
  start=$(date +%s%N)
  "$bin" sweep --param friction --values 1.4:2.8:29 --n 1200 --threads "$t" \
    --metrics total_abs_error,stable --out "$tmp/t$t.csv" 2>/dev/null
  end=$(date +%s%N)
  ms=$(((end - start) / 1000000))
  echo "threads=$t wall=$((ms / 1000)).$(printf '%03d' $((ms % 1000))) s"
done
cmp "$tmp/t1.csv" "$tmp/t2.csv" && echo "CSV identical for 1 and 2 threads"
