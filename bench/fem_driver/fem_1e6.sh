#!/usr/bin/env bash
# Assemble + analyze + factor + solve of the 577 x 577 Q4 plate (1,002,252 dofs) with the
# single CHOLMOD factor under each ordering (node-graph AMD, node-graph nested dissection,
# CHOLMOD's own choice) and with the two-domain factor (the default from 50 000 dofs:
# bisection, the halves on concurrent threads, dense Schur complement), the split per phase
# in wall and process-CPU seconds, CHOLMOD's flop count, nnz(L), GFLOP/s and peak RSS, each
# half's factor wall/CPU; every row's max|d| against the first; last line the verdict on
# issue 14's goal (the default: two domains):
#   verdict: assemble+factor+solve X s wall (default: two domains): goal 10 s met|NOT met
#
#   bench/fem_driver/fem_1e6.sh                 # THREADS=2 (OMP_NUM_THREADS, OPENBLAS_NUM_THREADS)
#   THREADS=1 N=256 bench/fem_driver/fem_1e6.sh # quick, or on a loaded machine
#
# Environment: BUILD_DIR (default <repo>/build; needs target fem_benchmark), THREADS, N.
# Wall times mean something only on an idle machine (the script prints the load average);
# CPU seconds and GFLOP/s = flops / factor CPU s are the figures on a shared one.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${BUILD_DIR:-$root/build}
threads=${THREADS:-2}
n=${N:-577}
bench=$build/bin/fem_benchmark
[[ -x $bench ]] || { echo "fem_1e6: $bench not built (cmake --build $build --target fem_benchmark)" >&2; exit 1; }
echo "libblas.so.3 -> $(readlink -f "$(ldd "$bench" | awk '/libblas.so.3/ {print $3}')"); OMP_NUM_THREADS=$threads OPENBLAS_NUM_THREADS=$threads"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
OMP_NUM_THREADS=$threads OPENBLAS_NUM_THREADS=$threads "$bench" \
  --benchmark_filter="^BM_LinearSolveSplit/n:$n/ordering:[012]/domains:[12]/" \
  --benchmark_format=json --benchmark_out="$out" --benchmark_out_format=json >/dev/null
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$out" <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))["benchmarks"]
phases = ["assembly", "analyze", "factor", "solve"]
print(f"{'ordering':30s} " + " ".join(f"{p + ' wall/CPU s':>20s}" for p in phases)
      + f" {'total wall/CPU s':>18s} {'flops':>9s} {'nnz(L)':>9s} {'GFLOP/s':>8s} {'peak RSS':>9s} {'max|d|':>16s}")
verdict = None
first_tip = None
for r in runs:
    walls = [r[p + "_wall_s"] for p in phases]
    cpus = [r[p + "_cpu_s"] for p in phases]
    print(f"{r.get('label', '?'):30s} " + " ".join(f"{w:9.2f} /{c:8.2f}  " for w, c in zip(walls, cpus))
          + f" {sum(walls):8.2f} /{sum(cpus):7.2f}  {r['flops']:9.3g} {r['factor_nonzeros']:9.3g} "
          + f"{r['factor_GFLOPs_per_cpu_s']:8.2f} {r['peak_rss_MB']:7.0f} MB {r['max_abs_dof']:.10e}")
    first_tip = r["max_abs_dof"] if first_tip is None else first_tip
    if abs(r["max_abs_dof"] - first_tip) > 1e-10 * abs(first_tip):
        print(f"  max|d| differs from the first row by {abs(r['max_abs_dof'] - first_tip) / abs(first_tip):.2e} (relative)")
    if r.get("domains", 1) == 2:
        print(f"  two domains: |S| = {r['separator_dofs']:.0f} dofs, halves on {r['half_threads']:.0f} thread(s): "
              f"half 1 factor {r['half1_factor_wall_s']:.2f} s wall / {r['half1_factor_cpu_s']:.2f} CPU ({r['half1_flops']:.3g} flops), "
              f"half 2 {r['half2_factor_wall_s']:.2f} / {r['half2_factor_cpu_s']:.2f} ({r['half2_flops']:.3g}), "
              f"Schur LLT {r['schur_wall_s']:.2f} s wall")
        print(f"  analyze: node graph + bisection {r['partition_wall_s']:.2f} s wall, then per half nested dissection "
              f"{r['half1_ordering_wall_s']:.2f} / {r['half2_ordering_wall_s']:.2f} s and pattern + symbolic "
              f"{r['half1_symbolic_wall_s']:.2f} / {r['half2_symbolic_wall_s']:.2f} s wall")
        verdict = (sum(walls), sum(cpus), r["dofs"], r["peak_rss_MB"])
if verdict:
    wall, cpu, dofs, rss = verdict
    print(f"peak RSS {rss:.0f} MB = {rss * 1e6 / dofs / 1e3:.2f} kB per dof ({dofs:.0f} dofs)")
    goal = "goal 10 s " + ("met" if wall < 10 else "NOT met") if dofs > 1e6 else "goal is for 1e6 dofs (N=577)"
    print(f"verdict: assemble+factor+solve of {dofs:.0f} dofs {wall:.2f} s wall, {cpu:.2f} s CPU "
          f"(default: two domains): {goal}")
PY
