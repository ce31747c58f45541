"""Coordinate functions: splines against OpenSim's values, analytic properties, bad knots."""

import json
from pathlib import Path

import numpy as np
import pytest

from brachium.errors import ModelError
from brachium.functions import (
    LinearFunction,
    MultiplierFunction,
    NaturalCubicSpline,
    PiecewiseLinearFunction,
    SimmSpline,
)

GOLDEN = Path(__file__).parent / "validation" / "golden" / "function_values.json"


@pytest.mark.parametrize("cls", [SimmSpline, PiecewiseLinearFunction])
def test_matches_opensim_inside_and_outside_the_knots(cls):
    for row in json.loads(GOLDEN.read_text()):
        ours = cls(tuple(row["x"]), tuple(row["y"]))(np.array(row["u"]))
        np.testing.assert_allclose(ours, row[cls.__name__], atol=1e-13)


def test_natural_spline_interpolates_with_zero_end_curvature():
    x, y = (0.0, 1.0, 2.5, 3.0, 4.0), (0.0, 2.0, -1.0, 0.5, 1.0)
    f = NaturalCubicSpline(x, y)
    np.testing.assert_allclose(f(np.array(x)), y, atol=1e-14)
    h = 1e-4
    for end in (x[0] + 2 * h, x[-1] - 2 * h):
        curvature = (f(end + h) - 2 * f(end) + f(end - h)) / h**2
        assert abs(curvature) < 1e-2


def test_spline_reproduces_a_cubic():
    x = np.linspace(-1, 2, 7)
    cubic = lambda t: 0.3 * t**3 - t**2 + 2 * t - 1  # noqa: E731
    u = np.linspace(-1, 2, 50)
    np.testing.assert_allclose(SimmSpline(tuple(x), tuple(cubic(x)))(u), cubic(u), atol=1e-12)


def test_multiplier_and_casadi_symbols():
    import casadi as ca

    f = MultiplierFunction(LinearFunction(2.0, 1.0), scale=-0.5)
    assert f(3.0) == pytest.approx(-3.5)
    s = ca.SX.sym("s")
    g = ca.Function("g", [s], [SimmSpline((0.0, 1.0, 2.0, 3.0), (0.0, 1.0, 0.0, 1.0))(s)])
    assert float(g(1.0)) == pytest.approx(1.0)


@pytest.mark.parametrize("x", [(0.0, 2.0, 1.0), (0.0, 1.0, 1.0)])
def test_unsorted_or_duplicate_knots_are_refused(x):
    with pytest.raises(ModelError, match="x values must increase strictly"):
        SimmSpline(x, (0.0, 1.0, 2.0))
