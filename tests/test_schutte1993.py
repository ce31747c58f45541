"""Schutte 1993 muscle: its curve functions as OpenSim uses them (clipping, the built-in
exponential passive curve, tendon slack), its closed-form fibre velocity, and its equilibrium."""

import casadi as ca
import numpy as np
import pytest

from brachium.functions import PiecewiseLinearFunction, SimmSpline
from brachium.model import GeometryPath, Muscle, PathPoint, Schutte1993Curves
from brachium.muscle import fiber_velocity, solve_isometric_equilibrium
from brachium.muscle import schutte1993 as sc

PATH = GeometryPath((PathPoint("o", "ground", (0, 0, 0)), PathPoint("i", "ground", (0, 1, 0))))
DEFAULTS = Schutte1993Curves()
# wrist.osim's curves (every muscle of the file has these)
WRIST = Schutte1993Curves(
    SimmSpline((-35, 0, 0.401, 0.402, 0.4035, 0.52725, 0.62875, 0.71875, 0.86125, 1.045, 1.2175,
                1.43875, 1.61875, 1.62, 1.621, 2.2, 35),
               (0, 0, 0, 0, 0, 0.226667, 0.636667, 0.856667, 0.95, 0.993333, 0.77, 0.246667, 0,
                0, 0, 0, 0)),
    SimmSpline((-35, 0.998, 0.999, 1.15, 1.25, 1.35, 1.45, 1.55, 1.65, 1.75, 1.7501, 1.7502, 35),
               (0, 0, 0, 0, 0.035, 0.12, 0.26, 0.55, 1.17, 2, 2, 2, 2)),
    DEFAULTS.tendon_force_length_curve, damping=0.05)
ECRL = Muscle("ECRL", PATH, 65.7, 0.0936, 0.2026, 0.04363323, maximum_pennation_angle=np.pi / 2,
              curves=WRIST)


def test_curves_as_opensim_uses_them():
    assert sc.active_force_length(1.045, DEFAULTS) == pytest.approx(0.993333)
    assert sc.active_force_length(-40.0, WRIST) == 0.0            # spline below 0 -> 0
    assert sc.passive_force_length(1.5, DEFAULTS) == pytest.approx(1.0)   # exp(8 * 0.5)/exp(4)
    assert sc.passive_force_length(1.0, DEFAULTS) == pytest.approx(np.exp(-4.0))
    assert sc.passive_force_length(1.0, WRIST) == 0.0
    assert sc.tendon_force_length(-0.01, WRIST) == 0.0
    assert sc.tendon_force_length(0.0123, WRIST) == pytest.approx(0.227)
    dip = Schutte1993Curves(tendon_force_length_curve=PiecewiseLinearFunction((0, 1), (-1, 1)))
    assert sc.tendon_force_length(0.2, dip) == pytest.approx(-0.6)   # not clipped: as OpenSim


def test_tendon_derivative_is_exact():
    strain = np.array([-0.01, 0.002, 0.006, 0.011, 0.02])
    h = 1e-7
    numeric = (sc.tendon_force_length(strain + h, WRIST)
               - sc.tendon_force_length(strain - h, WRIST)) / (2 * h)
    # measured 3.8e-10 relative: the central difference's roundoff (eps / h ~ 2e-9)
    np.testing.assert_allclose(sc.tendon_force_length_derivative(strain, WRIST), numeric,
                               rtol=1e-8, atol=1e-8)
    x = ca.SX.sym("e")
    f = ca.Function("k", [x], [sc.tendon_force_length_derivative(x, WRIST)])
    assert float(f(0.006)) == pytest.approx(sc.tendon_force_length_derivative(0.006, WRIST))


def test_fibre_velocity_closed_form():
    a, fal = 0.8, 0.9
    force = np.linspace(0.0, 1.3, 131)
    v = sc.fiber_velocity(a, fal, force, WRIST)
    assert sc.fiber_velocity(a, fal, a * fal, WRIST) == pytest.approx(0.0, abs=1e-15)
    assert np.all(np.diff(v) > 0)                       # more force, faster lengthening
    assert np.all(v[force < a * fal - 1e-9] < 0) and np.all(v[force > a * fal + 1e-9] > 0)
    assert sc.fiber_velocity(a, fal, -0.5, WRIST) == sc.fiber_velocity(a, fal, 0.0, WRIST)
    symbol = ca.SX.sym("f")
    f = ca.Function("v", [symbol], [sc.fiber_velocity(a, fal, symbol, WRIST)])
    np.testing.assert_allclose(np.asarray(f.map(len(force))(force[None, :])).ravel(), v,
                               rtol=1e-13, atol=1e-15)


def test_velocity_unit_is_optimal_length_per_time_scale():
    assert sc.velocity_unit(ECRL) == pytest.approx(0.0936 / 0.1)
    lmt = ECRL.tendon_slack_length * 1.01 + ECRL.optimal_fiber_length
    lce = solve_isometric_equilibrium([ECRL], [[lmt]], [[1.0]]).fiber_length[0, 0]
    assert abs(fiber_velocity(ECRL, 1.0, lmt, lce)) < 1e-9
    assert fiber_velocity(ECRL, 1.0, lmt, lce * 1.01) < 0 < fiber_velocity(ECRL, 1.0, lmt,
                                                                            lce * 0.99)


def test_equilibrium_balances_and_slack_carries_nothing():
    rng = np.random.default_rng(2)
    lmt = ECRL.tendon_slack_length + ECRL.optimal_fiber_length * rng.uniform(-0.5, 1.8, 500)
    a = rng.uniform(0.0, 1.0, 500)
    s = solve_isometric_equilibrium([ECRL], lmt[:, None], a[:, None])
    assert s.converged.all()
    lceN = s.normalized_fiber_length[:, 0]
    fibre = (a * sc.active_force_length(lceN, WRIST) + sc.passive_force_length(lceN, WRIST))
    along = fibre * np.cos(s.pennation_angle[:, 0]) * ECRL.max_isometric_force
    ok = ~s.at_lower_bound[:, 0]
    assert ok.sum() >= 300                          # measured 385 of 500 (115 slack)
    np.testing.assert_allclose(along[ok], s.tendon_force[ok, 0],
                               atol=2e-8 * ECRL.max_isometric_force)
    slack = lmt < ECRL.tendon_slack_length
    assert slack.any() and (s.tendon_force[slack, 0] == 0).all()
    # no maximum pennation: the fibre may shorten to the muscle's width (90 degrees)
    width = ECRL.fiber_width
    assert np.isclose(s.fiber_length[slack, 0], width).all()
