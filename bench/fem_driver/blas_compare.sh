#!/usr/bin/env bash
# CHOLMOD's supernodal factor (and the whole assemble + factor + solve) at 1.0e6 dofs with
# Debian's reference BLAS and with OpenBLAS (pthreads build), in one go; last line:
#   ratio X    (factor CPU seconds, reference / OpenBLAS)
#
#   bench/fem_driver/blas_compare.sh            # n = 577: 1,002,252 dofs
#   N=128 bench/fem_driver/blas_compare.sh      # a quick run (49,923 dofs)
#
# Environment: BUILD_DIR (default <repo>/build-perffem; needs target fem_benchmark),
# THREADS (default 2: OMP_NUM_THREADS of the assembly and OPENBLAS_NUM_THREADS), N.
#
# How the BLAS is switched: libcholmod links libblas.so.3 / liblapack.so.3, which Debian
# resolves through the alternatives libblas.so.3-x86_64-linux-gnu and
# liblapack.so.3-x86_64-linux-gnu (scripts/setup installs libopenblas0-pthread, whose
# alternative has the higher priority, so OpenBLAS is the default afterwards). Here each run
# puts one implementation's directory first in LD_LIBRARY_PATH, whatever the alternatives
# say, so no system setting changes; `ldd` shows which library each run resolved. The same
# switch for the whole system:
#   update-alternatives --set libblas.so.3-x86_64-linux-gnu /usr/lib/x86_64-linux-gnu/blas/libblas.so.3
#   update-alternatives --set liblapack.so.3-x86_64-linux-gnu /usr/lib/x86_64-linux-gnu/lapack/liblapack.so.3
#   update-alternatives --auto libblas.so.3-x86_64-linux-gnu   # back to OpenBLAS (and liblapack...)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${BUILD_DIR:-$root/build-perffem}
threads=${THREADS:-2}
n=${N:-577}
bench=$build/bin/fem_benchmark
lib=/usr/lib/x86_64-linux-gnu
[[ -x $bench ]] || { echo "blas_compare: $bench not built (cmake --build $build --target fem_benchmark)" >&2; exit 1; }
[[ -f $lib/openblas-pthread/libblas.so.3 ]] || { echo "blas_compare: OpenBLAS not installed (scripts/setup)" >&2; exit 1; }

declare -A factor_cpu
for blas in reference openblas; do
  case $blas in
    reference) path=$lib/blas:$lib/lapack ;;
    openblas) path=$lib/openblas-pthread ;;
  esac
  resolved=$(LD_LIBRARY_PATH=$path ldd "$bench" | awk '/libblas.so.3/ {print $3}')
  echo "== $blas BLAS: libblas.so.3 -> $(readlink -f "$resolved") (OMP_NUM_THREADS=$threads OPENBLAS_NUM_THREADS=$threads)"
  out=$(mktemp)
  LD_LIBRARY_PATH=$path OMP_NUM_THREADS=$threads OPENBLAS_NUM_THREADS=$threads "$bench" \
    --benchmark_filter="^BM_(CholmodFactor|AssembleFactorSolve|Assembly)/$n/" \
    --benchmark_min_time=0.01 --benchmark_format=json --benchmark_out="$out" --benchmark_out_format=json >/dev/null
  /usr/bin/python3 - "$out" "$blas" <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))["benchmarks"]
for r in runs:
    print(f"{r['name']:45s} wall {r['real_time'] / 1e3:8.3f} s  CPU {r['cpu_time'] / 1e3:8.3f} s  "
          f"dofs {r.get('dofs', 0):.0f}  peak_rss {r.get('peak_rss_MB', 0):.0f} MB"
          + (f"  max|d| {r['max_abs_dof']:.9e}" if 'max_abs_dof' in r else ""))
PY
  factor_cpu[$blas]=$(/usr/bin/python3 -c "import json,sys; r=[b for b in json.load(open(sys.argv[1]))['benchmarks'] if b['name'].startswith('BM_CholmodFactor')]; print(r[0]['cpu_time']/1e3)" "$out")
  rm -f "$out"
done
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 -c "import sys; print(f'ratio {float(sys.argv[1]) / float(sys.argv[2]):.2f}')" "${factor_cpu[reference]}" "${factor_cpu[openblas]}"
