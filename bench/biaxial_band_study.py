#!/usr/bin/python3
"""Shear-band width of the drained biaxial test against the mesh, for first-order (Cauchy)
and second-order (micropolar) RVE kinematics (docs/fem/biaxial.md §6).

    bench/biaxial_band_study.py bench/biaxial_band_study.json [--steps N] [--fem-driver PATH]
                                [--set KEY=VALUE ...]

For each mesh nx x ny and kinematics of the study, runs `fem_driver CONFIG` with the mesh,
the kinematics (the material's and the imperfection's) and the imperfection element at the
same place in the specimen (the element containing the point imperfection_at, as fractions
of width and height), then tabulates the band's width (summary.json `biaxial.band`) in metres
and in element sizes, the peak deviator and the volumetric strain at the end. A Cauchy band
that narrows with the mesh (constant width in elements) and a micropolar one of constant
width in metres is what the theory says; the table shows which holds.
Writes OUTPUT/band_width.md and OUTPUT/band_width.json (OUTPUT: the study's `output`)."""
import argparse
import json
import math
import os
import subprocess
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("study")
    ap.add_argument("--steps", type=int, help="override the study's steps")
    ap.add_argument("--fem-driver", default=None, help="fem_driver executable (default build-dev/bin/fem_driver)")
    ap.add_argument("--set", action="append", default=[], help="extra --set for every run")
    a = ap.parse_args()
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    fem_driver = a.fem_driver or os.path.join(repo, "build-dev", "bin", "fem_driver")
    study_dir = os.path.dirname(os.path.abspath(a.study))
    with open(a.study) as f:
        study = json.load(f)
    for key in ("config", "meshes", "kinematics", "output"):
        if key not in study:
            sys.exit(f"{a.study}: missing key `{key}`")
    config = os.path.normpath(os.path.join(study_dir, study["config"]))
    out_root = os.path.normpath(os.path.join(study_dir, study["output"]))
    steps = a.steps or study.get("steps", 100)
    fx, fy = study.get("imperfection_at", [0.0, 0.33])
    with open(config) as f:
        base = json.load(f)
    width, height = base["mesh"]["width"], base["mesh"]["height"]
    rows = []
    for nx, ny in study["meshes"]:
        i = min(nx - 1, int(fx * nx))
        j = min(ny - 1, int(fy * ny))
        element = j * nx + i
        for kin in study["kinematics"]:
            out = os.path.join(out_root, f"{nx}x{ny}_{kin}")
            sets = [f"mesh.nx={nx}", f"mesh.ny={ny}", f"loading.steps={steps}", f"output.dir={out}",
                    f"material.kinematics=\"{kin}\""]
            if "imperfection" in base.get("biaxial", {}):
                sets += [f"biaxial.imperfection.elements=[{element}]",
                         f"biaxial.imperfection.material.kinematics=\"{kin}\""]
            sets += a.set
            cmd = [fem_driver, config] + sum((["--set", s] for s in sets), [])
            print("+", " ".join(cmd), flush=True)
            r = subprocess.run(cmd, cwd=repo)
            summary_path = os.path.join(out, "summary.json")
            if r.returncode != 0 or not os.path.exists(summary_path):
                rows.append({"nx": nx, "ny": ny, "kinematics": kin, "converged": False})
                continue
            with open(summary_path) as f:
                s = json.load(f)
            b = s["biaxial"]
            band = b["band"]
            h = math.sqrt(width * height / (nx * ny))
            last = b["steps"][-1]
            rows.append({"nx": nx, "ny": ny, "kinematics": kin, "converged": s["converged"], "element_size": h,
                         "width": band.get("width_area_over_length"),
                         "width_second_moment": band.get("width_second_moment"),
                         "width_in_elements": (band.get("width_area_over_length") or float("nan")) / h,
                         "angle_degrees": band.get("angle_degrees"), "area_fraction": band.get("area_fraction"),
                         "peak_deviator": max(r["deviator"] for r in b["steps"]),
                         "volumetric_strain": last["volumetric_strain"], "axial_strain": last["axial_strain"],
                         "seconds_per_step": sum(r.get("wall_seconds", 0.0) for r in b["steps"][1:]) /
                         max(1, len(b["steps"]) - 1)})
    os.makedirs(out_root, exist_ok=True)
    with open(os.path.join(out_root, "band_width.json"), "w") as f:
        json.dump(rows, f, indent=1)
    lines = ["| mesh | kinematics | h [mm] | band width [mm] | width / h | 2nd-moment width [mm] | angle [deg] | "
             "area fraction | peak deviator [kPa] | vol. strain at end | s/step |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if not r["converged"]:
            lines.append(f"| {r['nx']} x {r['ny']} | {r['kinematics']} | did not converge |||||||||")
            continue
        lines.append(f"| {r['nx']} x {r['ny']} | {r['kinematics']} | {1e3 * r['element_size']:.2f} | "
                     f"{1e3 * r['width']:.2f} | {r['width_in_elements']:.2f} | {1e3 * r['width_second_moment']:.2f} | "
                     f"{r['angle_degrees']:.1f} | {r['area_fraction']:.3f} | {r['peak_deviator'] / 1e3:.1f} | "
                     f"{r['volumetric_strain']:.4g} | {r['seconds_per_step']:.3f} |")
    table = "\n".join(lines) + "\n"
    with open(os.path.join(out_root, "band_width.md"), "w") as f:
        f.write(table)
    print(table)


if __name__ == "__main__":
    main()
