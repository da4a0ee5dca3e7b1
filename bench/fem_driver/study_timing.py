#!/usr/bin/python3
"""Wall time of `fem_driver study` and where it goes (bench/RESULTS.md, section "End-to-end
study"). Runs the study into a fresh temporary folder and database, then once more into the
same ones (the rerun: every RVE job reused), and prints the stage timings of study.json
(generation, identification, lookup FEM, live FEM, outputs) and the process's wall and CPU
time of each run.

    /usr/bin/python3 bench/fem_driver/study_timing.py --build build \
        [--config configs/studies/fig6_reduced.json] [--set KEY=VALUE ...]
"""
import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", default="build", help="build directory holding bin/fem_driver")
    parser.add_argument("--config", default="configs/studies/fig6_reduced.json")
    parser.add_argument("--set", action="append", default=[], help="extra --set KEY=VALUE for the study")
    args = parser.parse_args()

    binary = os.path.join(args.build, "bin", "fem_driver")
    print(f"# {args.config} on {platform.node()}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}")
    print("| run | wall [s] | CPU [s] | generation | identification | jobs computed / reused | lookup FEM | live FEM | outputs |")
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory(prefix="polargrain_study_timing_") as tmp:
        command = [binary, "study", args.config, "--set", f"output.dir={tmp}/study", "--set", f"database={tmp}/db",
                   "--log-level", "warn"]
        for s in args.set:
            command += ["--set", s]
        for run in ("first", "rerun"):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            start = time.monotonic()
            subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
            wall = time.monotonic() - start
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
            with open(os.path.join(tmp, "study", "study.json")) as f:
                s = json.load(f)
            t = s["timings"]
            print(f"| {run} | {wall:.1f} | {cpu:.1f} | {t['generation_seconds']:.2f} | {t['identification_seconds']:.2f} | "
                  f"{s['jobs_run']} / {s['jobs_reused']} | {t['lookup_fem_seconds']:.1f} | {t['live_fem_seconds']:.1f} | "
                  f"{t['outputs_seconds']:.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
