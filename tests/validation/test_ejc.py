"""The built-in elbow joint complex against seed 000 (Gonzalez et al.), SPEC.md §2-4.

Moment-arm ranges reported by the paper (mm) must hold within TOLERANCE_MM; flexor moment arms
peak near 100 deg; BRD's pronation-supination action changes sign with forearm orientation;
every normalised fibre length stays within 0.5-1.5 over the 8 protocols.
"""

import numpy as np
import pytest

import brachium
from brachium.analysis.protocols import run_protocol

TOLERANCE_MM = 2.0
FLEXION_MM = {"BRA": (15, 28), "BIC": (20, 32), "BRD": (18, 35), "PRT": (10, 20)}
EXTENSION_MM = {"TRI": (12, 29), "ANC": (6, 12)}
SUPINATION_MM = {"BIC": (10, 12), "SUP": (7, 13)}
PEAK_DEG = (80, 120)


@pytest.fixture(scope="module")
def ejc():
    return brachium.load_model("ejc")


def _sweep(model, coordinate, angles_deg, **fixed_deg):
    q = np.zeros((len(angles_deg), len(model.coordinates)))
    for name, value in fixed_deg.items():
        q[:, model.coordinate_index(name)] = np.radians(value)
    q[:, model.coordinate_index(coordinate)] = np.radians(angles_deg)
    return q


@pytest.mark.parametrize("pro_sup", [-90, 0, 90])
def test_elbow_moment_arm_ranges(ejc, pro_sup):
    angles = np.arange(0, 141, 2.0)
    arms = 1000 * brachium.moment_arms(ejc, _sweep(ejc, "elbow_flexion", angles, pro_sup=pro_sup))
    about = ejc.coordinate_index("elbow_flexion")
    for group, sign in ((FLEXION_MM, 1), (EXTENSION_MM, -1)):
        for name, (lo, hi) in group.items():
            r = sign * arms[:, ejc.muscle_names.index(name), about]
            assert r.min() >= lo - TOLERANCE_MM and r.max() <= hi + TOLERANCE_MM, (
                f"{name} at pro_sup {pro_sup}: {r.min():.1f}-{r.max():.1f} mm, paper {lo}-{hi}")
    for name in FLEXION_MM:
        r = arms[:, ejc.muscle_names.index(name), about]
        assert PEAK_DEG[0] <= angles[r.argmax()] <= PEAK_DEG[1], f"{name} peaks at {angles[r.argmax()]}"


def test_supination_moment_arms_nearly_constant(ejc):
    angles = np.arange(-90, 91, 2.0)
    arms = 1000 * brachium.moment_arms(ejc, _sweep(ejc, "pro_sup", angles, elbow_flexion=90))
    about = ejc.coordinate_index("pro_sup")
    for name, (lo, hi) in SUPINATION_MM.items():
        r = -arms[:, ejc.muscle_names.index(name), about]      # supination is negative pro_sup
        assert r.min() >= lo - TOLERANCE_MM and r.max() <= hi + TOLERANCE_MM, (
            f"{name}: {r.min():.1f}-{r.max():.1f} mm, paper {lo}-{hi}")


def test_brachioradialis_changes_action_with_forearm_orientation(ejc):
    angles = np.arange(-90, 91, 2.0)
    arms = brachium.moment_arms(ejc, _sweep(ejc, "pro_sup", angles, elbow_flexion=90))
    r = arms[:, ejc.muscle_names.index("BRD"), ejc.coordinate_index("pro_sup")]
    assert r[0] > 0 > r[-1], "BRD should pronate from supination and supinate from pronation"
    crossing = angles[np.flatnonzero(np.diff(np.sign(r)))[0]]
    assert -45 <= crossing <= 45


@pytest.mark.parametrize("name", list(brachium.PROTOCOLS["ejc"]))
def test_fibre_lengths_within_limits_over_every_protocol(ejc, name):
    result = run_protocol(ejc, brachium.PROTOCOLS["ejc"][name])
    assert result.converged
    lceN = result.normalized_fiber_length
    assert lceN.min() >= 0.5 and lceN.max() <= 1.5, (
        f"{name}: {ejc.muscle_names[lceN.min(axis=0).argmin()]} {lceN.min():.3f}, "
        f"{ejc.muscle_names[lceN.max(axis=0).argmax()]} {lceN.max():.3f}")
    assert np.isfinite(result.moment).all() and (result.protocol.direction * result.moment > 0).all()
