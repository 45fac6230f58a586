#!/usr/bin/env bash
# The active window through the CLI, on the issue's work: the paper's leader step for 1000 s,
# sampled every 10 s at vehicles 1 and 1000, for N = 3000 (the front has not reached its end:
# the peer), 10^5 and 10^6. Reports each run's wall time (best of REPEATS) and peak memory,
# the ratios to N = 3000, and the largest difference of e_1 and e_1000 from N = 3000.
#   bash bench/large_platoons.sh [BUILD_DIR] [REPEATS]
set -euo pipefail
build=${1:-build}
repeats=${2:-5}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
for n in 3000 100000 1000000; do
  best=""
  for _ in $(seq "$repeats"); do
    rm -f "$dir/$n.csv"
    /usr/bin/time -f "%e %M" -o "$dir/time" "$build/platoon" simulate --n "$n" --t-end 1000 \
      --dt 10 --vehicles 1,1000 --out "$dir/$n.csv" > /dev/null 2>&1
    read -r wall rss < "$dir/time"
    if [[ -z "$best" ]] || awk "BEGIN{exit !($wall < $best)}"; then best=$wall; fi
  done
  echo "$n $best $rss" >> "$dir/runs"
done
/usr/bin/python3 - "$dir" <<'PY'
import csv, sys
d = sys.argv[1]
runs = [line.split() for line in open(f"{d}/runs")]
def cols(n):
    rows = list(csv.reader(open(f"{d}/{n}.csv")))
    return [[float(x) for x in r[1:]] for r in rows[1:]]
base = cols(3000)
t0 = float(runs[0][1])
for n, wall, rss in runs:
    diff = max(abs(a - b) for ra, rb in zip(cols(n), base) for a, b in zip(ra, rb))
    print(f"N = {int(n):>7}: {float(wall):6.3f} s ({float(wall) / t0:4.1f}x N = 3000), "
          f"peak {int(rss) / 1024:6.1f} MB, max |e - e(N = 3000)| = {diff:.1e} m")
PY
