#!/usr/bin/env bash
# The random-packing generator on 1 and 2 OpenMP threads, one size after the other, in one
# go (issue 14: goal >= 1.7x at 16 000 and 100 000 grains). For each size: the rve_generator
# CLI on configs/rve/random_400.json with packing.n_grains=N, first OMP_NUM_THREADS=1 then 2,
# each timed by /usr/bin/time (wall, user+system CPU), the load average before each run, and
# the RVE key of each (must be equal: the packings are bit-identical, docs/dem.md §16).
#
#   bench/rve_generator/packing_threads.sh                 # 16000 and 100000 grains
#   bench/rve_generator/packing_threads.sh 4000 16000      # other sizes
# Environment: BUILD_DIR (default <repo>/build-bench; needs bin/rve_generator),
# OMP_WAIT_POLICY (default passive: spinning joins cost a lot on a shared machine).
# Lines "ratio N X": wall(1 thread) / wall(2 threads); "serial_fraction N s": the Amdahl
# fraction that ratio implies, s = 2/X - 1 (idle machine only). Idle, 2 cores: about
# 2 + 9 min (100 000 grains: ~220 s on 1 thread).
set -euo pipefail
die() { echo "packing_threads: error: $*" >&2; exit 1; }
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${BUILD_DIR:-$repo/build-bench}
generator=$build/bin/rve_generator
[[ -x $generator ]] || die "$generator not found (cmake --build $build --target rve_generator)"
sizes=("$@")
(( ${#sizes[@]} )) || sizes=(16000 100000)
for n in "${sizes[@]}"; do [[ $n =~ ^[1-9][0-9]*$ ]] || die "size must be a positive integer, got '$n'"; done
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
work=$(mktemp -d "${TMPDIR:-/tmp}/packing_threads.XXXXXX")
trap 'rm -rf "$work"' EXIT
printf '%-8s %-7s %-9s %-9s %-6s %s\n' grains threads wall_s cpu_s load key
for n in "${sizes[@]}"; do
  declare -A wall=() key=()
  for threads in 1 2; do
    load=$(cut -d' ' -f1 /proc/loadavg)
    log=$work/run_${n}_$threads.log
    OMP_NUM_THREADS=$threads /usr/bin/time -f 'time %e %U %S' -o "$work/time" "$generator" \
      "$repo/configs/rve/random_400.json" --set "packing.n_grains=$n" --set "output=$work/rve_${n}_$threads.h5" \
      > "$log" 2>&1 || die "rve_generator failed for $n grains on $threads threads (see $log)"
    read -r _ w u s < "$work/time"
    k=$(sed -n 's/.*\] rve \([0-9a-f]*\): .*/\1/p' "$log" | head -1)
    wall[$threads]=$w key[$threads]=$k
    printf '%-8s %-7s %-9s %-9s %-6s %s\n' "$n" "$threads" "$w" "$(echo "$u + $s" | bc -l | sed 's/^\./0./')" "$load" "$k"
  done
  [[ ${key[1]} == "${key[2]}" ]] || echo "packing_threads: warning: keys differ for $n grains (${key[1]} vs ${key[2]})" >&2
  ratio=$(echo "${wall[1]} / ${wall[2]}" | bc -l)
  printf 'ratio %s %.3f\n' "$n" "$ratio"
  printf 'serial_fraction %s %.3f\n' "$n" "$(echo "2 / $ratio - 1" | bc -l)"
done
