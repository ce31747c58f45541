"""arm26 muscle-tendon lengths and moment arms against OpenSim 4.6.

Oracles (../shared/reference/opensim/): arm26_geometry.csv (OpenSim lengths at shoulder
{0, 45, 90} deg x elbow 0:5:130 deg) and arm26_momentarm_fdcheck.csv (-dL/dq by central
differences of OpenSim's lengths, column minus_dL_dq_fd). OpenSim's own computeMomentArm is not
used as the oracle: it departs from -dL/dq where an ellipsoid wrap is active.

OpenSim fault, detected and not copied: for TRIlong at shoulder 90 deg, OpenSim's reported length
is 3.77 mm longer than the path it has built (its own points and surface arcs). There the oracle
is that path's length, recorded in golden/arm26_path_lengths.csv by
golden/make_arm26_path_lengths.py, with its central-difference derivative.
"""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import brachium

LENGTH_TOLERANCE = 0.05e-3       # m, the (README table)
MOMENT_ARM_TOLERANCE = 0.1e-3    # m, the issue's
#: measured: lengths 2.7e-8 m (TRIlong), 2.7e-9 m (BIClong), <= 5e-11 m for the others (their
#: ellipsoid wraps' tangent iterations); moment arms 7.5e-8 m
ELLIPSOID_LENGTH, OTHER_LENGTH, MEASURED_MOMENT_ARM = 2e-7, 5e-10, 5e-7
FD_SELF_TOLERANCE = 1e-8         # m, our AD moment arms vs finite differences of our lengths
                                 # (measured 1.7e-9: the difference's roundoff, eps l / h)
CONSISTENT = 1e-6                # m: OpenSim's reported length agrees with its own path
GOLDEN = Path(__file__).with_name("golden") / "arm26_path_lengths.csv"


@pytest.fixture(scope="module")
def geometry(reference):
    return pd.read_csv(reference / "opensim" / "arm26_geometry.csv")


@pytest.fixture(scope="module")
def fdcheck(reference):
    return pd.read_csv(reference / "opensim" / "arm26_momentarm_fdcheck.csv")


@pytest.fixture(scope="module")
def golden():
    """OpenSim's reported length and the length of its own final path, per posture and muscle."""
    table = pd.read_csv(GOLDEN)
    table["inconsistent"] = (table.reported_length - table.path_length).abs() > CONSISTENT
    return table


def _inconsistent(golden, frame, muscle):
    """True where OpenSim's reported length is not the length of its own path."""
    bad = golden[golden.inconsistent & (golden.muscle == muscle)]
    keys = set(zip(bad.shoulder_deg, bad.elbow_deg, strict=True))
    return np.array([(a, b) in keys for a, b in zip(frame.shoulder_deg, frame.elbow_deg,
                                                   strict=True)])


def test_opensim_length_fault_is_where_we_expect(golden):
    bad = golden[golden.inconsistent]
    assert set(bad.muscle) == {"TRIlong"} and set(bad.shoulder_deg) == {90.0}
    np.testing.assert_allclose(bad.reported_length - bad.path_length, 3.774e-3, atol=2e-6)


def _q(frame, shoulder="shoulder_deg", elbow="elbow_deg"):
    return np.radians(frame[[shoulder, elbow]].to_numpy(float))


def test_lengths_match_opensim_at_all_81_postures(arm26, geometry, golden, measured):
    ours = brachium.muscle_tendon_lengths(arm26, _q(geometry))
    assert ours.shape == (81, 6)
    largest = 0.0
    path = golden[golden.coord == "r_elbow_flex"].set_index(["shoulder_deg", "elbow_deg",
                                                              "muscle"]).path_length
    for j, name in enumerate(arm26.muscle_names):
        expected = geometry[f"{name}_length"].to_numpy().copy()
        bad = _inconsistent(golden, geometry, name)
        expected[bad] = [path[(a, b, name)] for a, b in
                         zip(geometry.shoulder_deg[bad], geometry.elbow_deg[bad], strict=True)]
        error = np.abs(ours[:, j] - expected)
        worst = int(error.argmax())
        assert error.max() < LENGTH_TOLERANCE, (
            f"{name}: {error.max() * 1e3:.4f} mm off at shoulder "
            f"{geometry.shoulder_deg[worst]} deg, elbow {geometry.elbow_deg[worst]} deg")
        assert error.max() < (ELLIPSOID_LENGTH if name in ("TRIlong", "BIClong")
                              else OTHER_LENGTH), name
        largest = max(largest, error.max())
    measured("arm26: muscle-tendon lengths, 6 muscles at 81 postures", f"{largest * 1e3:.1e} mm",
             oracle="OpenSim 4.6 lengths (the length of its built path where its reported one "
             "is not)", tolerance="0.05 mm")


def test_moment_arms_match_opensim_length_derivatives(arm26, fdcheck, golden, measured):
    q = _q(fdcheck)
    arms = brachium.moment_arms(arm26, q)
    muscle = fdcheck.muscle.map({n: i for i, n in enumerate(arm26.muscle_names)}).to_numpy()
    coord = fdcheck.coord.map({n: i for i, n in enumerate(arm26.coordinate_names)}).to_numpy()
    ours = arms[np.arange(len(fdcheck)), muscle, coord]
    keyed = golden.set_index(["shoulder_deg", "elbow_deg", "muscle", "coord"])
    keys = list(zip(fdcheck.shoulder_deg, fdcheck.elbow_deg, fdcheck.muscle, fdcheck.coord,
                    strict=True))
    faulty = keyed.inconsistent.loc[keys].to_numpy()
    expected = np.where(faulty, keyed.minus_dL_dq_path_fd.loc[keys].to_numpy(),
                        fdcheck.minus_dL_dq_fd.to_numpy())
    error = np.abs(ours - expected)
    worst = int(error.argmax())
    row = fdcheck.iloc[worst]
    assert error.max() < MOMENT_ARM_TOLERANCE, (
        f"{row.muscle} about {row.coord}: {error.max() * 1e3:.4f} mm off at shoulder "
        f"{row.shoulder_deg}, elbow {row.elbow_deg}")
    assert error.max() < MEASURED_MOMENT_ARM
    measured("arm26: moment arms, 252 (posture, muscle, coordinate) entries",
             f"{error.max() * 1e3:.1e} mm", oracle="−dL/dq by central differences of OpenSim "
             "4.6's lengths", tolerance="0.1 mm")


def test_moment_arms_equal_finite_differences_of_our_lengths(arm26):
    rng = np.random.default_rng(7)
    ranges = np.array([c.range for c in arm26.coordinates])
    q = ranges[:, 0] + (ranges[:, 1] - ranges[:, 0]) * rng.uniform(0.02, 0.98, (200, 2))
    arms = brachium.moment_arms(arm26, q)
    h = 1e-7
    for c in range(2):
        dq = np.zeros(2)
        dq[c] = h
        fd = -(brachium.muscle_tendon_lengths(arm26, q + dq)
               - brachium.muscle_tendon_lengths(arm26, q - dq)) / (2 * h)
        # away from branch switches (where a one-sided wrap change makes FD meaningless)
        agree = np.abs(arms[:, :, c] - fd) < FD_SELF_TOLERANCE
        assert agree.mean() > 0.99, f"coordinate {c}: only {agree.mean():.1%} agree"  # all


def test_moment_arms_finite_over_the_whole_range(arm26):
    grid = np.array(np.meshgrid(
        np.linspace(*arm26.coordinate("r_shoulder_elev").range, 61),
        np.linspace(*arm26.coordinate("r_elbow_flex").range, 53))).reshape(2, -1).T
    lengths = brachium.muscle_tendon_lengths(arm26, grid)
    arms = brachium.moment_arms(arm26, grid)
    assert np.isfinite(lengths).all() and np.isfinite(arms).all()
    assert (lengths > 0.05).all() and (lengths < 0.6).all()
    flexors = [arm26.muscle_names.index(n) for n in ("BIClong", "BICshort", "BRA")]
    extensors = [arm26.muscle_names.index(n) for n in ("TRIlong", "TRIlat", "TRImed")]
    assert (arms[:, flexors, 1] > 0).all() and (arms[:, extensors, 1] < 0).all()
