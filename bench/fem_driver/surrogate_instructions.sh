#!/bin/sh
# Instructions per path-surrogate query (PathSurrogate::query inclusive, callgrind), for the
# cases of bench/fem_driver/surrogate_benchmark.cpp (1000 queries each): robust on a loaded
# machine, where CPU times are not. bench/RESULTS.md "Surrogate query time (issue 13)".
#
#   bench/fem_driver/surrogate_instructions.sh [BENCHMARK] [FILTER]
#   (default build/bin/fem_surrogate_benchmark, every N:480..48000 case; FILTER e.g.
#   'N:480000/' for the largest, slow under valgrind)
set -eu
benchmark=${1:-build/bin/fem_surrogate_benchmark}
filter=${2:-'N:(480|4800|48000)/'}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$benchmark" --benchmark_list_tests --benchmark_filter="surrogate_query_1000/.*$filter" |
while read -r name; do
  valgrind --tool=callgrind --callgrind-out-file="$out/cg.out" --toggle-collect='polargrain::fem::PathSurrogate::query*' \
    "$benchmark" --benchmark_filter="^$name\$" > /dev/null 2>&1
  total=$(sed -n 's/^summary: *//p' "$out/cg.out")
  printf '%s  %s instructions/query\n' "$name" "$(( total / 1000 ))"
done
