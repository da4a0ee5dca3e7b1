#!/usr/bin/env bash
# Assemble + analyze + factor + solve of the 577 x 577 Q4 plate (1,002,252 dofs) with each
# CHOLMOD ordering (node-graph AMD = the default, node-graph nested dissection, CHOLMOD's
# own choice), the split per phase in wall and process-CPU seconds, CHOLMOD's flop count,
# nnz(L), GFLOP/s and peak RSS; last line the verdict on issue 14's goal:
#   verdict: assemble+factor+solve X s wall (default ordering): goal 10 s met|NOT met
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
  --benchmark_filter="^BM_LinearSolveSplit/n:$n/ordering:[012]/" \
  --benchmark_format=json --benchmark_out="$out" --benchmark_out_format=json >/dev/null
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$out" <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))["benchmarks"]
phases = ["assembly", "analyze", "factor", "solve"]
print(f"{'ordering':30s} " + " ".join(f"{p + ' wall/CPU s':>20s}" for p in phases)
      + f" {'total wall/CPU s':>18s} {'flops':>9s} {'nnz(L)':>9s} {'GFLOP/s':>8s} {'peak RSS':>9s} {'max|d|':>16s}")
verdict = None
for r in runs:
    walls = [r[p + "_wall_s"] for p in phases]
    cpus = [r[p + "_cpu_s"] for p in phases]
    print(f"{r.get('label', '?'):30s} " + " ".join(f"{w:9.2f} /{c:8.2f}  " for w, c in zip(walls, cpus))
          + f" {sum(walls):8.2f} /{sum(cpus):7.2f}  {r['flops']:9.3g} {r['factor_nonzeros']:9.3g} "
          + f"{r['factor_GFLOPs_per_cpu_s']:8.2f} {r['peak_rss_MB']:7.0f} MB {r['max_abs_dof']:.10e}")
    if "/ordering:0/" in r["name"]:
        verdict = (sum(walls), sum(cpus), r["dofs"], r["peak_rss_MB"])
if verdict:
    wall, cpu, dofs, rss = verdict
    print(f"peak RSS {rss:.0f} MB = {rss * 1e6 / dofs / 1e3:.2f} kB per dof ({dofs:.0f} dofs)")
    goal = "goal 10 s " + ("met" if wall < 10 else "NOT met") if dofs > 1e6 else "goal is for 1e6 dofs (N=577)"
    print(f"verdict: assemble+factor+solve of {dofs:.0f} dofs {wall:.2f} s wall, {cpu:.2f} s CPU "
          f"(default ordering): {goal}")
PY
