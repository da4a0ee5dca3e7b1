#!/usr/bin/python3
"""Draw an RVE from a polargrain RVE file (docs/rve_generator.md).

    tools/draw_rve.py rves/cubic_5x5.h5 [--key KEY] [-o rve.png]
    tools/draw_rve.py rves/random_400.h5 --state state.h5[:/group] -o loaded.png

Discs are drawn at their reference positions X (from the centroid); driven boundary
particles are shaded, free particles white; the initial interaction pairs (bonds or
contacts) are drawn as branch lines between centres.

With --state, a deformed state is drawn instead: the group (default "/") must hold
  pairs          (m x 2, int)   the pairs that carry force,
  normal_force   (m)            N of each pair [N/m], tension positive,
and may hold
  displacement   (n x 2)        particle displacements u [m] (drawn magnified by --magnify).
Pair lines are then coloured by N (blue compression, red tension) with width ~ |N|.
"""
import argparse
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402


def fail(message):
    sys.exit(f"draw_rve.py: error: {message}")


def read_rve(path, key):
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        fail(f"{path}: cannot open as HDF5 ({e})")
    with f:
        if "rves" not in f or len(f["rves"]) == 0:
            fail(f"{path}: no /rves group (not an RVE file)")
        keys = sorted(f["rves"].keys())
        if key is None:
            key = keys[0]
        matches = [k for k in keys if k.startswith(key)]
        if len(matches) != 1:
            fail(f"{path}: key {key!r} matches {len(matches)} RVEs (have: {', '.join(k[:12] for k in keys)})")
        g = f["rves"][matches[0]]
        return {
            "key": matches[0],
            "positions": g["positions"][()],
            "radii": g["radii"][()],
            "boundary": g["boundary"][()].astype(bool),
            "pairs": g["pairs"][()].reshape(-1, 2),
            "volume": float(g.attrs["volume"]),
            "porosity": float(g.attrs["porosity"]),
            "type": g.attrs["packing_type"].decode() if isinstance(g.attrs["packing_type"], bytes) else g.attrs["packing_type"],
        }


def read_state(spec, n):
    path, _, group = spec.partition(":")
    group = group or "/"
    try:
        with h5py.File(path, "r") as f:
            g = f[group]
            pairs = g["pairs"][()].reshape(-1, 2)
            force = g["normal_force"][()].reshape(-1)
            u = g["displacement"][()].reshape(-1, 2) if "displacement" in g else np.zeros((n, 2))
    except (OSError, KeyError) as e:
        fail(f"{spec}: cannot read state ({e})")
    if len(force) != len(pairs) or u.shape[0] != n:
        fail(f"{spec}: state sizes do not match the RVE ({len(pairs)} pairs, {len(force)} forces, {u.shape[0]} particles)")
    return pairs, force, u


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("file")
    parser.add_argument("--key", help="RVE key or unique prefix (default: the first)")
    parser.add_argument("--state", help="FILE.h5[:/group] with pairs, normal_force[, displacement]")
    parser.add_argument("--magnify", type=float, default=1.0, help="displacement magnification")
    parser.add_argument("-o", "--output", default="rve.png")
    args = parser.parse_args()

    rve = read_rve(args.file, args.key)
    x = rve["positions"].copy()
    r = rve["radii"]
    pairs, force = rve["pairs"], None
    if args.state:
        pairs, force, u = read_state(args.state, len(r))
        x = x + args.magnify * u

    fig, ax = plt.subplots(figsize=(7, 7))
    discs = [Circle((px, py), pr) for (px, py), pr in zip(x, r)]
    colours = np.where(rve["boundary"], "0.65", "white")
    ax.add_collection(PatchCollection(discs, facecolors=colours, edgecolors="0.2", linewidths=0.6))
    segments = np.stack([x[pairs[:, 0]], x[pairs[:, 1]]], axis=1) if len(pairs) else np.zeros((0, 2, 2))
    if force is None:
        ax.add_collection(LineCollection(segments, colors="tab:green", linewidths=0.8))
    else:
        scale = max(np.abs(force).max(), 1e-300)
        lines = LineCollection(segments, cmap="coolwarm", linewidths=0.5 + 3.0 * np.abs(force) / scale)
        lines.set_array(force)
        lines.set_clim(-scale, scale)
        ax.add_collection(lines)
        fig.colorbar(lines, ax=ax, shrink=0.7, label="normal force N [N/m] (tension > 0)")
    pad = r.max()
    ax.set_xlim(x[:, 0].min() - 2 * pad, x[:, 0].max() + 2 * pad)
    ax.set_ylim(x[:, 1].min() - 2 * pad, x[:, 1].max() + 2 * pad)
    ax.set_aspect("equal")
    ax.set_xlabel("X1 [m]")
    ax.set_ylabel("X2 [m]")
    ax.set_title(f"{rve['type']} {rve['key'][:12]}: {len(r)} discs, {int(rve['boundary'].sum())} driven, "
                 f"{len(rve['pairs'])} pairs, porosity {rve['porosity']:.3f}", fontsize=9)
    fig.savefig(args.output, dpi=150, bbox_inches="tight")
    print(args.output)


if __name__ == "__main__":
    main()
