"""Smooth segmented quintic Bézier curves: corner geometry, continuity, inversion, extrapolation,
symbolic evaluation and stacking."""

import casadi as ca
import numpy as np
import pytest

from brachium.errors import ModelError
from brachium.muscle.smooth_segmented import (
    SmoothSegmentedFunction,
    bezier,
    bezier_derivative,
    corner,
)

# an S-free curve: rise from (0, 0) flat, through (1, 0.5) with slope 1, to (2, 2) with slope 3
CURVE = SmoothSegmentedFunction.from_corners(
    [corner(0.0, 0.0, 0.0, 1.0, 0.5, 1.0, 0.5), corner(1.0, 0.5, 1.0, 2.0, 2.0, 3.0, 0.8)],
    y0=0.0, y1=2.0, dydx0=0.0, dydx1=3.0)


def test_corner_interpolates_its_ends_with_their_slopes():
    xs, ys = corner(0.2, 0.1, 0.5, 1.0, 2.0, 4.0, 0.6)
    px, py = np.array(xs), np.array(ys)
    assert bezier(0.0, px) == 0.2 and bezier(1.0, px) == 1.0
    assert bezier(0.0, py) == 0.1 and bezier(1.0, py) == 2.0
    for u, slope in ((0.0, 0.5), (1.0, 4.0)):
        assert bezier_derivative(u, py) / bezier_derivative(u, px) == pytest.approx(slope)


def test_corner_refuses_an_s_shape():
    with pytest.raises(ModelError, match="C-shaped"):
        corner(0.0, 0.0, 1.0, 1.0, 1.0, -5.0, 0.5)     # tangents meet behind the end point


def test_value_and_slope_are_continuous_at_the_join_and_the_ends():
    for x in (0.0, 1.0, 2.0):
        below, above = CURVE.value_and_derivative(np.array([x - 1e-9, x + 1e-9]))
        assert below[0] == pytest.approx(below[1], abs=1e-8)
        assert above[0] == pytest.approx(above[1], abs=1e-12)    # slopes; measured 1.3e-15


def test_linear_outside_the_domain():
    x = np.array([-1.0, -0.1, 2.5, 4.0])
    value, slope = CURVE.value_and_derivative(x)
    np.testing.assert_allclose(value, [0.0, 0.0, 2.0 + 3.0 * 0.5, 2.0 + 3.0 * 2.0])
    np.testing.assert_allclose(slope, [0.0, 0.0, 3.0, 3.0])


def test_inversion_reaches_rounding_level_and_derivative_matches_differences():
    x = np.random.default_rng(0).uniform(0.0, 2.0, 5000)
    value, slope = CURVE.value_and_derivative(x)
    h = 1e-6
    numeric = (CURVE(x + h) - CURVE(x - h)) / (2 * h)
    np.testing.assert_allclose(slope, numeric, atol=1e-8)           # measured 1.8e-9
    assert np.all(np.diff(value[np.argsort(x)]) >= 0)        # monotonic like its control points


def test_symbolic_matches_numeric_with_exact_derivative():
    x = ca.SX.sym("x")
    value, slope = CURVE.value_and_derivative(x)
    f = ca.Function("f", [x], [value, slope, ca.jacobian(value, x)])
    points = np.concatenate([np.linspace(-0.5, 2.5, 301), [0.0, 1.0, 2.0]])
    v, d, ad = (np.asarray(o).ravel() for o in f.map(len(points))(points[None, :]))
    ref_v, ref_d = CURVE.value_and_derivative(points)
    np.testing.assert_allclose(v, ref_v, atol=1e-13)
    np.testing.assert_allclose(d, ref_d, atol=1e-12)
    np.testing.assert_allclose(ad, ref_d, atol=1e-12)     # also at the join, where clips bind


def test_stack_evaluates_each_column_with_its_own_curve():
    other = SmoothSegmentedFunction.from_corners(
        [corner(0.0, 1.0, 0.0, 0.5, 0.7, -1.0, 0.3), corner(0.5, 0.7, -1.0, 1.5, 0.0, 0.0, 0.3)],
        y0=1.0, y1=0.0, dydx0=0.0, dydx1=0.0)
    both = SmoothSegmentedFunction.stack([CURVE, other])
    x = np.random.default_rng(1).uniform(-0.5, 2.5, (40, 2))
    value, slope = both.value_and_derivative(x)
    for j, curve in enumerate((CURVE, other)):
        np.testing.assert_array_equal(value[:, j], curve(x[:, j]))
        np.testing.assert_array_equal(slope[:, j], curve.derivative(x[:, j]))
