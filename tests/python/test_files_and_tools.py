"""read_rve, read_results and run() against the files and messages of the CLIs."""
import json
import math
import os
import subprocess
import sys

import numpy
import pytest

import polargrain
from conftest import SOURCE, run_cli


def test_read_rve_is_the_lattice(rve_file):
    rve = polargrain.read_rve(rve_file)
    assert rve.key == polargrain.rve_keys(rve_file)[0]
    # configs/rve/cubic_5x5.json: 5 x 5 discs of R = 0.05 m at spacing 2R, centred.
    assert rve.positions.shape == (25, 2) and rve.radii.shape == (25,)
    assert numpy.all(rve.radii == 0.05)
    assert numpy.allclose(sorted(set(numpy.round(rve.positions[:, 0], 12))), [-0.2, -0.1, 0.0, 0.1, 0.2])
    assert int(rve.boundary.sum()) == 16  # the outer ring of a 5 x 5 lattice
    assert rve.pairs.shape == (rve.statistics["n_pairs"], 2)
    assert numpy.all(rve.pairs[:, 0] < rve.pairs[:, 1])
    # A square lattice's discs own squares of side 2R: V = 25 (2R)^2, porosity 1 - pi/4.
    assert rve.volume == pytest.approx(25 * 0.1 ** 2, rel=1e-12)
    assert rve.statistics["porosity"] == pytest.approx(1 - math.pi / 4, rel=1e-12)
    assert json.loads(rve.material_json)["law"] == "cohesive_bond"


def test_read_rve_of_a_missing_file_is_one_line(tmp_path):
    with pytest.raises(polargrain.Error) as error:
        polargrain.read_rve(tmp_path / "none.h5")
    assert "none.h5" in str(error.value) and "\n" not in str(error.value)


def test_read_results_of_a_fem_run(tmp_path):
    out = tmp_path / "fem"
    polargrain.run("fem_driver", SOURCE / "configs/fem/hole_elastic.json",
                   {"output.dir": str(out), "mesh.n_radial": 16, "mesh.n_circumferential": 8,
                    "mesh.radial_growth": 1.3, "loading.steps": 2, "output.vtu": False},
                   args=["--log-level", "warn"], cwd=tmp_path)
    results = polargrain.read_results(out)
    summary = json.loads((out / "summary.json").read_text())
    mesh = results["mesh"]
    assert mesh["nodes"].shape == (summary["n_nodes"], 2)
    assert mesh["elements"].shape == (summary["n_elements"], 4)
    assert results["gauss_points"]["positions"].shape == (4 * summary["n_elements"], 2)
    assert len(results["steps"]) == summary["steps"] == 2
    last = results["steps"][-1]
    assert last["load_factor"] == pytest.approx(1.0)
    assert last["d"].shape == (summary["n_nodes"], 3)
    assert last["gauss_stress"].shape == (4 * summary["n_elements"], 7)
    # Linear elasticity: step 2 (load factor 1) is twice step 1 (load factor 1/2).
    first = results["steps"][0]
    assert numpy.abs(last["d"] - 2 * first["d"]).max() <= 1e-9 * numpy.abs(last["d"]).max()


def test_run_raises_the_clis_one_line_message(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"name": "x", "database": "db", "rves": [], "jobs": []}')
    cli = run_cli("rve_sampler", bad, check=False)
    assert cli.returncode != 0
    with pytest.raises(polargrain.Error) as error:
        polargrain.run("rve_sampler", bad)
    assert str(error.value) == cli.stderr.strip().splitlines()[-1]
    assert error.value.returncode == cli.returncode
    with pytest.raises(polargrain.Error, match="unknown tool"):
        polargrain.run("frobnicate", bad)
    with pytest.raises(polargrain.Error, match="no executable"):
        polargrain.run("rve_sampler", bad, executable=tmp_path / "missing")


def test_run_passes_overrides_as_set(database, tmp_path):
    done = polargrain.run("rvedb", args=["list", "--db", database, "--json"])
    assert len(json.loads(done.stdout)) == 2
    config = SOURCE / "configs/rve/cubic_5x5.json"
    polargrain.run("rve_generator", config, {"output": str(tmp_path / "r.h5"), "packing.count": [3, 3]},
                   args=["--log-level", "warn"], cwd=tmp_path)
    assert polargrain.read_rve(tmp_path / "r.h5").positions.shape == (9, 2)
    assert not math.isnan(polargrain.read_rve(tmp_path / "r.h5").volume)


def test_the_installed_package_imports_and_finds_the_installed_tools(tmp_path):
    # ctest passes the build tree; run by hand without it, there is nothing to install.
    cmake, build = os.environ.get("POLARGRAIN_TEST_CMAKE"), os.environ.get("POLARGRAIN_TEST_BUILD_DIR")
    if not cmake or not build:
        pytest.skip("run through ctest (python_package), which names the build tree")
    prefix = tmp_path / "prefix"
    subprocess.run([cmake, "--install", build, "--component", "python", "--prefix", str(prefix)], check=True,
                   capture_output=True)
    site = prefix / os.environ["POLARGRAIN_TEST_PYTHON_INSTALL_DIR"]
    environment = dict(os.environ, PYTHONPATH=str(site))
    done = subprocess.run([sys.executable, "-c", "import polargrain; print(polargrain.__file__); "
                           "print(polargrain.tool_path('rvedb')); print(polargrain.schema_version)"],
                          capture_output=True, text=True, env=environment, cwd=tmp_path, check=True)
    package, rvedb, version = done.stdout.split()
    assert package == str(site / "polargrain" / "__init__.py")
    assert rvedb == str(prefix / "bin" / "rvedb")
    assert version == "5"  # database::schema_version (catalog schema 5: jobs.key_version)
