#!/usr/bin/python3
"""Read an RVE file of rve_generator (docs/rve_generator.md §6) with h5py and numpy alone.

    /usr/bin/python3 tools/examples/read_rve.py rves/cubic_5x5.h5

One group per RVE, /rves/<key>/: positions (n x 2, from the centroid) [m], radii [m],
boundary (1 driven, 0 free), pairs (m x 2, 0-based); attributes: volume V [m^2 per unit
thickness], statistics, material (JSON). Prints each RVE's counts and recomputes the porosity
1 - sum(pi R^2) / V beside the stored one. Run by tests/tools/examples_test.py.
"""
import json
import sys

import h5py
import numpy as np

text = lambda v: v.decode() if isinstance(v, bytes) else str(v)

with h5py.File(sys.argv[1], "r") as f:
    print("format", text(f.attrs["format"]))
    for key in sorted(f["rves"]):
        rve = f["rves"][key]
        radii = rve["radii"][()]
        positions = rve["positions"][()]
        volume = float(rve.attrs["volume"])
        material = json.loads(text(rve.attrs["material"]))
        print("rve", key)
        print("  packing_type", text(rve.attrs["packing_type"]))
        print("  particles", radii.shape[0], "driven", int(rve["boundary"][()].sum()),
              "pairs", rve["pairs"].shape[0])
        print("  mean_radius", repr(float(radii.mean())), "volume", repr(volume))
        print("  porosity", repr(float(rve.attrs["porosity"])),
              "recomputed", repr(float(1.0 - np.pi * (radii ** 2).sum() / volume)))
        print("  extent_x", repr(float(positions[:, 0].min())), repr(float(positions[:, 0].max())))
        print("  material", material["law"], "kn", material["kn"], "ks", material["ks"])
