#!/usr/bin/python3
"""List what ParaView sees in a fem_driver run: the .pvd collection and its .vtu files.

    /usr/bin/python3 tools/examples/read_vtu.py output/fem/hole_elastic/solution.pvd

Standard library XML and numpy only (the VTU files are ASCII XML UnstructuredGrid, one per
load step; the .pvd "timestep" is the load factor). Prints the steps, the point and cell
counts and every point-data array with its component count and range. Run by
tests/tools/examples_test.py, which checks what it prints.
"""
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

pvd = Path(sys.argv[1])
datasets = ET.parse(pvd).getroot().find("Collection").findall("DataSet")
for ds in datasets:
    print("dataset", ds.get("file"), "load_factor", float(ds.get("timestep")))

last = ET.parse(pvd.parent / datasets[-1].get("file")).getroot()
piece = last.find("UnstructuredGrid/Piece")
print("points", int(piece.get("NumberOfPoints")), "cells", int(piece.get("NumberOfCells")))
types = np.array(piece.find("Cells/DataArray[@Name='types']").text.split(), dtype=int)
print("cell_types", " ".join(str(t) for t in np.unique(types)))   # 9 = VTK_QUAD
for array in piece.find("PointData").findall("DataArray"):
    components = int(array.get("NumberOfComponents", "1"))
    values = np.array(array.text.split(), dtype=float).reshape(-1, components)
    print(f"field {array.get('Name')} components {components} "
          f"min {values.min():.6g} max {values.max():.6g}")
