"""Fitted muscle paths (brachium.fit_paths): polynomials of the crossed coordinates whose value is
the length and whose negative gradient the moment arms. Oracles: a polynomial length recovered
exactly; the model's own paths at postures not fitted; central differences of the fitted
length; OpenSim 4.6 evaluating the exported FunctionBasedPaths (run live)."""

import json
import subprocess
import warnings
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

import brachium
from brachium.analysis.path_fit import FittedPath, PathFitWarning, fit_polynomial
from brachium.errors import InputError, ModelError
from brachium.model import FunctionBasedPath
from brachium.optimal_control import with_fitted_paths
from brachium.path.function_path import polynomial_exponents
from brachium.path_checks import PathWarning, trajectory_checks

from .conftest import REPO, opensim_geometry
from .test_geometry import hinge_model


@pytest.fixture(scope="module")
def arm26_fit(arm26):
    return brachium.fit_paths(arm26, order=6, samples=600)


def test_a_polynomial_length_is_recovered_exactly():
    """l = 0.3 + 0.1 x0 - 0.02 x0 x1^2 + 0.05 x2^3, its moment arms -dl/dx in closed form."""
    x = np.random.default_rng(1).uniform(-1.5, 1.5, (80, 3))
    length = 0.3 + 0.1 * x[:, 0] - 0.02 * x[:, 0] * x[:, 1] ** 2 + 0.05 * x[:, 2] ** 3
    arms = -np.column_stack([0.1 - 0.02 * x[:, 1] ** 2, -0.04 * x[:, 0] * x[:, 1],
                             0.15 * x[:, 2] ** 2])
    coefficients = fit_polynomial(x, length, arms, order=3)
    terms = [tuple(e) for e in polynomial_exponents(3, 3)]
    expected = dict.fromkeys(terms, 0.0) | {(0, 0, 0): 0.3, (1, 0, 0): 0.1, (1, 2, 0): -0.02,
                                             (0, 0, 3): 0.05}
    np.testing.assert_allclose(coefficients, [expected[t] for t in terms], atol=1e-12)
    assert terms[:4] == [(0, 0, 0), (0, 0, 1), (0, 0, 2), (0, 0, 3)]   # OpenSim's order


def test_arm26_fit_against_its_own_paths(arm26, arm26_fit):
    """Errors are measured at postures not fitted: checked again at 400 fresh ones. The elbow's
    one-coordinate muscles fit to 0.1 mm; the two-joint ones carry their paths' corners."""
    errors = arm26_fit.errors.set_index("muscle")
    assert list(errors.index) == arm26.muscle_names
    assert errors.loc["BRA", "coordinates"] == "r_elbow_flex"
    assert errors.loc["TRIlong", "coordinates"] == "r_shoulder_elev r_elbow_flex"
    for muscle in ("TRIlat", "TRImed", "BRA"):
        assert errors.loc[muscle, "length_rms_mm"] < 0.1        # measured 0.025-0.039
    lo, hi = np.array([c.range for c in arm26.coordinates]).T
    q = lo + (hi - lo) * np.random.default_rng(7).random((400, 2))
    fitted, _ = arm26_fit.lengths_and_moment_arms(arm26, q)
    exact = brachium.muscle_tendon_lengths(arm26, q)
    rms = 1000 * np.sqrt(np.mean((fitted - exact) ** 2, axis=0))
    np.testing.assert_allclose(rms, errors["length_rms_mm"], rtol=0.5, atol=0.01)
    assert arm26_fit.success and "6 muscle paths of arm26 fitted" in arm26_fit.message


def test_fitted_moment_arms_are_the_fitted_lengths_derivative(arm26, arm26_fit):
    q, h = np.radians([[40.0, 70.0], [100.0, 20.0]]), 1e-6
    _, arms = arm26_fit.lengths_and_moment_arms(arm26, q)
    for c in range(2):
        step = np.zeros(2)
        step[c] = h
        up, _ = arm26_fit.lengths_and_moment_arms(arm26, q + step)
        down, _ = arm26_fit.lengths_and_moment_arms(arm26, q - step)
        np.testing.assert_allclose(arms[:, :, c], -(up - down) / (2 * h), atol=1e-8)


def test_a_fit_is_saved_and_loaded(arm26, arm26_fit, tmp_path):
    saved = arm26_fit.save(tmp_path / "fit.json")
    loaded = brachium.PathFit.load(saved)
    q = np.radians([[10.0, 90.0]])
    for ours, theirs in zip(loaded.lengths_and_moment_arms(arm26, q),
                            arm26_fit.lengths_and_moment_arms(arm26, q), strict=True):
        np.testing.assert_array_equal(ours, theirs)
    assert loaded.errors.equals(arm26_fit.errors)
    (tmp_path / "bad.json").write_text(json.dumps({"model": "arm26"}))
    with pytest.raises(InputError, match="bad.json: not a path fit saved by brachium"):
        brachium.PathFit.load(tmp_path / "bad.json")


def test_opensim_uses_the_exported_function_based_paths(arm26, arm26_fit, reference,
                                                        opensim_python, tmp_path):
    """OpenSim 4.6 loads the written .osim and gives the fit's lengths and moment arms."""
    target = arm26_fit.write_osim(arm26, reference / "models" / "arm26.osim",
                                  tmp_path / "arm26_fitted.osim")
    assert target.read_text().count("<FunctionBasedPath") == 6
    lo, hi = np.array([c.range for c in arm26.coordinates]).T
    q = lo + (hi - lo) * np.random.default_rng(3).random((50, 2))
    theirs = opensim_geometry(opensim_python, target, q, tmp_path)
    lengths, arms = arm26_fit.lengths_and_moment_arms(arm26, q)
    np.testing.assert_allclose(theirs[:, :, 0], lengths, atol=1e-12)   # measured 1.7e-16 m
    np.testing.assert_allclose(theirs[:, :, 1:], arms, atol=1e-12)     # 8.8e-17 m


def test_outside_its_range_a_fit_warns_naming_the_coordinate(arm26):
    """A fit around a motion (elbow 30-90 deg) used at 100 deg of elbow flexion."""
    rng = np.random.default_rng(2)
    postures = np.column_stack([rng.uniform(-0.5, 1.5, 300), np.radians(rng.uniform(30, 90, 300))])
    postures[:2, 1] = np.radians([30, 90])
    fit = brachium.fit_paths(arm26, order=3, postures=postures)
    with pytest.warns(PathFitWarning, match=r"r_elbow_flex at 1 of 2 postures \(fitted over "
                                            r"30 deg to 90 deg\)"):
        fit.lengths_and_moment_arms(arm26, np.radians([[20.0, 60.0], [20.0, 100.0]]))
    fitted = with_fitted_paths(arm26, fit)          # the ranges travel with the model's paths
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        brachium.lengths_and_moment_arms(fitted, np.radians([[20.0, 60.0], [20.0, 100.0]]))
    lines = {str(w.message) for w in caught if w.category is PathWarning}
    assert lines == {f"{m}: fitted path outside its fitted range at 1 of 2 postures, in "
                     "r_elbow_flex (1) (first: frame 1)" for m in arm26.muscle_names}
    checks = trajectory_checks(fitted, pd.DataFrame({"r_elbow_flex": np.radians([60.0, 95.0])}))
    assert not checks.success and set(checks.flags["coordinate"]) == {"r_elbow_flex"}
    assert "outside its range in r_elbow_flex (1.658)" in checks.frame_messages()[1]
    with pytest.raises(ModelError, match="ranges need one \\(min, max\\) per coordinate"):
        FunctionBasedPath(("flex",), 1, (0.1, 0.2), ((1.0, 0.0),))


def test_bad_input_names_the_option_or_the_muscle(arm26):
    with pytest.raises(InputError, match="order=0: use an integer from 1 to 12"):
        brachium.fit_paths(arm26, order=0)
    with pytest.raises(InputError, match="muscle 'TRIlong': 28 terms of order 6 in 2 "
                                         "coordinates need more than 5 postures"):
        brachium.fit_paths(arm26, order=6, postures=np.full((5, 2), 0.5))
    with pytest.raises(InputError, match="model 'hinge' has no muscles to fit"):
        brachium.fit_paths(replace(hinge_model(), muscles=()))
    with pytest.raises(InputError, match="muscle 'TRIlat' crosses none of the free "
                                         "coordinates: nothing to fit"):
        brachium.fit_paths(arm26.with_locked(["r_elbow_flex"]), order=2, samples=50)
    fitted = FittedPath("flexor", FunctionBasedPath(("flex",), 1, (0.1, 0.2), ((0.0, 1.0),)))
    with pytest.raises(InputError, match="no fitted path for muscle 'other'"):
        brachium.PathFit("hinge", (fitted,), None).path("other")


def test_the_command_writes_the_fit_its_errors_and_the_opensim_model(reference, tmp_path):
    from typer.testing import CliRunner

    from brachium.cli.main import app

    result = CliRunner().invoke(app, ["fit-paths", str(reference / "models" / "arm26.osim"),
                                      "--order", "3", "--samples", "200", "-o",
                                      str(tmp_path / "fit")])
    assert result.exit_code == 0, result.output
    fit = brachium.PathFit.load(tmp_path / "fit" / "fit.json")
    assert [p.order for p in fit.paths] == [3] * 6
    assert (tmp_path / "fit" / "errors.csv").read_text().count("\n") == 7
    written = (tmp_path / "fit" / "arm26_fitted.osim").read_text()
    assert written.count("<FunctionBasedPath") == 6 and "<GeometryPath" not in written


def test_brachium_reads_function_based_paths_back(arm26, arm26_fit, reference, tmp_path):
    """The written .osim loads as a model with FunctionBasedPaths whose lengths and moment arms
    are the fit's (virtual machine and compiled code), and fitting it again at the same order
    recovers its polynomials: a polynomial is its own best fit."""
    target = arm26_fit.write_osim(arm26, reference / "models" / "arm26.osim",
                                  tmp_path / "arm26_fitted.osim")
    fitted = brachium.load_model(target)
    assert all(isinstance(m.path, FunctionBasedPath) for m in fitted.muscles)
    q = np.radians([[30.0, 20.0], [120.0, 100.0], [-60.0, 5.0]])
    expected = arm26_fit.lengths_and_moment_arms(arm26, q)
    for jit in (False, True):
        for ours, theirs in zip(brachium.lengths_and_moment_arms(fitted, q, jit=jit), expected,
                                strict=True):
            np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-12)
    again = brachium.fit_paths(fitted, order=6, samples=300)
    assert (again.errors[["length_max_mm", "moment_arm_max_mm"]] < 1e-6).all().all()
    np.testing.assert_allclose(again.path("BRA").coefficients,
                               arm26_fit.path("BRA").coefficients, rtol=1e-6, atol=1e-9)


def test_bad_function_based_paths_name_the_file_line_and_element(arm26_fit, arm26, reference,
                                                                tmp_path):
    from brachium.errors import OsimError

    good = arm26_fit.write_osim(arm26, reference / "models" / "arm26.osim",
                                tmp_path / "good.osim").read_text()
    cases = {
        "<order>6</order>": ("<order>5</order>", "a polynomial of order 5 in 2 coordinates has "
                             "21 coefficients, got 28"),
        "<MultivariatePolynomialFunction>": ("<Constant><value>0.3</value></Constant>"
                                             "<MultivariatePolynomialFunction>",
                                             "length_function must be a "
                                             "MultivariatePolynomialFunction, got Constant"),
        "/jointset/r_elbow/r_elbow_flex</coordinate_paths>": (
            "/jointset/r_elbow/r_wrist</coordinate_paths>", "depends on unknown coordinate "
            "'r_wrist'"),
    }
    for old, (new, message) in cases.items():
        bad = tmp_path / "bad.osim"
        bad.write_text(good.replace(old, new, 1))
        with pytest.raises((OsimError, brachium.ModelError), match=message) as error:
            brachium.load_model(bad)
        assert "bad.osim" in str(error.value)


def test_brachium_reads_opensims_own_fitted_paths(reference, opensim_python, tmp_path):
    """OpenSim 4.6's PolynomialPathFitter fits arm26 and writes the model with its
    FunctionBasedPaths (bench/opensim_path_fitter_worker.py); brachium reads that file and gives
    OpenSim's lengths and moment arms of it."""
    target = tmp_path / "arm26_opensim_fit.osim"
    subprocess.run([opensim_python, str(REPO / "bench" / "opensim_path_fitter_worker.py"),
                    str(reference / "models" / "arm26.osim"), str(tmp_path / "fit"),
                    str(target)], check=True, capture_output=True)
    model = brachium.load_model(target)
    assert all(isinstance(m.path, FunctionBasedPath) for m in model.muscles)
    lo, hi = np.array([c.range for c in model.coordinates]).T
    q = lo + (hi - lo) * np.random.default_rng(3).uniform(0.2, 0.8, (40, 2))
    theirs = opensim_geometry(opensim_python, target, q, tmp_path)
    lengths, arms = brachium.lengths_and_moment_arms(model, q)
    np.testing.assert_allclose(lengths, theirs[:, :, 0], atol=1e-12)    # measured 1.7e-16 m
    np.testing.assert_allclose(arms, theirs[:, :, 1:], atol=1e-12)      # 6.9e-17 m


def test_a_fit_around_a_motion_is_accurate_along_it(arm26, reference):
    """Around the tutorial's IK motion (shoulder near 0, elbow 0-90 deg), within 10 deg: every
    muscle within 0.1 mm RMS of its path at the motion's own 121 frames (measured <= 0.08 mm;
    over the whole range the two-joint muscles are 1.2-2.3 mm off), and the ranges it was fitted
    over are the motion's, widened by the spread."""
    motion = (reference / "arm26" / "OutputReference" / "InverseKinematics" /
              "arm26_InverseKinematics.mot")
    fit = brachium.fit_paths(arm26, order=4, samples=500, motion=motion)
    assert (fit.errors["length_rms_mm"] < 0.1).all()
    from brachium.io.storage import read_storage
    from brachium.validation.motion import motion_coordinates

    lo, hi = np.array([c.range for c in arm26.coordinates]).T
    frames = np.clip(motion_coordinates(arm26, read_storage(motion)), lo, hi)  # 0.05 deg out
    ours, _ = fit.lengths_and_moment_arms(arm26, frames)
    exact = brachium.muscle_tendon_lengths(arm26, frames)
    assert 1000 * np.sqrt(np.mean((ours - exact) ** 2, axis=0)).max() < 0.1
    shoulder = np.degrees(fit.path("TRIlong").ranges[0])
    assert -10.1 < shoulder[0] < -9.5 and 9.5 < shoulder[1] < 10.1
    with pytest.raises(InputError, match="give postures or a motion to fit around, not both"):
        brachium.fit_paths(arm26, postures=frames, motion=motion)
