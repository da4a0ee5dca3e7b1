#!/usr/bin/env bash
# YADE FEMxDEM's biaxial example (examples/FEMxDEM/biaxialSmooth.py with prepareRVE.py: 8 x 16
# elements, 512 Gauss points, a 400-disc periodic RVE consolidated to 100 kPa, drained biaxial
# compression at 100 kPa, 1e-3 axial strain per step) against polargrain's biaxial
# (configs/fem/biaxial.json: the same mesh, RVE size, confinement and strain step), the first
# N global steps of each on this machine; prints the per-step wall times and the ratio.
#
#   bench/femxdem_biaxial.sh [--steps N] [--threads T] [--femxdem-only | --polargrain-only]
#
# Installs nothing. Needs Debian 12's `yade` and `python3-escript`
# (apt-get install -y yade python3-escript; not part of scripts/setup or CI) for the FEMxDEM
# half, and a polargrain build (BUILD_DIR, default <repo>/build-dev: targets fem_driver and
# rve_generator) for the other. WORK (default a new temporary folder) holds both runs.
#
# The shipped example is Python 2; two small fixes make it run under Python 3 (applied to
# copies in WORK, the installed files are untouched):
#   1. biaxialSmooth.py:  fout = file('./result/biaxial_surf.dat', 'w')  ->  open(...)
#   2. saveGauss.py (py/FEMxDEM, saveGauss2D, called every step):  fout = file(name, 'w')  ->  open(...)
# Settings changed for the benchmark (not fixes): `nump = 16` worker processes -> T (the cores
# here), `while t < 100` -> N steps, and a line printing each step's wall time.
# FEMxDEM's RVE is made by prepareRVE.py (400 discs, rMean 5 mm, rRelFuzz 0.4, periodic cell
# 0.24 m, FrictMat E = 6e8, ks/kn = 0.8, consolidated frictionless by PeriTriaxController to
# 1e5 Pa, then friction 0.5); its time is printed apart and not part of the ratio.
set -euo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$REPO/build-dev}"
WORK="${WORK:-$(mktemp -d /tmp/femxdem_biaxial.XXXXXX)}"
STEPS=2
THREADS=2
RUN_FEMXDEM=1
RUN_POLARGRAIN=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --steps) STEPS="$2"; shift 2 ;;
    --threads) THREADS="$2"; shift 2 ;;
    --femxdem-only) RUN_POLARGRAIN=0; shift ;;
    --polargrain-only) RUN_FEMXDEM=0; shift ;;
    *) echo "femxdem_biaxial.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
mkdir -p "$WORK"
echo "machine: $(uname -srm), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')"
echo "work: $WORK; steps $STEPS; threads $THREADS"

femxdem_step_mean=""
if [[ $RUN_FEMXDEM == 1 ]]; then
  YADE="$(command -v yade-double || command -v yade || true)"
  ESCRIPT=/usr/lib/python3-escript
  EXAMPLE=/usr/share/doc/yade/examples/FEMxDEM
  if [[ -z "$YADE" || ! -d "$ESCRIPT/esys/escript" || ! -f "$EXAMPLE/biaxialSmooth.py" ]]; then
    echo "femxdem_biaxial.sh: needs Debian's yade and python3-escript (apt-get install -y yade python3-escript)" >&2
    exit 1
  fi
  MODULES="$(dirname "$(dpkg -L yade libyade 2>/dev/null | grep '/FEMxDEM/msFEM2D.py$' | head -1)")"
  F="$WORK/femxdem"
  rm -rf "$F"
  mkdir -p "$F"
  cp "$EXAMPLE/biaxialSmooth.py" "$EXAMPLE/prepareRVE.py" "$MODULES/msFEM2D.py" "$MODULES/simDEM.py" \
     "$MODULES/saveGauss.py" "$F/"
  ln -s "$YADE" "$F/yadeimport.py"
  # The two Python 3 fixes.
  sed -i "s/^fout = file('.\/result\/biaxial_surf.dat', 'w')/fout = open('.\/result\/biaxial_surf.dat', 'w')/" \
    "$F/biaxialSmooth.py"
  sed -i "s/fout = file(name, 'w')/fout = open(name, 'w')/" "$F/saveGauss.py"
  grep -q "^fout = open('./result/biaxial_surf.dat'" "$F/biaxialSmooth.py"
  grep -q "fout = open(name, 'w')" "$F/saveGauss.py"
  # The benchmark's settings.
  sed -i "s/^nump = 16/nump = $THREADS/; s/^while t < 100:/while t < $STEPS:/" "$F/biaxialSmooth.py"
  sed -i "s/^\(\t\)du = prob.solve(iter_max=100)  # get solution: nodal displacement/\1step_start = time.time()\n\1du = prob.solve(iter_max=100)\n\1print('femxdem_step %d seconds %.3f' % (t, time.time() - step_start), flush=True)/" \
    "$F/biaxialSmooth.py"
  grep -q "femxdem_step" "$F/biaxialSmooth.py"
  cd "$F"
  start=$(date +%s.%N)
  "$YADE" -n -x prepareRVE.py > prepare.log 2>&1
  echo "femxdem: prepareRVE.py (consolidation of the RVE) $(echo "$(date +%s.%N) - $start" | bc) s"
  test -f 0.yade.gz
  export PYTHONPATH="$ESCRIPT:$F${PYTHONPATH:+:$PYTHONPATH}"
  export LD_LIBRARY_PATH="$ESCRIPT/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  export OMP_NUM_THREADS=1
  start=$(date +%s.%N)
  "$YADE" -n -x biaxialSmooth.py > biaxial.log 2>&1 || { tail -20 biaxial.log >&2; exit 1; }
  echo "femxdem: biaxialSmooth.py, $STEPS steps incl. the initial stress and tangent of 512 RVEs: $(echo "$(date +%s.%N) - $start" | bc) s"
  grep '^femxdem_step' biaxial.log
  femxdem_step_mean=$(awk '/^femxdem_step/ {s += $4; n++} END {if (n) printf "%.3f", s / n}' biaxial.log)
  echo "femxdem: mean seconds per global step: $femxdem_step_mean"
  cd "$REPO"
fi

polargrain_step_mean=""
if [[ $RUN_POLARGRAIN == 1 ]]; then
  for tool in fem_driver rve_generator; do
    if [[ ! -x "$BUILD_DIR/bin/$tool" ]]; then
      echo "femxdem_biaxial.sh: $BUILD_DIR/bin/$tool missing (ninja -C $BUILD_DIR $tool)" >&2
      exit 1
    fi
  done
  P="$WORK/polargrain"
  mkdir -p "$P"
  cd "$REPO"
  # The RVE files the config names (generated once into output/rves).
  "$BUILD_DIR/bin/rve_generator" configs/rve/biaxial_placeholder_400.json > "$P/rve.log" 2>&1
  "$BUILD_DIR/bin/rve_generator" configs/rve/biaxial_placeholder_400.json --set output=rves/biaxial_placeholder_400_weak.h5 \
    --set material.tensile_strength=1.5e3 --set material.shear_cohesion=1.5e3 >> "$P/rve.log" 2>&1
  start=$(date +%s.%N)
  OMP_NUM_THREADS=$THREADS "$BUILD_DIR/bin/fem_driver" configs/fem/biaxial.json --set loading.steps=$STEPS \
    --set "output.dir=$P/out" --set solver.threads=$THREADS > "$P/run.log" 2>&1 || { tail -20 "$P/run.log" >&2; exit 1; }
  echo "polargrain: fem_driver configs/fem/biaxial.json, $STEPS steps: $(echo "$(date +%s.%N) - $start" | bc) s"
  /usr/bin/python3 - "$P/out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
b = s["biaxial"]
m = s["material"]
print(f"polargrain: consolidation {b.get('consolidation_seconds', 0):.3f} s; RVE {m['n_particles']} discs, "
      f"{m['n_pairs']} pairs; kinematics {b['kinematics']}")
for r in b["steps"][1:]:
    print(f"polargrain_step {r['step']} seconds {r['wall_seconds']:.3f} iterations {r['iterations']} "
          f"idle {r.get('idle_fraction', float('nan')):.3f}")
t = s["time_split"]
print(f"polargrain: time split: model {t['model_update_seconds']:.3f} s, assembly {t['assembly_seconds']:.3f} s, "
      f"linear solve {t['linear_solve_seconds']:.3f} s, factor {t['factor_seconds']:.3f} s; "
      f"live RVE calls {s['live_rve_calls']}")
PY
  polargrain_step_mean=$(/usr/bin/python3 -c "import json,sys; r=json.load(open('$P/out/summary.json'))['biaxial']['steps'][1:]; print('%.4f' % (sum(x['wall_seconds'] for x in r)/len(r)))")
  echo "polargrain: mean seconds per global step: $polargrain_step_mean"
fi

if [[ -n "$femxdem_step_mean" && -n "$polargrain_step_mean" ]]; then
  echo "ratio $(echo "scale=2; $femxdem_step_mean / $polargrain_step_mean" | bc)"
fi
