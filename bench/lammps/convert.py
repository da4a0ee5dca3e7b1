#!/usr/bin/python3
"""Converters between LAMMPS files and polargrain's plain packing format.

polargrain packing format (read by dem_explicit_throughput --packing FILE):
    lines starting with '#' are comments
    box XLO XHI YLO YHI          (periodic in x and y)
    x y radius                   (one line per disc)

Subcommands:
    dump-to-packing DUMP OUT     LAMMPS `write_dump custom id x y radius` -> packing
    packing-to-data PACKING OUT RHO
                                 packing -> LAMMPS data file (atom_style sphere), so that the
                                 LAMMPS benchmark reads exactly the numbers polargrain reads.
All numbers are written with 17 significant digits (exact round trip of doubles).
"""
import math
import sys


def fail(message):
    sys.exit(f"convert.py: error: {message}")


def read_dump(path):
    with open(path) as f:
        lines = f.read().splitlines()
    try:
        natoms = int(lines[lines.index("ITEM: NUMBER OF ATOMS") + 1])
        ibox = next(i for i, l in enumerate(lines) if l.startswith("ITEM: BOX BOUNDS"))
        if lines[ibox].split()[3:5] != ["pp", "pp"]:
            fail(f"{path}: box must be periodic in x and y, got '{lines[ibox]}'")
        xlo, xhi = (float(v) for v in lines[ibox + 1].split()[:2])
        ylo, yhi = (float(v) for v in lines[ibox + 2].split()[:2])
        iatoms = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    except (ValueError, StopIteration, IndexError):
        fail(f"{path}: not a LAMMPS dump with NUMBER OF ATOMS, BOX BOUNDS and ATOMS items")
    columns = lines[iatoms].split()[2:]
    if columns != ["id", "x", "y", "radius"]:
        fail(f"{path}: expected columns 'id x y radius', got '{' '.join(columns)}'")
    rows = [l.split() for l in lines[iatoms + 1:] if l.strip()]
    if len(rows) != natoms:
        fail(f"{path}: header says {natoms} atoms, found {len(rows)} lines (truncated file?)")
    discs = []
    for n, row in enumerate(rows, start=iatoms + 2):
        if len(row) != 4:
            fail(f"{path}:{n}: expected 4 columns, got {len(row)}")
        atom_id, x, y, r = int(row[0]), float(row[1]), float(row[2]), float(row[3])
        discs.append((atom_id, x, y, r))
    discs.sort()  # by LAMMPS atom id: a deterministic order
    return (xlo, xhi, ylo, yhi), [(x, y, r) for _, x, y, r in discs]


def read_packing(path):
    box, discs = None, []
    with open(path) as f:
        for n, line in enumerate(f, start=1):
            words = line.split()
            if not words or words[0].startswith("#"):
                continue
            if words[0] == "box":
                if box is not None or len(words) != 5:
                    fail(f"{path}:{n}: expected one line 'box XLO XHI YLO YHI'")
                box = tuple(float(v) for v in words[1:])
                if not (all(math.isfinite(v) for v in box) and box[1] > box[0] and box[3] > box[2]):
                    fail(f"{path}:{n}: box needs XHI > XLO and YHI > YLO, finite")
                continue
            if len(words) != 3:
                fail(f"{path}:{n}: expected 'x y radius', got {len(words)} columns")
            x, y, r = (float(v) for v in words)
            if not all(math.isfinite(v) for v in (x, y, r)) or r <= 0.0:
                fail(f"{path}:{n}: radius must be > 0 and all values finite")
            discs.append((x, y, r))
    if box is None:
        fail(f"{path}: no 'box XLO XHI YLO YHI' line")
    if not discs:
        fail(f"{path}: no discs")
    return box, discs


def write_packing(path, box, discs, source):
    with open(path, "w") as f:
        f.write(f"# polargrain packing: {len(discs)} discs, made by LAMMPS ({source})\n")
        f.write("# box XLO XHI YLO YHI (periodic in x and y), then x y radius per disc, SI units\n")
        f.write("box " + " ".join(f"{v:.17g}" for v in box) + "\n")
        for x, y, r in discs:
            f.write(f"{x:.17g} {y:.17g} {r:.17g}\n")


def write_data(path, box, discs, rho):
    xlo, xhi, ylo, yhi = box
    with open(path, "w") as f:
        f.write(f"LAMMPS data file from a polargrain packing ({len(discs)} discs)\n\n")
        f.write(f"{len(discs)} atoms\n1 atom types\n\n")
        f.write(f"{xlo:.17g} {xhi:.17g} xlo xhi\n{ylo:.17g} {yhi:.17g} ylo yhi\n")
        f.write("-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n")
        # columns: id type diameter density x y z. read_data turns density into a 3D sphere
        # mass (density 4/3 pi R^3); the deck overrides it with `set ... density/disc RHO`.
        for i, (x, y, r) in enumerate(discs, start=1):
            f.write(f"{i} 1 {2.0 * r:.17g} {rho:.17g} {x:.17g} {y:.17g} 0\n")


def main(argv):
    if len(argv) == 3 and argv[0] == "dump-to-packing":
        box, discs = read_dump(argv[1])
        write_packing(argv[2], box, discs, argv[1])
    elif len(argv) == 4 and argv[0] == "packing-to-data":
        box, discs = read_packing(argv[1])
        write_data(argv[2], box, discs, float(argv[3]))
    else:
        fail("usage: convert.py dump-to-packing DUMP OUT | packing-to-data PACKING OUT RHO")


if __name__ == "__main__":
    main(sys.argv[1:])
