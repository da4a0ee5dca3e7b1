#!/usr/bin/python3
"""Reads the grains and contacts of a DEM state (dem/rve/rve_vtk.hpp) with VTK 9 and checks
them against the expectations of tests/rve_generator/rve_vtk_test.cpp (EXPECTED.json, written
by the test from dem):

  * the grains file has one vertex per disc at centroid + X + u, the radius, u and theta;
  * sum_p pi R_p^2 grain_stress_p / V equals the RVE's homogenized stress (eq 8, dem's
    homogenize(): an independent sum over the contacts);
  * the contacts file has one line per pair, the bonded/broken/active counts of dem and,
    for every pair, the first grain's share of the resultant: sum of the line forces on a
    grain (+f on the first, -f on the second) = the grain's resultant force;
  * a periodic lattice (translation_invariant): every grain's stress is the same;
  * the relaxed state is in equilibrium: every free grain's resultant is below 1e-8 of the
    mean contact force, and sum_p pi R_p^2 grain_stress_p / V equals the boundary form of
    the homogenized stress (reactions of the driven grains) to 1e-8: the two differ by
    -(1/V) sum_free F_p X_p, the free grains' unbalanced forces.

    /usr/bin/python3 tests/rve_generator/check_rve_vtk.py GRAINS.vtp CONTACTS.vtp EXPECTED.json
"""
import json
import sys

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader


def read(path):
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


def fail(message):
    print("FAIL", message)
    sys.exit(1)


def close(name, got, want, tol, scale=None):
    got, want = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
    if got.shape != want.shape:
        fail(f"{name}: shape {got.shape}, expected {want.shape}")
    scale = scale if scale is not None else max(np.abs(want).max(), 1e-300)
    if np.abs(got - want).max() > tol * scale:
        fail(f"{name}: {got} vs {want}")


grains, contacts = read(sys.argv[1]), read(sys.argv[2])
expected = json.load(open(sys.argv[3]))
n = grains.GetNumberOfPoints()
if n != expected["grains"] or grains.GetNumberOfVerts() != n:
    fail(f"grains: {n} points, {grains.GetNumberOfVerts()} vertices, expected {expected['grains']}")
pd = grains.GetPointData()
array = lambda data, name: vtk_to_numpy(data.GetArray(name))
close("centres", vtk_to_numpy(grains.GetPoints().GetData()), expected["centres"], 1e-15)
close("radius", array(pd, "radius"), expected["radius"], 0)
close("u", array(pd, "u")[:, :2], expected["u"], 0)
close("theta", array(pd, "theta"), expected["theta"], 0)
R = array(pd, "radius")
stress = (np.pi * R**2)[:, None] * array(pd, "grain_stress")
sigma = stress.sum(axis=0).reshape(3, 3) / expected["volume"]
close("sum pi R^2 grain_stress / V", sigma[:2, :2], np.array(expected["sigma"]), 1e-9)
if expected.get("translation_invariant"):
    # A periodic lattice under a uniform strain: every grain is every other's translate, so
    # each one's stress is the same (an image's share folded onto the wrong grain breaks it).
    per_grain = array(pd, "grain_stress")
    close("every grain's stress equal (periodic lattice)", per_grain, np.tile(per_grain.mean(axis=0), (n, 1)), 1e-9,
          np.abs(per_grain).max())
close("sum pi R^2 grain_stress / V vs the boundary form", sigma[:2, :2], np.array(expected["boundary_sigma"]), 1e-8)
free = array(pd, "boundary") == 0
if free.sum() == 0:
    fail("no free grain")
unbalanced = np.linalg.norm(array(pd, "force")[free, :2], axis=1).max()
if not unbalanced < 1e-8 * expected["mean_contact_force"]:
    fail(f"free grain out of balance: |F| = {unbalanced} vs mean contact force {expected['mean_contact_force']}")

m = contacts.GetNumberOfCells()
if m != expected["pairs"] or contacts.GetNumberOfLines() != m:
    fail(f"contacts: {m} cells, expected {expected['pairs']} lines")
cd = contacts.GetCellData()
for flag in ("bonded", "broken", "active", "sliding"):
    if int(array(cd, flag).sum()) != expected[flag]:
        fail(f"{flag}: {int(array(cd, flag).sum())}, expected {expected[flag]}")
lines = vtk_to_numpy(contacts.GetLines().GetConnectivityArray()).reshape(-1, 2)
ends = vtk_to_numpy(contacts.GetPoints().GetData())
force = array(cd, "force")[:, :2]
total = np.zeros((n, 2))
first, second = np.array(expected["first"]), np.array(expected["second"])
close("first and second", np.stack([array(cd, "first"), array(cd, "second")], axis=1), np.stack([first, second], axis=1), 0)
close("line ends", np.concatenate([ends[lines[:, 0]], ends[lines[:, 1]]], axis=1), expected["ends"], 1e-15)
if int(array(cd, "image").sum()) != expected["images"]:
    fail(f"image: {int(array(cd, 'image').sum())}, expected {expected['images']}")
np.add.at(total, first, force)
np.add.at(total, second, -force)
# Relative to the mean contact force: a periodic cell has no reactions, every resultant ~ 0.
close("sum of line forces on each grain = its resultant", total, expected["resultant"], 1e-9,
      expected["mean_contact_force"])
close("normal and shear forces", np.stack([array(cd, "normal_force"), array(cd, "shear_force")], axis=1),
      expected["normal_shear"], 1e-12)
print("ok", n, "grains,", m, "contacts")
