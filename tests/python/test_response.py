"""identify() and stress() through rve_sampler's C++ code, against the moduli the campaign
stored and against the identified tangent."""
import numpy
import pytest

import polargrain


@pytest.mark.parametrize("boundary", ["relaxed", "affine"])
def test_identify_is_the_campaigns_stored_moduli(database, boundary):
    db = polargrain.Database(database)
    stored = db.moduli(boundary=boundary, radius=0.05).iloc[0]
    ours = polargrain.identify(db.read_rve(stored["rve_key"]), boundary=boundary)
    for name in ["lambda", "mu", "kappa", "gamma", "E", "nu", "G", "N", "l", "l_over_R"]:
        assert ours[name] == pytest.approx(stored[name], rel=1e-12, abs=0), name
    assert ours["fit_residual"] == pytest.approx(stored["fit_residual"], rel=1e-12, abs=1e-14)
    D = numpy.array([[stored[f"D{i}{j}"] for j in range(1, 7)] for i in range(1, 7)])
    scale = numpy.abs(D).max()
    assert numpy.abs(ours["D"] - D).max() <= 1e-12 * scale


def test_stress_of_a_small_strain_is_the_identified_tangent_times_it(database):
    db = polargrain.Database(database)
    rve_key = db.moduli(boundary="relaxed", radius=0.05)["rve_key"].iloc[0]
    identified = db.identification(rve_key)
    rve = db.read_rve(rve_key)
    # A strain far below the bond strength: S = D E (the bonds respond linearly; measured 4e-16).
    E = numpy.array([2e-7, -1e-7, 3e-7, 1e-7, 1e-6, -2e-6])
    r = polargrain.stress(rve, E, boundary="relaxed")
    expected = identified["D"] @ E
    S6 = r["S"][[0, 1, 3, 4, 5, 6]]
    assert numpy.abs(S6 - expected).max() <= 1e-9 * numpy.abs(expected).max()
    assert r["sigma"][0, 1] == r["S"][3] and r["sigma"][1, 0] == r["S"][4]
    assert list(r["couple_stress"]) == list(r["S"][5:7])
    # The tangent at that state is the identified D (the consistent form: D = condensed tangent).
    assert numpy.abs(r["tangent"] - identified["D"]).max() <= 1e-9 * numpy.abs(identified["D"]).max()
    assert r["tangent_source"] == "condensed"


def test_bad_input_is_one_line(database):
    rve = polargrain.Database(database).read_rve(polargrain.Database(database).rves()["rve_key"].iloc[0])
    with pytest.raises(ValueError, match="6-vector"):
        polargrain.stress(rve, [0.0] * 5)
    with pytest.raises(polargrain.Error, match="boundary"):
        polargrain.identify(rve, boundary="sideways")
