#!/usr/bin/env bash
# A Monte Carlo over per-vehicle spread: E of the optimized platoon (N = 250) with 10% uniform
# spread in gx and gv over seeds 1..200, on 1 and 2 threads (goal: under 10 s on 2 threads),
# and the identical-vehicle E for reference. Run from the repository root.
set -euo pipefail
bin=${1:-build/platoon}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for t in 1 2; do
  start=$(date +%s%N)
  "$bin" sweep --param seed --values 1:200:200 --spread gx=0.1,gv=0.1 --n 250 --threads "$t" \
    --metrics total_abs_error --out "$tmp/t$t.csv" --json >"$tmp/t$t.json" 2>/dev/null
  end=$(date +%s%N)
  ms=$(((end - start) / 1000000))
  echo "threads=$t wall=$((ms / 1000)).$(printf '%03d' $((ms % 1000))) s"
done
cmp "$tmp/t1.csv" "$tmp/t2.csv" && echo "CSV identical for 1 and 2 threads"
python3 - "$tmp/t2.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["statistics"]["total_abs_error"]
print("E over 200 seeds: min {min:.6g}, median {median:.6g}, p95 {p95:.6g}, max {max:.6g}".format(**s))
PY
"$bin" transient --n 250 --json | python3 -c \
  'import json, sys; print("E for identical vehicles:", "%.6g" % json.load(sys.stdin)["measured"]["total_abs_error"])'
