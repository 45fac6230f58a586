#!/usr/bin/env bash
# The paper's platoon on two commits, in one run: builds the `platoon` command line of OLD and
# NEW (each in a git worktree of its own, Release, the platoon_cli target alone), then runs the
# same jobs with both binaries in turn, REPS times each (old, new, old, new, ...), and prints the
# median wall and CPU (user + sys) time of every job with the ratio new / old. The jobs:
#   simulate   leader step, N = 1200, t_end = 20000 s, rtol = atol = 1e-8 (bench/compare_scipy.py's
#              job; only vehicle N every 100 s is written, so that the CSV costs nothing)
#   transient  `platoon transient --n 1200` (E of the leader step to 1e-6)
#   frequency  `platoon frequency --n 20000 --threads 1` (||G_N||_inf; one thread, since the
#              machine is shared)
#   ploeg-cacc (not by default: commits with the model family) bench/bench_family.cc's job,
#              `simulate --preset ploeg-cacc`, leader step, N = 1200, t_end = 500 s,
#              rtol = atol = 1e-8
# and it checks that both commits give the same simulate CSV (byte for byte) and the same
# transient and frequency output (transient's report of its own wall time aside). Times: bash's
# `time` (wall, and CPU as user + sys, to the millisecond); on a shared machine the CPU time is
# the steadier of the two.
#
#   bash bench/compare_commits.sh [OLD [NEW]]     # defaults: 37cdcc1 (before the model family), HEAD
#   REPS=7 BUILD_ROOT=/tmp/platoon-compare bash bench/compare_commits.sh
#   JOBS="ploeg-cacc simulate" bash bench/compare_commits.sh a975b03 HEAD
#
# The binaries are kept under BUILD_ROOT by commit (a rerun builds nothing; the worktrees are
# removed once built); run from the repository.
set -euo pipefail
old=${1:-37cdcc1}
new=${2:-HEAD}
reps=${REPS:-5}
root=${BUILD_ROOT:-${TMPDIR:-/tmp}/platoon-compare}
repo=$(git rev-parse --show-toplevel)
mkdir -p "$root"

# The binary of commit $1 (built once): prints its path.
build() {
  local sha dir
  sha=$(git -C "$repo" rev-parse --short=12 "$1^{commit}")
  dir=$root/$sha
  if [[ ! -x $dir/build/platoon ]]; then
    if [[ ! -d $dir/src ]]; then
      git -C "$repo" worktree add --detach "$dir/src" "$sha" >&2
    fi
    cmake -S "$dir/src" -B "$dir/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DPLATOON_BUILD_TESTS=OFF -DPLATOON_BUILD_BENCHMARKS=OFF -DPLATOON_BUILD_PYTHON=OFF \
      -DPLATOON_WITH_MPI=OFF >&2
    cmake --build "$dir/build" -j2 --target platoon_cli >&2
    git -C "$repo" worktree remove --force "$dir/src" >&2
  fi
  echo "$dir/build/platoon"
}

old_bin=$(build "$old")
new_bin=$(build "$new")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

read -r -a jobs <<<"${JOBS:-simulate transient frequency}"
# Runs job $1 with binary $2 (outputs at the prefix $3) and appends its wall and CPU seconds
# to $4.
time_job() {
  local args out
  case $1 in
    simulate)
      args=(simulate --n 1200 --t-end 20000 --dt 100 --vehicles 1200 --rtol 1e-8 --atol 1e-8
        --out "$3.csv")
      out=/dev/null ;;
    ploeg-cacc)
      args=(simulate --preset ploeg-cacc --n 1200 --t-end 500 --dt 500 --vehicles 1200
        --rtol 1e-8 --atol 1e-8 --out "$3.csv")
      out=/dev/null ;;
    transient) args=(transient --n 1200); out=$3.txt ;;
    frequency) args=(frequency --n 20000 --threads 1); out=$3.txt ;;
    *) echo "unknown job $1 (simulate, transient, frequency, ploeg-cacc)" >&2; exit 2 ;;
  esac
  # bash's time: wall, user and sys to the millisecond (getrusage of the child).
  local TIMEFORMAT='%3R %3U %3S'
  { time "$2" "${args[@]}" >"$out" 2>/dev/null; } 2>"$tmp/time"
  awk '{ printf "%.3f %.3f\n", $1, $2 + $3 }' "$tmp/time" >>"$4"
}

for ((r = 0; r < reps; ++r)); do
  for job in "${jobs[@]}"; do
    time_job "$job" "$old_bin" "$tmp/$job.old" "$tmp/$job.old.times"
    time_job "$job" "$new_bin" "$tmp/$job.new" "$tmp/$job.new.times"
  done
done

median() {  # column $2 of file $1
  sort -g -k"$2" "$1" | awk -v k="$2" '{ v[NR] = $k } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}
echo "old $old ($(git -C "$repo" rev-parse --short "$old^{commit}")), new $new ($(git -C "$repo" rev-parse --short "$new^{commit}")), $reps repetitions each, alternating; medians"
printf '| %-9s | %9s | %9s | %9s | %9s | %9s | %9s | %s |\n' job "old wall" "new wall" "new/old" \
  "old CPU" "new CPU" "new/old" output
printf '|%s|%s|%s|%s|%s|%s|%s|%s|\n' ----------- ----------- ----------- ----------- ----------- \
  ----------- ----------- --------
for job in "${jobs[@]}"; do
  ow=$(median "$tmp/$job.old.times" 1)
  nw=$(median "$tmp/$job.new.times" 1)
  oc=$(median "$tmp/$job.old.times" 2)
  nc=$(median "$tmp/$job.new.times" 2)
  ext=txt
  [[ $job == simulate || $job == ploeg-cacc ]] && ext=csv
  same=differs
  # transient prints its own wall time: the rest must agree.
  cmp -s <(sed -E 's/, [0-9.]+ s$//' "$tmp/$job.old.$ext") \
    <(sed -E 's/, [0-9.]+ s$//' "$tmp/$job.new.$ext") && same=identical
  awk -v j="$job" -v ow="$ow" -v nw="$nw" -v oc="$oc" -v nc="$nc" -v s="$same" 'BEGIN {
    printf "| %-9s | %7.3f s | %7.3f s | %9.3f | %7.3f s | %7.3f s | %9.3f | %s |\n",
           j, ow, nw, nw / ow, oc, nc, (oc > 0 ? nc / oc : 0), s }'
done
