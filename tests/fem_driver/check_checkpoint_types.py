#!/usr/bin/python3
"""A FEM checkpoint as h5py sees it (tests/fem_driver/restart_test.cpp):

    check_checkpoint_types.py check FILE   step and steps are integers, the root strings str,
                                           units on the mesh, solver and step fields
    check_checkpoint_types.py age FILE     rewrites FILE in the form checkpoints had before:
                                           counts as float64, no unit attributes
"""
import numbers
import sys

import h5py
import numpy as np

COUNTS = ["step", "steps"]
STRINGS = ["format", "program", "version", "config_key", "step_reports", "checksum"]
mode, path = sys.argv[1], sys.argv[2]
with h5py.File(path, "r+" if mode == "age" else "r") as f:
    fields = ["mesh/nodes", "mesh/elements", "solver/d"] + [
        f"steps/{step}/{name}" for step in f["steps"] for name in
        ("d", "gauss_strain", "nodal_strain", "gauss_stress", "nodal_stress")]
    if mode == "check":
        for name in COUNTS:
            if not isinstance(f.attrs[name], numbers.Integral):
                sys.exit(f"{name} = {f.attrs[name]!r} is not an integer")
        for name in STRINGS:
            if not isinstance(f.attrs[name], str):
                sys.exit(f"{name} is {type(f.attrs[name])}, not str")
        for name in fields:
            if not isinstance(f[name].attrs.get("unit"), str):
                sys.exit(f"{name} has no unit")
        if f["mesh/nodes"].attrs["unit"] != "m" or not f["solver/d"].attrs["unit"].startswith("m, m, rad"):
            sys.exit("mesh/nodes or solver/d has the wrong unit")
        if not np.issubdtype(f["mesh/elements"].dtype, np.integer):
            sys.exit("mesh/elements is not integer")
    else:
        for name in COUNTS:
            f.attrs[name] = np.float64(f.attrs[name])
        for name in fields:
            del f[name].attrs["unit"]
print("ok", mode)
