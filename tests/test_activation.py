"""Activation dynamics: step responses of both published forms, integrated with RK4."""

import numpy as np
import pytest

from brachium.muscle import activation_rate_gonzalez, activation_rate_thelen


def _integrate(rate, a0, u, t_end, dt=1e-5):
    a = a0
    for _ in range(int(round(t_end / dt))):
        k1 = rate(u, a)
        k2 = rate(u, a + dt / 2 * k1)
        k3 = rate(u, a + dt / 2 * k2)
        k4 = rate(u, a + dt * k3)
        a += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return a


def test_thelen_rise_time_constant_at_half_activation():
    # at a = 0.5 the activation time constant is tau_act (0.5 + 1.5 a) = 1.25 tau_act
    tau = 0.01
    rate = activation_rate_thelen(1.0, 0.5, tau, 0.04)
    assert rate == pytest.approx(0.5 / (tau * 1.25))


def test_thelen_step_up_and_down():
    up = lambda u, a: activation_rate_thelen(u, a, 0.01, 0.04)  # noqa: E731
    a_up = _integrate(up, 0.01, 1.0, 0.1)
    assert 0.99 < a_up <= 1.0
    a_down = _integrate(up, 1.0, 0.0, 0.3)
    # excitation is bounded below by the activation floor (OpenSim's min_control), so the
    # activation decays to the 0.01 floor and never below
    assert 0.01 <= a_down < 0.02
    # deactivation is slower than activation
    assert _integrate(up, 0.01, 1.0, 0.01) - 0.01 > 1.0 - _integrate(up, 1.0, 0.0, 0.01)


def test_gonzalez_steady_states_and_time_constants():
    rise, fall, a_min = 0.02, 0.2, 0.01
    rate = lambda u, a: activation_rate_gonzalez(u, a, rise, fall, a_min)  # noqa: E731
    # u = 0: exponential decay to a_min with time constant tau_fall
    a = _integrate(rate, 1.0, 0.0, fall)
    # measured 1.2e-15: RK4 at dt = 1e-5 is exact to roundoff on this linear decay
    assert a - a_min == pytest.approx((1 - a_min) * np.exp(-1), rel=1e-12)
    # u = 1: rises with time constant ~tau_rise, settles at 1 + a_min tau_rise / tau_fall
    # measured 4.5e-5: what is left of the transient after 10 time constants (e^-10)
    assert _integrate(rate, a_min, 1.0, 10 * rise) == pytest.approx(1 + a_min * rise / fall,
                                                                   rel=2e-4)
