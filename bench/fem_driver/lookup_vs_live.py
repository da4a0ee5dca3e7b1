#!/usr/bin/python3
"""Speed-up of the database lookup over live DEM on the paper's example (bench/RESULTS.md,
section "lookup vs live"). Times the CLI: `fem_driver compare CONFIG` runs every mode of the
config on the same mesh and writes each mode's wall time (whole run: mesh, model set-up,
factorization, iterations, outputs) and model time (constitutive updates only) into
report.json. Each configuration is run `--repeat` times; the minimum is reported.

    /usr/bin/python3 bench/fem_driver/lookup_vs_live.py --build build \
        [--config configs/fem/hole_compare.json] [--repeat 3] [--set KEY=VALUE ...]
"""
import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", default="build", help="build directory holding bin/fem_driver")
    parser.add_argument("--config", default="configs/fem/hole_compare.json")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--set", action="append", default=[], help="extra --set KEY=VALUE for fem_driver")
    args = parser.parse_args()

    binary = os.path.join(args.build, "bin", "fem_driver")
    best = {}
    with tempfile.TemporaryDirectory(prefix="polargrain_lookup_vs_live_") as out:
        for _ in range(args.repeat):
            command = [binary, "compare", args.config, "--set", f"output.dir={out}", "--set", "output.vtu=false",
                       "--set", "output.hdf5=false", "--log-level", "warn"]
            for s in args.set:
                command += ["--set", s]
            subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
            with open(os.path.join(out, "report.json")) as f:
                report = json.load(f)
            for label, mode in report["modes"].items():
                entry = best.setdefault(label, {"wall_seconds": float("inf"), "model_seconds": float("inf")})
                entry["wall_seconds"] = min(entry["wall_seconds"], mode["wall_seconds"])
                entry["model_seconds"] = min(entry["model_seconds"], mode["model_seconds"])
                entry["iterations"] = mode["iterations"]
                entry["Kc"] = mode["Kc"]
        n_elements = report.get("run_record", {}).get("config", {}).get("mesh", {})
    reference = report["reference"]
    print(f"# {' '.join(sys.argv)}")
    print(f"# machine: {platform.node()}, {os.cpu_count()} cores, {platform.platform()}; mesh {n_elements}")
    print("| mode | Kc | iterations | wall [s] | model [s] | wall speed-up vs " + reference + " |")
    print("|---|---|---|---|---|---|")
    for label, e in best.items():
        speedup = best[reference]["wall_seconds"] / e["wall_seconds"]
        kc = f"{e['Kc']:.5f}" if isinstance(e["Kc"], (int, float)) else "-"
        print(f"| {label} | {kc} | {e['iterations']} | {e['wall_seconds']:.3f} | {e['model_seconds']:.4f} | {speedup:.1f} |")


if __name__ == "__main__":
    main()
