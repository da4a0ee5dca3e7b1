#!/usr/bin/python3
"""Time per load step of the live DEM hole problem with 1 and 2 OpenMP threads and with
2 MPI ranks (1 thread each), where the time goes (summary.json's time_split), and the size
and write time of a checkpoint (bench/RESULTS.md, section "Restart and MPI Gauss points").

The problem: configs/fem/hole_dem.json (48 x 32 hole mesh, 6,144 Gauss points) with the
paper's 5 x 5 cohesive RVE read from an RVE file (configs/rve/cubic_5x5.json, generated
here), P = 1 MPa in `--steps` load steps (elastic range: one or two global iterations per
step). CPU seconds are user + sys of the whole process tree (mpirun and both ranks
included), from getrusage(RUSAGE_CHILDREN); each row is the minimum over `--repeat` runs.

    /usr/bin/python3 bench/fem_driver/restart_mpi.py --build build [--steps 4] [--repeat 1]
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
    args = parser.parse_args()
    build = os.path.abspath(args.build)
    fem = os.path.join(build, "bin", "fem_driver")
    with tempfile.TemporaryDirectory(prefix="polargrain_restart_mpi_") as work:
        subprocess.run([os.path.join(build, "bin", "rve_generator"), os.path.join(ROOT, "configs/rve/cubic_5x5.json"),
                        "--log-level", "warn"], cwd=work, check=True, stdout=subprocess.DEVNULL)
        rve = os.path.join(work, "rves", "cubic_5x5.h5")
        material = json.dumps({"model": "dem", "file": rve, "boundary": "relaxed"})
        base = [os.path.join(ROOT, "configs/fem/hole_dem.json"), "--set", f"material={material}",
                "--set", f"loading.steps={args.steps}", "--set", "output.vtu=false", "--log-level", "warn"]
        env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        cases = [
            ("1 rank, 1 thread", [fem], 1, {}),
            ("1 rank, 2 threads", [fem], 2, {}),
            ("2 ranks, 1 thread each", [args.mpiexec, "-n", "2", "--oversubscribe", fem], 1, env),
        ]
        rows = []
        for label, launcher, threads, case_env in cases:
            best = None
            for _ in range(args.repeat):
                out = os.path.join(work, "out")
                shutil.rmtree(out, ignore_errors=True)
                command = launcher + base + ["--set", f"solver.threads={threads}", "--set", f"output.dir={out}"]
                wall, cpu = timed(command, work, case_env or None)
                with open(os.path.join(out, "summary.json")) as f:
                    summary = json.load(f)
                if best is None or wall < best["wall"]:
                    best = {"wall": wall, "cpu": cpu, "summary": summary}
            s = best["summary"]
            rows.append((label, best, s))
        # A checkpoint after every step but the last.
        out = os.path.join(work, "out_ckpt")
        subprocess.run([fem] + base + ["--set", "solver.threads=1", "--set", f"output.dir={out}",
                                       "--set", "output.checkpoint_every=1"], cwd=work, check=True,
                       stdout=subprocess.DEVNULL)
        with open(os.path.join(out, "summary.json")) as f:
            checkpoints = json.load(f)["checkpoints"]

    print(f"machine: {platform.node()} {os.cpu_count()} cores, {platform.platform()}")
    print(f"steps: {args.steps}; Gauss points: {4 * rows[0][2]['n_elements']}")
    print("| run | wall / step | CPU / step | iterations | model update | assembly | solve | exchange (rank 0) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for label, best, s in rows:
        t = s["time_split"]
        exchange = s["material"].get("distributed", {}).get("exchange_seconds_rank_0", 0.0)
        print(f"| {label} | {best['wall'] / args.steps:.3f} s | {best['cpu'] / args.steps:.3f} s | {s['iterations']} | "
              f"{t['model_update_seconds']:.3f} s | {t['assembly_seconds']:.3f} s | {t['linear_solve_seconds']:.3f} s | "
              f"{exchange:.3f} s |")
    print(f"checkpoints: {checkpoints['written']} written, last {checkpoints['last_bytes'] / 1e6:.2f} MB, "
          f"{checkpoints['write_seconds'] / max(1, checkpoints['written']):.3f} s each (write + fsync + rename)")


if __name__ == "__main__":
    main()
