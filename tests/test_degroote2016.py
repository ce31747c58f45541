"""De Groote-Fregly 2016 curves: key points of the published (Moco) forms.

The key-point values are OpenSim 4.6's own (``DeGrooteFregly2016Muscle``'s
calcActiveForceLengthMultiplier, calcPassiveForceMultiplier, calcForceVelocityMultiplier with
the default parameters), printed to all digits; ours equal them to roundoff (measured <= 5e-15),
so rel=1e-12 leaves room only for another libm's exp/log."""

import numpy as np
import pytest

from brachium.model import DeGrooteFregly2016Curves
from brachium.muscle import degroote2016 as dg

P = DeGrooteFregly2016Curves()


def test_active_force_length_key_points():
    assert dg.active_force_length(1.0) == pytest.approx(1.0000000000000002, rel=1e-12)
    assert dg.active_force_length(0.2) == pytest.approx(0.00773584584111433, rel=1e-12)
    assert dg.active_force_length(1.8) == pytest.approx(0.03128247128073369, rel=1e-12)


def test_passive_force_length_key_points():
    assert dg.passive_force_length(dg.PASSIVE_MIN_LENGTH, P) == pytest.approx(0.0, abs=1e-15)
    assert dg.passive_force_length(1.6, P) == pytest.approx(1.0000000000000009, rel=1e-12)
    assert dg.passive_force_length(1.0, P) == pytest.approx(0.01822882382007152, rel=1e-12)


def test_tendon_force_length():
    assert dg.tendon_force_length(0.0, P) == pytest.approx(0.0, abs=1e-15)
    assert dg.tendon_force_length(P.tendon_strain_at_one_norm_force, P) == pytest.approx(1.0)
    assert dg.tendon_stiffness(P) == pytest.approx(np.log(6) / 0.049)
    h = 1e-7
    fd = (dg.tendon_force_length(0.02 + h, P) - dg.tendon_force_length(0.02 - h, P)) / (2 * h)
    # measured 6e-10: the difference quotient's roundoff (eps / h ~ 2e-9), not a model error
    assert dg.tendon_force_length_derivative(0.02, P) == pytest.approx(fd, rel=1e-8)


def test_force_velocity_and_inverse():
    assert dg.force_velocity(0.0) == pytest.approx(1.0, abs=1e-12)
    assert dg.force_velocity(-1.0) == pytest.approx(0.0, abs=1e-12)
    assert dg.force_velocity(1.0) == pytest.approx(1.7943429635553223, rel=1e-12)
    v = np.linspace(-1, 1, 21)
    np.testing.assert_allclose(dg.force_velocity_inverse(dg.force_velocity(v)), v, atol=1e-12)


def test_tendon_strain_inverts_the_tendon_curve():
    strain = np.linspace(-0.01, 0.08, 50)
    assert np.allclose(dg.tendon_strain(dg.tendon_force_length(strain, P), P), strain,
                       atol=1e-12)


def test_damped_fiber_velocity_solves_the_force_balance():
    """a·f_L·f_V(v) + β·v = F, including a = 0, where only the damping carries the force."""
    damped = DeGrooteFregly2016Curves(fiber_damping=0.01)
    rng = np.random.default_rng(3)
    a, fal = rng.uniform(0, 1, 500), rng.uniform(0.05, 1, 500)
    a[:50] = 0.0
    force = rng.uniform(-0.02, 1.5, 500)
    v = dg.fiber_velocity(a, fal, force, damped)
    assert np.abs(a * fal * dg.force_velocity(v) + 0.01 * v - force).max() < 1e-12
    assert np.allclose(v[:50], force[:50] / 0.01)
