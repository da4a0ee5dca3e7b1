#!/bin/sh
# Times the rve_sampler CLI (bench/RESULTS.md section "rve_sampler"):
#  1. 5 x 5 perturbation jobs per second, database commit included (summary.json's
#     wall_seconds: from opening the database to the last commit), with 1 and 2 threads
#     and 2 MPI ranks; a campaign of N distinct jobs (a prestrain x delta sweep);
#  2. bytes stored per job (database directory size / jobs);
#  3. the reuse rerun (every job in the database) as a fraction of the first run;
#  4. one 400-grain path job of 50 increments (configs/rve/random_400.json's RVE).
# Each line also gives the process's CPU seconds (user + system, /usr/bin/time: the whole
# process, RVE generation and key hashing included) and the 1-minute load average, since
# wall times on a shared machine say little.
# Usage: bench/rve_sampler/campaign_throughput.sh BUILD_DIR [N_PRESTRAINS]
set -eu
build=$(cd "$1" && pwd)
n=${2:-250}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
root=$(cd "$(dirname "$0")/../.." && pwd)
sampler="$build/bin/rve_sampler"
prestrains=$(/usr/bin/python3 -c "print(','.join(str(1e-6 * k) for k in range($n)))")

campaign() {  # $1 = database directory
  cat <<JSON
{"name": "throughput", "database": "$1",
 "rves": [{"generator": "$root/configs/rve/cubic_5x5.json"}],
 "jobs": [{"type": "perturbation", "boundary": "relaxed", "prestrain": [0, 0, 0, 0, 0, 0],
           "sweep": {"prestrain.0": [$prestrains], "delta": [1e-6, 2e-6, 4e-6, 8e-6]}}]}
JSON
}
field() { /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1/summary.json" "$2"; }
timed() {  # runs "$@", CPU seconds of it into $work/cpu
  /usr/bin/time -f "%U %S" -o "$work/cpu" "$@"
}
report() {  # $1 label, $2 database
  jobs=$(field "$2" jobs_run); wall=$(field "$2" wall_seconds)
  bytes=$(du -sb "$2" | cut -f1)
  cpu=$(awk '{print $1 + $2}' "$work/cpu")
  load=$(cut -d' ' -f1 /proc/loadavg)
  /usr/bin/python3 -c "import sys; j,w,b,c=int(sys.argv[2]),float(sys.argv[3]),int(sys.argv[4]),float(sys.argv[5]); print(f'{sys.argv[1]}: {j} jobs in {w:.3f} s = {j/w:.0f} jobs/s; {b/max(j,1):.0f} bytes/job; CPU {c:.2f} s ({1e3*c/max(j,1):.2f} ms/job); load {sys.argv[6]}')" "$1" "$jobs" "$wall" "$bytes" "$cpu" "$load"
}

for threads in 1 2; do
  campaign "$work/db_t$threads" > "$work/c_t$threads.json"
  timed "$sampler" "$work/c_t$threads.json" --threads "$threads" --no-progress --log-level warn
  report "threads=$threads" "$work/db_t$threads"
done
first=$(field "$work/db_t1" wall_seconds)
timed "$sampler" "$work/c_t1.json" --threads 1 --no-progress --log-level warn
again=$(field "$work/db_t1" wall_seconds)
/usr/bin/python3 -c "import sys; a,b=float(sys.argv[1]),float(sys.argv[2]); print(f'reuse rerun: {b:.3f} s = {100*b/a:.1f} % of the first run ({a:.3f} s); CPU {sys.argv[3]} s; load {sys.argv[4]}')" "$first" "$again" "$(awk '{print $1 + $2}' "$work/cpu")" "$(cut -d' ' -f1 /proc/loadavg)"

if command -v mpirun > /dev/null; then
  campaign "$work/db_mpi" > "$work/c_mpi.json"
  timed env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -n 2 --oversubscribe \
    "$sampler" "$work/c_mpi.json" --threads 1 --no-progress --log-level warn
  report "ranks=2 threads=1" "$work/db_mpi"
fi

cat > "$work/path.json" <<JSON
{"name": "path400", "database": "$work/db_path",
 "rves": [{"generator": "$root/configs/rve/random_400.json"}],
 "jobs": [{"type": "paths", "directions": [[1, 0.5, 0.3, -0.2, 0.1, 0.1]], "amplitude": 1e-4, "increments": 50}]}
JSON
timed "$sampler" "$work/path.json" --no-progress --log-level warn
report "400-grain path job, 50 increments, tangent auto" "$work/db_path"
