"""Multibody dynamics against the analytic double pendulum, and energy conservation."""

import dataclasses

import numpy as np
import pandas as pd
import pytest

import brachium
from brachium.dynamics import compile_dynamics
from brachium.functions import LinearFunction
from brachium.model import Body, Coordinate, Joint, Model, OffsetFrame, TransformAxis
from brachium.motion.forward import simulate

M1, M2, L1, C1, C2, I1, I2, G = 2.0, 1.5, 0.3, 0.14, 0.12, 0.02, 0.011, 9.80665


def pendulum() -> Model:
    """Two links in the x-y plane hanging along -y, hinged about z; angles from hanging."""
    def hinge(name, parent, offset, child, coordinate):
        return Joint(name, OffsetFrame(parent, offset), OffsetFrame(child),
                     (Coordinate(coordinate, range=(-10.0, 10.0)),),
                     (TransformAxis("rotation", (0, 0, 1), (coordinate,), LinearFunction()),))
    bodies = (Body("link1", M1, (0, -C1, 0), (0.01, 0.01, I1, 0, 0, 0)),
              Body("link2", M2, (0, -C2, 0), (0.01, 0.01, I2, 0, 0, 0)))
    joints = (hinge("shoulder", "ground", (0, 0, 0), "link1", "theta1"),
              hinge("elbow", "link1", (0, -L1, 0), "link2", "theta2"))
    return Model("pendulum", bodies, joints, gravity=(0.0, -G, 0.0))


def analytic(q, qdot):
    t1, t2 = q
    w1, w2 = qdot
    h = M2 * L1 * C2
    mass = np.array([[I1 + I2 + M1 * C1**2 + M2 * (L1**2 + C2**2) + 2 * h * np.cos(t2),
                      I2 + M2 * C2**2 + h * np.cos(t2)],
                     [I2 + M2 * C2**2 + h * np.cos(t2), I2 + M2 * C2**2]])
    bias = np.array([-h * np.sin(t2) * (2 * w1 * w2 + w2**2), h * np.sin(t2) * w1**2])
    gravity = np.array([(M1 * C1 + M2 * L1) * G * np.sin(t1) + M2 * C2 * G * np.sin(t1 + t2),
                        M2 * C2 * G * np.sin(t1 + t2)])
    return mass, bias, gravity


def energy(dynamics, q, qdot):
    kinetic, potential = dynamics.energy(q, qdot)
    return float(kinetic) + float(potential)


def test_mass_matrix_coriolis_and_gravity_are_analytic():
    dynamics = compile_dynamics(pendulum())
    assert dynamics.coordinates == ("theta1", "theta2")
    rng = np.random.default_rng(0)
    for q, qdot in zip(rng.uniform(-3, 3, (20, 2)), rng.uniform(-5, 5, (20, 2)), strict=True):
        mass, bias, gravity = analytic(q, qdot)
        # all measured <= 1e-14 (roundoff); 1e-12 leaves room for another libm's sin/cos
        np.testing.assert_allclose(np.array(dynamics.mass_matrix(q)), mass, atol=1e-12)
        np.testing.assert_allclose(np.array(dynamics.bias(q, qdot)).ravel(), bias, atol=1e-12)
        np.testing.assert_allclose(np.array(dynamics.gravity(q)).ravel(), gravity, atol=1e-12)
        qddot = rng.normal(size=2)
        tau = np.array(dynamics.inverse(q, qdot, qddot)).ravel()
        np.testing.assert_allclose(tau, mass @ qddot + bias + gravity, atol=1e-12)
        np.testing.assert_allclose(np.array(dynamics.forward(q, qdot, tau)).ravel(), qddot,
                                   atol=1e-12)


def spatial_chain() -> Model:
    """Three bodies in 3D: a ball-like joint of two skewed rotations, a hinge with a sliding
    axis, off-axis mass centres and full inertia tensors."""
    def rotation(axis, coordinate):
        return TransformAxis("rotation", axis, (coordinate,), LinearFunction())
    bodies = (Body("upper", 1.9, (0.01, -0.15, 0.02), (0.012, 0.004, 0.011, 0.001, -0.002, 0.0005)),
              Body("fore", 1.2, (0.005, -0.11, -0.01), (0.008, 0.002, 0.007, -0.0007, 0.0, 0.001)),
              Body("hand", 0.4, (0.0, -0.05, 0.01), (0.001, 0.0005, 0.0012, 0.0, 0.0001, 0.0)))
    joints = (Joint("shoulder", OffsetFrame("ground", (0.0, 0.0, 0.0)), OffsetFrame("upper"),
                    (Coordinate("elevation", range=(-3.0, 3.0)),
                     Coordinate("rotation", range=(-3.0, 3.0))),
                    (rotation((0.3, 0.0, 0.95), "elevation"), rotation((0.0, 1.0, 0.2), "rotation"))),
              Joint("elbow", OffsetFrame("upper", (0.0, -0.3, 0.0)), OffsetFrame("fore"),
                    (Coordinate("flexion", range=(-3.0, 3.0)),
                     Coordinate("slide", range=(-0.1, 0.1))),
                    (rotation((0.1, 0.2, 1.0), "flexion"),
                     TransformAxis("translation", (0.0, 1.0, 0.0), ("slide",), LinearFunction()))),
              Joint("wrist", OffsetFrame("fore", (0.0, -0.25, 0.0)), OffsetFrame("hand"),
                    (Coordinate("deviation", range=(-3.0, 3.0)),),
                    (rotation((1.0, 0.0, 0.0), "deviation"),)))
    return Model("chain", bodies, joints, gravity=(0.0, -G, 0.0))


def test_body_jacobian_terms_equal_the_lagrangian_in_3d():
    """M, b and g built from the bodies' velocity Jacobians equal the Euler-Lagrange terms of
    the kinetic and potential energy (M = d2T/dq̇2, b = d(dT/dq̇)/dq q̇ - dT/dq, g = dV/dq),
    derived symbolically here, on a 3D chain with skewed axes, a slider and full inertias."""
    import casadi as ca

    from brachium.dynamics import _energies

    model = spatial_chain()
    dynamics = compile_dynamics(model)
    n = len(dynamics.coordinates)
    q, qdot = ca.SX.sym("q", n), ca.SX.sym("qdot", n)
    kinetic, potential = _energies(model, list(dynamics.coordinates), q, qdot)
    momentum = ca.gradient(kinetic, qdot)
    lagrange = ca.Function("lagrange", [q, qdot], [
        ca.jacobian(momentum, qdot), ca.mtimes(ca.jacobian(momentum, q), qdot)
        - ca.gradient(kinetic, q), ca.gradient(potential, q)])
    rng = np.random.default_rng(3)
    for q0, qdot0 in zip(rng.uniform(-2, 2, (20, n)), rng.uniform(-4, 4, (20, n)), strict=True):
        mass, bias, gravity = (np.array(v) for v in lagrange(q0, qdot0))
        np.testing.assert_allclose(np.array(dynamics.mass_matrix(q0)), mass, atol=1e-12)
        np.testing.assert_allclose(np.array(dynamics.bias(q0, qdot0)), bias, atol=1e-11)
        np.testing.assert_allclose(np.array(dynamics.gravity(q0)), gravity, atol=1e-12)
        assert np.abs(bias).max() > 1e-2                # the velocity products are not trivial


def test_free_swing_conserves_energy():
    model = pendulum()
    dynamics = compile_dynamics(model)
    start = dict(q=[1.2, -0.7], qdot=[0.0, 2.0])
    result = simulate(model, lambda t: np.zeros(0), t_end=1.0, initial=start, step=0.05,
                      rtol=1e-11, atol=1e-12)
    assert result.success
    q = result.states[["theta1", "theta2"]].to_numpy()
    qdot = result.states[["theta1_u", "theta2_u"]].to_numpy()
    energies = np.array([energy(dynamics, a, b) for a, b in zip(q, qdot, strict=True)])
    swing = np.ptp(q[:, 0])
    assert swing > 1.0                                  # it really swings
    # measured 2.2e-10 at rtol 1e-11: the integrator's error, so a margin for its step choice
    assert np.abs(energies - energies[0]).max() / abs(energies[0]) < 3e-9


def test_energy_is_kinetic_plus_potential():
    dynamics = compile_dynamics(pendulum())
    kinetic, potential = (float(v) for v in dynamics.energy([0.0, 0.0], [1.0, 0.0]))
    mass, _, _ = analytic([0.0, 0.0], [1.0, 0.0])
    assert kinetic == pytest.approx(0.5 * mass[0, 0])
    assert potential == pytest.approx(-G * (M1 * C1 + M2 * (L1 + C2)))


def test_compiled_right_hand_side_gives_the_same_motion():
    model = pendulum()
    start = dict(q=[0.8, 0.3], qdot=[0.0, 0.0])
    plain = simulate(model, lambda t: np.zeros(0), t_end=0.5, initial=start, step=0.05,
                     jit=False)
    compiled = simulate(model, lambda t: np.zeros(0), t_end=0.5, initial=start, step=0.05,
                        jit=True)
    assert compiled.backend == "compiled-loop" and plain.backend == "vm"
    # measured 0 here; kept at the integrator's own accuracy (default rtol 1e-6), since another
    # compiler's or libm's last bit can change the two runs' step choices
    np.testing.assert_allclose(compiled.states.to_numpy(), plain.states.to_numpy(), atol=1e-5)


def test_reserve_torques_from_inverse_dynamics_replay_the_motion():
    """Drive the pendulum's two coordinates by reserve actuators with the inverse-dynamics
    torques of a known motion: forward simulation gives that motion back."""
    model = pendulum()
    dynamics = compile_dynamics(model)
    t = np.linspace(0.0, 1.0, 2001)
    q = np.column_stack([0.6 * np.sin(2 * np.pi * t), 0.4 * (1 - np.cos(3 * t))])
    qdot = np.column_stack([1.2 * np.pi * np.cos(2 * np.pi * t), 1.2 * np.sin(3 * t)])
    qddot = np.column_stack([-2.4 * np.pi**2 * np.sin(2 * np.pi * t), 3.6 * np.cos(3 * t)])
    tau = np.array(dynamics.inverse.map(len(t))(q.T, qdot.T, qddot.T)).T
    controls = pd.DataFrame(tau / [2.0, 0.5], index=t, columns=["shoulder_motor", "elbow_motor"])
    result = simulate(model, controls, t_end=1.0, step=0.05, rtol=1e-10, atol=1e-12,
                      initial=dict(q=q[0], qdot=qdot[0]),
                      reserves={"shoulder_motor": ("theta1", 2.0), "elbow_motor": ("theta2", 0.5)})
    expected = np.column_stack([np.interp(result.states.index, t, q[:, k]) for k in range(2)])
    np.testing.assert_allclose(result.states[["theta1", "theta2"]].to_numpy(), expected,
                               atol=1e-5)         # measured 1.25e-6 (the controls' interpolation)


def test_limit_forces_through_a_coupler():
    """A limit force on a coordinate that follows another through a coupler (theta2 = 2 theta1 +
    0.1) acts on the independent one as 2 F (virtual work), with the coupled speed 2 theta1_u;
    inverse dynamics subtracts it."""
    from brachium.limit_force import limit_force
    from brachium.model import CoordinateCoupler, CoordinateLimitForce

    base = pendulum()
    limit = CoordinateLimitForce("stop", "theta2", 20.0, 0.3, 15.0, -0.2, damping=0.5,
                                 transition=0.1)
    coupled = dataclasses.replace(
        base, limit_forces=(limit,),
        couplers=(CoordinateCoupler("follow", "theta2", ("theta1",), LinearFunction(2.0, 0.1)),))
    dynamics = compile_dynamics(coupled)
    assert dynamics.coordinates == ("theta1",)
    for theta1, speed in [(0.5, 1.0), (-0.4, -2.0), (0.0, 0.3)]:
        theta2, speed2 = 2 * theta1 + 0.1, 2 * speed
        expected = 2 * limit_force(limit, theta2, speed2)
        assert abs(expected) > 0.1 or theta1 == 0.0
        assert float(dynamics.limit_forces(theta1, speed)) == pytest.approx(expected, abs=1e-12)
    t = np.linspace(0, 1, 101)
    motion = pd.DataFrame({"theta1": 0.6 * np.sin(3 * t)}, index=pd.Index(t, name="time"))
    with_limit = brachium.inverse_dynamics(coupled, motion, lowpass_hz=None)
    without = brachium.inverse_dynamics(dataclasses.replace(coupled, limit_forces=()), motion,
                                        lowpass_hz=None)
    q, qdot = 0.6 * np.sin(3 * t), 1.8 * np.cos(3 * t)
    forces = [2 * limit_force(limit, 2 * a + 0.1, 2 * b) for a, b in zip(q, qdot, strict=True)]
    np.testing.assert_allclose((without - with_limit).to_numpy().ravel()[5:-5],
                               np.array(forces)[5:-5], atol=3e-5)     # measured 4.6e-6
