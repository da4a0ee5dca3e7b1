#!/usr/bin/python3
"""A job shard as h5py sees it (tests/database/database_test.cpp):

    check_job_shard_types.py check SHARD   counts are integers, strings UTF-8 (attributes str),
                                           units on the timed and moduli columns
    check_job_shard_types.py age SHARD     rewrites SHARD in the form shards had before: counts
                                           as float64, no unit attributes
"""
import numbers
import sys

import h5py
import numpy as np

COUNTS = ["schema_version", "n_jobs"]
mode, path = sys.argv[1], sys.argv[2]
with h5py.File(path, "r+" if mode == "age" else "r") as f:
    tables = [f[name] for name in ("perturbation", "paths") if name in f]
    if mode == "check":
        for name in COUNTS:
            if not isinstance(f.attrs[name], numbers.Integral):
                sys.exit(f"{name} = {f.attrs[name]!r} is not an integer")
        for name in ("format", "conventions"):
            if not isinstance(f.attrs[name], str):
                sys.exit(f"{name} is {type(f.attrs[name])}, not str")
        for table in tables:
            for name in ("key", "rve_key", "definition", "started", "finished"):
                info = h5py.check_string_dtype(table[name].dtype)
                if info is None or info.encoding != "utf-8":
                    sys.exit(f"{table.name}/{name} is {table[name].dtype}, not UTF-8 strings")
                if not isinstance(table[name].asstr()[0], str):
                    sys.exit(f"{table.name}/{name} does not read as str")
            if table["wall_seconds"].attrs.get("unit") != "s":
                sys.exit(f"{table.name}/wall_seconds has no unit s")
            for name in ("first_row", "n_rows", "has_tangent", "has_condensed_tangent"):
                if name in table and not np.issubdtype(table[name].dtype, np.integer):
                    sys.exit(f"{table.name}/{name} is {table[name].dtype}, not integer")
        if "perturbation" in f:
            moduli = f["perturbation/moduli"]
            if len(moduli.attrs["units"].split(",")) != len(moduli.attrs["columns"].split(",")):
                sys.exit("perturbation/moduli: units and columns differ in number")
    else:
        for name in COUNTS:
            f.attrs[name] = np.float64(f.attrs[name])
        for table in tables:
            for name in table:
                if isinstance(table[name], h5py.Dataset):
                    for unit in ("unit", "units"):
                        if unit in table[name].attrs and name in ("wall_seconds", "started", "finished", "moduli"):
                            del table[name].attrs[unit]
print("ok", mode)
