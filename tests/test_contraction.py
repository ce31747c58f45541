"""Contraction dynamics: the fibre velocity that the force balance implies."""

import casadi as ca
import numpy as np
import pytest

import brachium
from brachium.model import (
    DeGrooteFregly2016Curves,
    GeometryPath,
    Millard2012Curves,
    Muscle,
    PathPoint,
    Schutte1993Curves,
    Thelen2003Curves,
)
from brachium.muscle import degroote2016 as dg
from brachium.muscle import fiber_velocity, solve_isometric_equilibrium

PATH = GeometryPath((PathPoint("o", "ground", (0, 0, 0)), PathPoint("i", "ground", (0, 1, 0))))
THELEN = Muscle("TRIlong", PATH, 798.52, 0.134, 0.143, 0.20943951,
                curves=Thelen2003Curves(FmaxTendonStrain=0.033, KshapeActive=0.5,
                                        KshapePassive=4, Af=0.3, Flen=1.8))
DEGROOTE = Muscle("BRA", PATH, 987.26, 0.0858, 0.0535, 0.1, curves=DeGrooteFregly2016Curves())
MILLARD = Muscle("DELT1", PATH, 1218.9, 0.0976, 0.093, 0.384, curves=Millard2012Curves())
SCHUTTE = Muscle("ECRL", PATH, 65.7, 0.0936, 0.2026, 0.0436, curves=Schutte1993Curves())
ALL = [THELEN, DEGROOTE, MILLARD, SCHUTTE]


@pytest.mark.parametrize("muscle", ALL)
def test_zero_velocity_at_isometric_equilibrium(muscle):
    lmt = np.array([[muscle.tendon_slack_length + muscle.optimal_fiber_length * 0.95]])
    for a in (0.3, 1.0):
        state = solve_isometric_equilibrium([muscle], lmt, [[a]])
        v = fiber_velocity(muscle, a, lmt[0, 0], state.fiber_length[0, 0])
        # measured up to 6e-9 v_max l_o (BRA): the equilibrium solve's own tolerance
        assert abs(v) < 5e-8 * muscle.max_contraction_velocity * muscle.optimal_fiber_length


@pytest.mark.parametrize("muscle", ALL)
def test_fibre_shortens_when_longer_than_equilibrium(muscle):
    lmt = muscle.tendon_slack_length + muscle.optimal_fiber_length
    lce = solve_isometric_equilibrium([muscle], [[lmt]], [[0.8]]).fiber_length[0, 0]
    # a longer fibre means a slacker tendon: fibre force exceeds tendon force, the fibre shortens
    assert fiber_velocity(muscle, 0.8, lmt, lce * 1.02) < 0
    assert fiber_velocity(muscle, 0.8, lmt, lce * 0.98) > 0


def test_degroote_velocity_satisfies_the_force_balance():
    lmt, lce, a = 0.0535 + 0.0858 * 1.05, 0.0858 * 1.0, 0.6
    v = fiber_velocity(DEGROOTE, a, lmt, lce)
    p = DEGROOTE.curves
    alpha = np.arcsin(DEGROOTE.fiber_width / lce)
    lceN = lce / DEGROOTE.optimal_fiber_length
    strain = (lmt - lce * np.cos(alpha)) / DEGROOTE.tendon_slack_length - 1
    vN = v / (DEGROOTE.max_contraction_velocity * DEGROOTE.optimal_fiber_length)
    fibre = a * dg.active_force_length(lceN) * dg.force_velocity(vN) + dg.passive_force_length(lceN, p)
    # measured 2e-16 (roundoff)
    assert fibre * np.cos(alpha) == pytest.approx(dg.tendon_force_length(strain, p), rel=1e-12)


@pytest.mark.parametrize("muscle", ALL)
def test_symbolic_and_numeric_agree(muscle):
    a, lmt, lce = ca.SX.sym("a"), ca.SX.sym("lmt"), ca.SX.sym("lce")
    f = ca.Function("v", [a, lmt, lce], [fiber_velocity(muscle, a, lmt, lce)])
    args = (0.7, muscle.tendon_slack_length * 1.02 + muscle.optimal_fiber_length,
            muscle.optimal_fiber_length * 0.97)
    assert float(f(*args)) == pytest.approx(fiber_velocity(muscle, *args), rel=1e-12)  # 1e-16


def _compliant_degroote(name="BIC"):
    from brachium.muscle.replace import degroote_muscles

    return degroote_muscles(brachium.load_model("ejc"), rigid_tendon=False,
                            fiber_damping=0.01).muscle(name)


@pytest.mark.parametrize("name", ["BIC", "TRI", "PRQ"])
def test_implicit_force_balance_against_isometric_equilibrium(name):
    """fiber_force_residual is zero at the isometric equilibrium (zero velocity) found by the
    independent bracketing solver, and isometric_state_at_force inverts that equilibrium."""
    from brachium.muscle.contraction import fiber_force_residual, isometric_state_at_force
    from brachium.muscle.equilibrium import solve_isometric_equilibrium

    muscle = _compliant_degroote(name)
    lmt = muscle.tendon_slack_length + muscle.optimal_fiber_length * np.linspace(0.7, 1.3, 7)
    for a in (0.05, 0.4, 1.0):
        state = solve_isometric_equilibrium([muscle], lmt[:, None], a)
        lm, force = state.fiber_length[:, 0], state.tendon_force[:, 0]
        # measured up to 8.5e-9 (the bracketing solver's tolerance), 1.0e-8 and 5e-16
        assert np.abs(fiber_force_residual(muscle, a, lmt, lm, 0.0)).max() < 5e-8
        activation, length = isometric_state_at_force(muscle, lmt, force)
        assert np.allclose(activation, a, atol=1e-7) and np.allclose(length, lm, rtol=1e-12)


def test_implicit_force_balance_holds_at_the_explicit_fiber_velocity():
    """At any state, the explicit (damped, Newton) fibre velocity zeroes the implicit balance."""
    from brachium.muscle.contraction import fiber_force_residual, fiber_velocity

    muscle = _compliant_degroote("BRA")
    rng = np.random.default_rng(5)
    lm = muscle.optimal_fiber_length * rng.uniform(0.6, 1.4, 200)
    lmt = muscle.tendon_slack_length * rng.uniform(1.0, 1.04, 200) + lm
    a = rng.uniform(0.0, 1.0, 200)
    v = fiber_velocity(muscle, a, lmt, lm) / (muscle.max_contraction_velocity
                                              * muscle.optimal_fiber_length)
    assert np.abs(fiber_force_residual(muscle, a, lmt, lm, v)).max() < 1e-12   # measured 3e-14
