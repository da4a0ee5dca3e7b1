#!/usr/bin/python3
"""Independent static check of a polargrain packing file: number of touching pairs and the
contact (virial) stress of the linear normal springs, from positions and radii alone.

    packing_stress.py PACKING KN
prints: discs N contacts C pressure P pxx PXX pyy PYY pxy PXY packing_fraction PHI

Stress per unit thickness, compression positive (LAMMPS sign): p_ab = (1/A) sum_c f_a l_b with
f = kn * overlap * n along the branch l = x_a - x_b of length d, overlap = R_a + R_b - d > 0,
pressure = (pxx + pyy) / 2. This is what LAMMPS prints at step 0 (compute pressure NULL virial)
and what polargrain must reproduce before any step is taken.
"""
import sys

import numpy as np
from scipy.spatial import cKDTree

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from convert import fail, read_packing  # noqa: E402


def main(argv):
    if len(argv) != 2:
        fail("usage: packing_stress.py PACKING KN")
    (xlo, xhi, ylo, yhi), discs = read_packing(argv[0])
    kn = float(argv[1])
    d = np.array(discs)
    lx, ly = xhi - xlo, yhi - ylo
    # cKDTree's periodic box needs coordinates in [0, L)
    pos = np.column_stack(((d[:, 0] - xlo) % lx, (d[:, 1] - ylo) % ly))
    radius = d[:, 2]
    tree = cKDTree(pos, boxsize=[lx, ly])
    pairs = tree.query_pairs(2.0 * radius.max(), output_type="ndarray")
    a, b = pairs[:, 0], pairs[:, 1]
    branch = pos[a] - pos[b]
    branch -= np.rint(branch / [lx, ly]) * [lx, ly]  # minimum image
    dist = np.hypot(branch[:, 0], branch[:, 1])
    overlap = radius[a] + radius[b] - dist
    touching = overlap > 0.0
    branch, dist, overlap = branch[touching], dist[touching], overlap[touching]
    force = (kn * overlap / dist)[:, None] * branch  # repulsive, along the branch
    area = lx * ly
    p = np.einsum("ca,cb->ab", force, branch) / area
    phi = np.pi * np.sum(radius**2) / area
    print(f"discs {len(radius)} contacts {int(touching.sum())} pressure {0.5 * (p[0, 0] + p[1, 1]):.10g} "
          f"pxx {p[0, 0]:.10g} pyy {p[1, 1]:.10g} pxy {p[0, 1]:.10g} packing_fraction {phi:.6f}")


if __name__ == "__main__":
    main(sys.argv[1:])
