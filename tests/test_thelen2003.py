"""Thelen 2003 curves: published key points and derivatives against finite differences."""

import numpy as np
import pytest

from brachium.model import Thelen2003Curves
from brachium.muscle import thelen2003 as th

P = Thelen2003Curves()          # OpenSim defaults
ARM26 = Thelen2003Curves(FmaxTendonStrain=0.033, KshapeActive=0.5, KshapePassive=4.0, Af=0.3,
                         Flen=1.8)


@pytest.mark.parametrize("p", [P, ARM26])
def test_force_length_key_points(p):
    assert th.active_force_length(1.0, p) == pytest.approx(1.0)
    assert th.passive_force_length(1.0, p) == 0.0
    assert th.passive_force_length(1.0 + p.FmaxMuscleStrain, p) == pytest.approx(1.0)
    assert th.passive_force_length(0.7, p) == 0.0


@pytest.mark.parametrize("p", [P, ARM26])
def test_tendon_reaches_max_isometric_force_at_reference_strain(p):
    assert th.tendon_force_length(p.FmaxTendonStrain, p) == pytest.approx(1.0, abs=1e-12)
    assert th.tendon_force_length(0.0, p) == 0.0
    assert th.tendon_force_length(-0.01, p) == 0.0
    e_toe = th.toe_strain(p)
    assert th.tendon_force_length(e_toe, p) == pytest.approx(th.TOE_FORCE)


def test_tendon_toe_constants_match_opensim():
    # OpenSim 4.6 derives these in closed form (not the paper's rounded 0.609)
    assert th.toe_strain(ARM26) == pytest.approx(0.020084312749904, rel=1e-12)
    assert th.tendon_stiffness_linear(ARM26) == pytest.approx(51.874901197768, rel=1e-12)


@pytest.mark.parametrize("curve,derivative,points", [
    (th.active_force_length, th.active_force_length_derivative, [0.5, 0.9, 1.3]),
    (th.passive_force_length, th.passive_force_length_derivative, [1.1, 1.4]),
    (th.tendon_force_length, th.tendon_force_length_derivative, [0.005, 0.015, 0.03, 0.05]),
])
def test_derivatives_match_finite_differences(curve, derivative, points):
    h = 1e-7
    for x in points:
        fd = (curve(x + h, ARM26) - curve(x - h, ARM26)) / (2 * h)
        # measured 1.1e-9: the central difference's roundoff (eps / h ~ 2e-9)
        assert derivative(x, ARM26) == pytest.approx(fd, rel=1e-8)


def test_tendon_curve_is_continuous_in_value_and_slope_at_toe():
    e = th.toe_strain(ARM26)
    below, above = e - 1e-9, e + 1e-9
    assert th.tendon_force_length(above, ARM26) - th.tendon_force_length(below, ARM26) < 1e-6
    assert th.tendon_force_length_derivative(below, ARM26) == pytest.approx(
        th.tendon_force_length_derivative(above, ARM26), rel=1e-6)


def test_force_velocity_isometric_and_limits():
    a, fal = 1.0, 1.0
    # f_V(0) = 1: at F = a f_L the fibre is isometric
    assert th.fiber_velocity(a, fal, a * fal, ARM26) == pytest.approx(0.0, abs=1e-15)
    # zero force: maximum shortening speed (0.25 + 0.75 a) v_max
    assert th.fiber_velocity(a, fal, 0.0, ARM26) == pytest.approx(-1.0)
    assert th.fiber_velocity(0.2, fal, 0.0, ARM26) == pytest.approx(-(0.25 + 0.75 * 0.2))
    # monotonic in force, through the extrapolated regions
    forces = np.linspace(-0.2, 1.9, 400)
    v = th.fiber_velocity(a, fal, forces, ARM26)
    assert np.all(np.diff(v) > 0)
    assert np.all(np.isfinite(v))


def test_force_velocity_is_continuous_at_extrapolation_threshold():
    a, fal = 0.7, 0.9
    f0 = ARM26.fv_linear_extrap_threshold * a * fal * ARM26.Flen
    left = th.fiber_velocity(a, fal, f0 - 1e-10, ARM26)
    right = th.fiber_velocity(a, fal, f0 + 1e-10, ARM26)
    assert abs(left - right) < 1e-8
