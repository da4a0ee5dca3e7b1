"""Independent reader of `fem_driver compare`'s outputs against load (compare_load_test.cpp).

Usage: check_compare_vs_load.py OUTPUT_DIR

Reads report.json (json), compare_vs_load.csv (csv), every mode's results.h5 (h5py) and step
VTUs, the difference maps (PVD by XML, VTU by meshio) and checks, with its own arithmetic:
- the CSV rows are report.json's per_step rows (same numbers, to the 17 digits written);
- each row's iterations are the `iterations` attribute of the mode's results.h5 step;
- the fraction outside the data, by count and by area, recomputed from the mode's VTU
  distance_to_data and the Gauss weights in results.h5;
- the difference maps: PVD timesteps = the compared load factors, and the map integrated
  over the cells (areas by the shoelace formula, exact for a bilinear quad) gives the
  relative sigma and mu L2 differences of the row.
Exits non-zero with a message on the first mismatch.
"""
import csv
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import meshio
import numpy as np


def fail(message):
    print("check_compare_vs_load: " + message, file=sys.stderr)
    sys.exit(1)


def close(a, b, rtol):
    return abs(a - b) <= rtol * max(abs(a), abs(b), 1e-300)


def main(out):
    report = json.load(open(os.path.join(out, "report.json")))
    threshold = report["outside_distance"]
    with open(os.path.join(out, "compare_vs_load.csv"), newline="") as f:
        csv_rows = list(csv.DictReader(f))
    expected = [(label, row) for label in report["order"] for row in report["per_step"][label]]
    if len(csv_rows) != len(expected):
        fail(f"{len(csv_rows)} CSV rows, report.json has {len(expected)}")
    for c, (label, row) in zip(csv_rows, expected):
        if c["mode"] != label:
            fail(f"CSV mode {c['mode']} != {label}")
        for key, value in (("load_factor", row["load_factor"]), ("Kc", row["Kc"]),
                           ("sigma_L2", row["sigma"]["L2"]), ("mu_L2", row["mu"]["L2"]),
                           ("u_L2", row["u"]["L2"])):
            if value is None:
                if c[key] != "":
                    fail(f"{label}: CSV {key} should be empty")
            elif float(c[key]) != value:
                fail(f"{label}: CSV {key} {c[key]} != report {value}")
        if int(c["iterations"]) != row["iterations"]:
            fail(f"{label}: CSV iterations {c['iterations']} != {row['iterations']}")

    for label in report["order"]:
        mode_dir = os.path.join(out, label)
        with h5py.File(os.path.join(mode_dir, "results.h5"), "r") as h5:
            weights = h5["gauss_points/weights"][()]
            for row in report["per_step"][label]:
                step = h5[f"steps/{row['step']:04d}"]
                if not close(step.attrs["load_factor"], row["load_factor"], 1e-15):
                    fail(f"{label}: results.h5 load factor {step.attrs['load_factor']} != {row['load_factor']}")
                iterations = step.attrs["iterations"]
                if iterations != row["iterations"] or row["iterations"] < 1 or int(iterations) != iterations:
                    fail(f"{label} step {row['step']}: results.h5 iterations {iterations} != {row['iterations']}")
                fraction = row["fraction_outside_data"]
                vtu = meshio.read(os.path.join(mode_dir, f"step_{row['step']:04d}.vtu"))
                if "distance_to_data" not in vtu.cell_data:
                    if fraction is not None:
                        fail(f"{label}: a fraction outside the data without distance_to_data")
                    continue
                d = np.asarray(vtu.cell_data["distance_to_data"][0]).reshape(-1)  # 4 per cell, in order
                outside = d > threshold
                count, area = outside.mean(), weights[outside].sum() / weights.sum()
                if not close(fraction["count"], count, 1e-12) or not close(fraction["area"], area, 1e-9):
                    fail(f"{label} step {row['step']}: fraction outside {fraction} != count {count} area {area}")
                if not close(row["max_distance_to_data"], d.max(), 1e-9):
                    fail(f"{label}: max distance {row['max_distance_to_data']} != VTU {d.max()}")

    load_factors = report["load_factors_compared"]
    for label, pvd in report.get("difference_maps", {}).items():
        root = ET.parse(os.path.join(out, pvd)).getroot()
        entries = [(float(e.get("timestep")), e.get("file")) for e in root.iter("DataSet")]
        if [t for t, _ in entries] != [float(f"{s:.12g}") for s in load_factors]:
            fail(f"{label}: PVD timesteps {entries} != load factors {load_factors}")
        for (t, file), row in zip(entries, report["per_step"][label]):
            m = meshio.read(os.path.join(os.path.dirname(os.path.join(out, pvd)), file))
            quads = m.cells_dict["quad"]
            x, y = m.points[quads, 0], m.points[quads, 1]
            areas = 0.5 * np.abs((x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y).sum(axis=1))
            for field in ("sigma", "mu"):
                difference = np.asarray(m.cell_data[f"{field}_difference"][0])
                reference = np.asarray(m.cell_data[f"{field}_reference"][0])
                absolute = math.sqrt((areas * difference**2).sum())
                reference_L2 = math.sqrt((areas * reference**2).sum())
                if not close(reference_L2, row[field]["reference_L2"], 1e-9):
                    fail(f"{label}: map {field} reference L2 {reference_L2} != {row[field]['reference_L2']}")
                relative = absolute / reference_L2 if reference_L2 > 0 else 0.0
                if not (close(relative, row[field]["L2"], 1e-9) or abs(relative - row[field]["L2"]) < 1e-14):
                    fail(f"{label} at {t}: map {field} L2 {relative} != report {row[field]['L2']}")
            u = np.asarray(m.point_data["u_difference"])
            if u.shape[0] != m.points.shape[0] or np.any(u < 0):
                fail(f"{label}: u_difference has the wrong size or sign")
    print("check_compare_vs_load: ok", len(expected), "rows,", len(report.get("difference_maps", {})), "maps")


if __name__ == "__main__":
    main(sys.argv[1])
