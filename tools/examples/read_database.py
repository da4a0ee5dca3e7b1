#!/usr/bin/python3
"""Read an RVE response database (docs/database.md) with sqlite3, h5py and numpy alone.

    /usr/bin/python3 tools/examples/read_database.py output/databases/identify_cubic_5x5

The catalog (catalog.sqlite) says what exists; responses.h5 links every RVE and job shard
(schema 2: a done job is one row of its shard's table). For each RVE this prints the latest identified moduli of each boundary mode from
the catalog, checks them against the job's row in its HDF5 shard, and recomputes N and l from the
fitted Eringen constants (docs/conventions.md §3). Then the campaigns. Run by
tests/tools/examples_test.py, which checks what it prints.
"""
import json
import math
import sqlite3
import sys

import h5py
import numpy as np

db = sys.argv[1]
text = lambda v: v.decode() if isinstance(v, bytes) else str(v)
# Read-only: a reader never changes the database (mode=ro works once no writer was killed
# mid-transaction; rvedb and fem_driver handle that case).
catalog = sqlite3.connect(f"file:{db}/catalog.sqlite?mode=ro", uri=True)

with h5py.File(f"{db}/responses.h5", "r") as index:
    print("index", text(index.attrs["format"]), "rves", int(index.attrs["n_rves"]),
          "jobs", int(index.attrs["n_jobs"]))
    for key, n, radius, volume in catalog.execute(
            "SELECT key, n_particles, mean_radius, volume FROM rves ORDER BY key"):
        radii = index["rves"][key]["radii"][()]       # through the external link to the shard
        print("rve", key[:12], "particles", n, "mean_radius", radius, "volume", volume,
              "radii_in_shard", radii.shape[0])
        for boundary in ("relaxed", "affine"):
            row = catalog.execute(
                "SELECT m.job_key, m.lambda, m.mu, m.kappa, m.gamma, m.E, m.nu, m.N, m.l, m.D, j.shard, j.shard_row "
                "FROM moduli m JOIN jobs j ON j.key = m.job_key "
                "WHERE m.rve_key = ? AND m.boundary = ? AND j.status = 'done' "
                "ORDER BY j.finished DESC LIMIT 1", (key, boundary)).fetchone()
            if row is None:
                print(" ", boundary, "none")
                continue
            job_key, lam, mu, kappa, gamma, E, nu, N, l, D, shard, shard_row = row
            table = index[shard]["perturbation"]         # the job is row shard_row of its shard's table
            assert text(table["key"][shard_row]) == job_key
            D_h5 = table["D"][shard_row]                 # 6 x 6, gamma11 gamma22 gamma12 gamma21 kappa31 kappa32
            assert np.array_equal(D_h5, np.array(json.loads(D)))
            assert text(table["boundary"][shard_row]) == boundary
            G = mu + kappa / 2
            print(" ", boundary, "job", job_key[:12], "E", E, "nu", nu, "N", N, "l", l)
            print(" ", boundary, "recomputed N", math.sqrt(kappa / (2 * (mu + kappa))),
                  "l", math.sqrt(gamma / (4 * G)), "D11", float(D_h5[0, 0]))

for name, started, finished, n_jobs, n_reused in catalog.execute(
        "SELECT c.name, c.started, c.finished, COUNT(cj.job_key), SUM(cj.reused) "
        "FROM campaigns c LEFT JOIN campaign_jobs cj ON cj.campaign_id = c.id "
        "GROUP BY c.id ORDER BY c.id"):
    print("campaign", name, "jobs", n_jobs, "reused", n_reused, "finished", finished is not None)
