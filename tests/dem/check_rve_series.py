#!/usr/bin/python3
"""Reads the RVE snapshots of a live DEM run (output.rve_snapshots) with VTK 9 and checks them
against the run (EXPECTED.json, written by tests/fem_driver/rve_snapshots_test.cpp):

  * grains.pvd and contacts.pvd list the step's files with the load factor as timestep, and
    the files carry it as TimeValue;
  * one vertex per grain of the RVE file, the radius array equal to the file's radii;
  * the driven grains sit at the boundary map of the Gauss point's strain,
    u = gamma X + 1/2 (kappa . X) W X, theta = kappa . X (X from the centroid of x - u):
    the files are the chosen point's RVE at that step;
  * the relaxed RVE is in equilibrium: every free grain's resultant contact force is below
    1e-7 of the mean contact force, and the contact forces on each grain (+f on the first,
    -f on the second) sum to its resultant;
  * sum_p pi R_p^2 grain_stress_p / V equals the point's stress in the FEM, the boundary
    form (1/V) sum_driven f_p X_p: the two differ by -(1/V) sum_free F_p X_p (the free
    grains' unbalanced forces), so to 1e-7 of the largest component.

    /usr/bin/python3 tests/dem/check_rve_series.py EXPECTED.json
"""
import json
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader


def fail(message):
    print("FAIL", message)
    sys.exit(1)


def read(path):
    if not os.path.exists(path):
        fail(f"{path} does not exist")
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


def array(data, name):
    a = data.GetArray(name)
    if a is None:
        fail(f"no array {name}")
    return vtk_to_numpy(a)


def close(name, got, want, tol, scale=None):
    got, want = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
    if got.shape != want.shape:
        fail(f"{name}: shape {got.shape}, expected {want.shape}")
    scale = scale if scale is not None else max(np.abs(want).max(), 1e-300)
    error = np.abs(got - want).max() / scale
    if not error <= tol:
        fail(f"{name}: relative error {error:.3e} > {tol:g}: {got} vs {want}")
    return error


expected = json.load(open(sys.argv[1]))
radius = np.array(expected["radius"])
worst = {"stress": 0.0, "balance": 0.0, "boundary map": 0.0}
for p in expected["points"]:
    where = f"{os.path.basename(p['dir'])} step {p['step']}"
    data = {}
    for kind in ("grains", "contacts"):
        entries = ET.parse(os.path.join(p["dir"], f"{kind}.pvd")).getroot().findall("./Collection/DataSet")
        name = f"step_{p['step']:04d}_{kind}.vtp"
        times = [float(e.get("timestep")) for e in entries if e.get("file") == name]
        if times != [p["load_factor"]]:
            fail(f"{where}: {kind}.pvd lists {name} at {times}, expected [{p['load_factor']}]")
        data[kind] = read(os.path.join(p["dir"], name))
        t = vtk_to_numpy(data[kind].GetFieldData().GetArray("TimeValue"))
        close(f"{where}: {kind} TimeValue", t, [p["load_factor"]], 0, 1.0)
    grains, contacts = data["grains"], data["contacts"]
    pd, cd = grains.GetPointData(), contacts.GetCellData()
    n = grains.GetNumberOfPoints()
    if n != len(radius) or grains.GetNumberOfVerts() != n:
        fail(f"{where}: {n} points, {grains.GetNumberOfVerts()} vertices, expected {len(radius)} grains")
    R = array(pd, "radius")
    close(f"{where}: radius", R, radius, 0)

    x = vtk_to_numpy(grains.GetPoints().GetData())[:, :2]
    u = array(pd, "u")[:, :2]
    theta = array(pd, "theta")
    X = x - u
    X = X - ((R**2)[:, None] * X).sum(axis=0) / (R**2).sum()  # the mass centroid (uniform density)
    g11, g22, g12, g21, k1, k2 = p["strain"]
    gamma = np.array([[g11, g12], [g21, g22]])
    kx = X @ np.array([k1, k2])
    WX = np.stack([-X[:, 1], X[:, 0]], axis=1)
    u_map = X @ gamma.T + 0.5 * kx[:, None] * WX
    driven = array(pd, "boundary") == 1
    if driven.sum() == 0 or driven.all():
        fail(f"{where}: {driven.sum()} driven grains of {n}")
    scale_u = np.abs(u_map[driven]).max()
    worst["boundary map"] = max(worst["boundary map"],
                                close(f"{where}: driven u = boundary map", u[driven], u_map[driven], 1e-9, scale_u))
    close(f"{where}: driven theta = kappa . X", theta[driven], kx[driven], 1e-9, max(np.abs(kx).max(), 1e-300))

    F = array(pd, "force")[:, :2]
    f = array(cd, "force")[:, :2]
    active = array(cd, "active") == 1
    mean_force = np.linalg.norm(f[active], axis=1).mean()
    total = np.zeros((n, 2))
    np.add.at(total, array(cd, "first"), f)
    np.add.at(total, array(cd, "second"), -f)
    close(f"{where}: sum of contact forces = resultant", total, F, 1e-9, mean_force)
    worst["balance"] = max(worst["balance"],
                           close(f"{where}: free grains in balance", F[~driven], 0 * F[~driven], 1e-7, mean_force))

    stress = ((np.pi * R**2)[:, None] * array(pd, "grain_stress")).sum(axis=0).reshape(3, 3) / expected["volume"]
    worst["stress"] = max(worst["stress"], close(f"{where}: sum pi R^2 grain_stress / V = the point's stress",
                                                 stress[:2, :2], p["stress"], 1e-7))
    print(f"{where}: {n} grains, {contacts.GetNumberOfLines()} contacts: {int(array(cd, 'bonded').sum())} bonded, "
          f"{int(array(cd, 'broken').sum())} broken, {int(array(cd, 'sliding').sum())} sliding; sigma11 "
          f"{stress[0, 0]:.6e} vs {p['stress'][0][0]:.6e}")
print("worst relative errors:", ", ".join(f"{k} {v:.2e}" for k, v in worst.items()))
print("ok", len(expected["points"]), "snapshots")
