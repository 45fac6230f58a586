#!/usr/bin/env bash
# `platoon sweep --mpi` on one machine: the speed-up of 2 ranks over 1 rank on 40 points at
# N = 600 (one thread per rank), the same for the threaded sweep as the peer, and the
# scheduling overhead per point on 1000 tiny points (N = 10). Run from the repository root
# after building with -DPLATOON_WITH_MPI=ON; as root, Open MPI needs the two variables below.
set -euo pipefail
build=${1:-build}
bin=$build/platoon
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
grid=(--param friction --values 1.4:2.8:40 --n 600 --metrics total_abs_error,stable)
wall() { python3 -c 'import json,sys; print(json.load(sys.stdin)["wall_seconds"])'; }
for t in 1 2; do
  threads[$t]=$("$bin" sweep "${grid[@]}" --threads "$t" --out "$tmp/t$t.csv" --json 2>/dev/null | wall)
done
for k in 1 2; do
  ranks[$k]=$(mpirun --oversubscribe -n "$k" "$bin" sweep --mpi "${grid[@]}" --threads 1 \
    --out "$tmp/r$k.csv" --json 2>/dev/null | wall)
done
python3 - "${threads[1]}" "${threads[2]}" "${ranks[1]}" "${ranks[2]}" <<'PY'
import sys
t1, t2, r1, r2 = map(float, sys.argv[1:])
print(f"40 points, N = 600: threads 1 {t1:.2f} s, threads 2 {t2:.2f} s (x{t1 / t2:.2f})")
print(f"                    ranks 1   {r1:.2f} s, ranks 2   {r2:.2f} s (x{r1 / r2:.2f})")
PY
for f in t2 r1 r2; do cmp "$tmp/t1.csv" "$tmp/$f.csv"; done
echo "CSV identical for threads 1, 2 and ranks 1, 2"
mpirun --oversubscribe -n 2 "$build/bench/platoon_bench_mpi_scheduling"
