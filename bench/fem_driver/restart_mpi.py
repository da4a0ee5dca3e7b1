#!/usr/bin/python3
"""Time per load step of the live DEM hole problem with 1 and 2 OpenMP threads and with
2 MPI ranks (1 thread each), where the time goes, and the size and write time of a
checkpoint (bench/RESULTS.md, sections "Restart and MPI Gauss points" and "MPI Gauss
points and hybrid (issue 13)").

The problem: configs/fem/hole_dem.json (48 x 32 hole mesh, 6,144 Gauss points) with an
RVE read from an RVE file (`--rve`: the paper's 5 x 5 cohesive array configs/rve/
cubic_5x5.json, or the 400-grain random packing configs/rve/random_400.json; generated
here), P = 1 MPa in `--steps` load steps (elastic range: one or two global iterations per
step). Columns:
  - wall / step: the whole run (set-up included) over the steps;
  - CPU / step: user + sys of the whole process tree (mpirun and every rank), from
    getrusage(RUSAGE_CHILDREN); CPU per rank: user + sys of each fem_driver process
    (/usr/bin/time around each rank; OpenMPI's collectives busy-wait, so a rank waiting
    for the other burns CPU too);
  - model update, assembly, factor + solve: rank 0's wall seconds per step from
    summary.json's time_split; RVE CPU: rank 0's process CPU in the RVE relaxations
    (material.timing.rve_solve_cpu_seconds, per step); exchange: rank 0's wall seconds
    in the all-gathers (waiting for the other rank included), per step.
Each row is the minimum wall over `--repeat` runs; the load average (1 min) before and
after each row is printed beside it, since the machine may be shared.

    /usr/bin/python3 bench/fem_driver/restart_mpi.py --build build [--rve cubic_5x5|random_400]
                     [--steps 4] [--repeat 1] [--no-checkpoint]
"""
import argparse
import json
import os
import platform
import resource
import shutil
import subprocess
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def timed(command, cwd, env=None):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(command, cwd=cwd, env=env, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", default="build")
    parser.add_argument("--steps", type=int, default=4)
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--mpiexec", default=shutil.which("mpiexec") or "mpiexec")
    parser.add_argument("--rve", default="cubic_5x5", choices=["cubic_5x5", "random_400"])
    parser.add_argument("--no-checkpoint", action="store_true", help="skip the checkpoint size/time row")
    args = parser.parse_args()
    build = os.path.abspath(args.build)
    fem = os.path.join(build, "bin", "fem_driver")
    with tempfile.TemporaryDirectory(prefix="polargrain_restart_mpi_") as work:
        subprocess.run([os.path.join(build, "bin", "rve_generator"), os.path.join(ROOT, f"configs/rve/{args.rve}.json"),
                        "--log-level", "warn"], cwd=work, check=True, stdout=subprocess.DEVNULL)
        rve = os.path.join(work, "rves", f"{args.rve}.h5")
        material = json.dumps({"model": "dem", "file": rve, "boundary": "relaxed"})
        base = [os.path.join(ROOT, "configs/fem/hole_dem.json"), "--set", f"material={material}",
                "--set", f"loading.steps={args.steps}", "--set", "output.vtu=false", "--log-level", "warn"]
        env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        # Each rank's own CPU seconds: /usr/bin/time around every fem_driver process.
        per_rank = ["sh", "-c", 'exec /usr/bin/time -f "%U %S" -o "cpu.${OMPI_COMM_WORLD_RANK:-0}" "$0" "$@"', fem]
        cases = [
            ("1 rank, 1 thread", per_rank, 1, {}),
            ("1 rank, 2 threads", per_rank, 2, {}),
            ("2 ranks, 1 thread each", [args.mpiexec, "-n", "2", "--oversubscribe"] + per_rank, 1, env),
        ]
        rows = []
        for label, launcher, threads, case_env in cases:
            best = None
            for _ in range(args.repeat):
                out = os.path.join(work, "out")
                shutil.rmtree(out, ignore_errors=True)
                command = launcher + base + ["--set", f"solver.threads={threads}", "--set", f"output.dir={out}"]
                for name in os.listdir(work):
                    if name.startswith("cpu."):
                        os.remove(os.path.join(work, name))
                load_before = os.getloadavg()[0]
                wall, cpu = timed(command, work, case_env or None)
                load_after = os.getloadavg()[0]
                ranks = []
                for r in range(8):
                    path = os.path.join(work, f"cpu.{r}")
                    if os.path.exists(path):
                        with open(path) as f:
                            ranks.append(sum(float(x) for x in f.read().split()[-2:]))
                with open(os.path.join(out, "summary.json")) as f:
                    summary = json.load(f)
                if best is None or wall < best["wall"]:
                    best = {"wall": wall, "cpu": cpu, "ranks": ranks, "load": (load_before, load_after),
                            "summary": summary}
            s = best["summary"]
            rows.append((label, best, s))
        checkpoints = None
        if not args.no_checkpoint:
            # A checkpoint after every step but the last.
            out = os.path.join(work, "out_ckpt")
            subprocess.run([fem] + base + ["--set", "solver.threads=1", "--set", f"output.dir={out}",
                                           "--set", "output.checkpoint_every=1"], cwd=work, check=True,
                           stdout=subprocess.DEVNULL)
            with open(os.path.join(out, "summary.json")) as f:
                checkpoints = json.load(f)["checkpoints"]

    n = args.steps
    print(f"machine: {platform.node()} {os.cpu_count()} cores, {platform.platform()}")
    print(f"RVE: {args.rve}; steps: {n}; Gauss points: {4 * rows[0][2]['n_elements']}")
    print("| run | wall / step | CPU / step (all) | CPU / step per rank | load avg before / after | iterations | "
          "model update | RVE CPU (rank 0) | exchange (rank 0) | assembly | factor + solve |")
    print("|---|---:|---:|---|---|---:|---:|---:|---:|---:|---:|")
    for label, best, s in rows:
        t = s["time_split"]
        timing = s["material"].get("timing", {})
        ranks = " + ".join(f"{c / n:.3f}" for c in best["ranks"]) + " s"
        print(f"| {label} | {best['wall'] / n:.3f} s | {best['cpu'] / n:.3f} s | {ranks} | "
              f"{best['load'][0]:.1f} / {best['load'][1]:.1f} | {s['iterations']} | "
              f"{t['model_update_seconds'] / n:.3f} s | {timing.get('rve_solve_cpu_seconds', 0.0) / n:.3f} s | "
              f"{timing.get('exchange_seconds', 0.0) / n:.3f} s | {t['assembly_seconds'] / n:.3f} s | "
              f"{(t['factor_seconds'] + t['linear_solve_seconds']) / n:.3f} s |")
    one, two = rows[0][2]["material"]["timing"], rows[2][2]["material"]["timing"]
    print(f"RVE CPU of rank 0, 2 ranks against 1 rank x 1 thread: "
          f"{one['rve_solve_cpu_seconds'] / max(two['rve_solve_cpu_seconds'], 1e-12):.2f}x less work; "
          f"model update wall (rank 0): {rows[0][2]['time_split']['model_update_seconds'] / max(rows[2][2]['time_split']['model_update_seconds'], 1e-12):.2f}x; "
          f"whole run wall: {rows[0][1]['wall'] / rows[2][1]['wall']:.2f}x")
    if checkpoints:
        print(f"checkpoints: {checkpoints['written']} written, last {checkpoints['last_bytes'] / 1e6:.2f} MB, "
              f"{checkpoints['write_seconds'] / max(1, checkpoints['written']):.3f} s each (write + fsync + rename)")


if __name__ == "__main__":
    main()
