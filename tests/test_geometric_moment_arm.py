"""Seed 000's geometric moment arm (eq. 5) against the exact -dl/dq on straight-line paths."""

import numpy as np
import pytest

import brachium
from brachium.analysis import geometric_moment_arms
from brachium.errors import ModelError

from .test_geometry import hinge_model


@pytest.mark.parametrize("perpendicular", [False, True])
def test_planar_hinge_equals_the_derivative(perpendicular):
    model = hinge_model()
    q = np.linspace(0.0, 2.5, 26)[:, None]
    geometric = geometric_moment_arms(model, q, "flex", perpendicular=perpendicular)
    np.testing.assert_allclose(geometric, brachium.moment_arms(model, q)[:, :, 0], atol=1e-15)


def test_via_point_path_in_3d(arm26):
    """arm26 BICshort has via points on three bodies and no wraps: eq. 5 projected on the hinge
    axis equals -dl/dq about both coordinates."""
    lo, hi = np.array([c.range for c in arm26.coordinates]).T
    q = lo + (hi - lo) * np.random.default_rng(2).random((100, 2))
    j = arm26.muscle_names.index("BICshort")
    for c, name in enumerate(arm26.coordinate_names):
        geometric = geometric_moment_arms(arm26, q, name)[:, j]
        np.testing.assert_allclose(geometric, brachium.moment_arms(arm26, q)[:, j, c], atol=1e-14)


def test_wrapped_paths_are_not_defined(arm26):
    arms = geometric_moment_arms(arm26, np.zeros((2, 2)), "r_elbow_flex")
    wrapped = [arm26.muscle_names.index(n) for n in ("TRIlong", "BIClong", "BRA")]
    assert np.isnan(arms[:, wrapped]).all()


def test_only_hinges():
    with pytest.raises(ModelError, match="not a single-axis hinge"):
        geometric_moment_arms(hinge_model(), [[0.0]], "nothing")
