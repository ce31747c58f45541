"""Rigid-tendon muscles (``ignore_tendon_compliance``): the force law against OpenSim 4.6 on
MoBL-ARMS's PECM1 (Millard2012EquilibriumMuscle), and forward simulation with such a muscle."""

import subprocess
from pathlib import Path

import numpy as np

from brachium.muscle.contraction import rigid_tendon_force

WORKER = Path(__file__).resolve().parents[2] / "bench" / "opensim_rigid_tendon_worker.py"


def test_rigid_tendon_force_matches_opensim(reference, mobl_model, opensim_python, tmp_path):
    out = tmp_path / "rigid.npz"
    subprocess.run([opensim_python, str(WORKER), str(reference / "models" / "MOBL_ARMS_41.osim"),
                    "PECM1", "200", "3.0", str(out)], check=True, capture_output=True)
    length, speed, activation, theirs = np.load(out)["rows"].T
    muscle = next(m for m in mobl_model.muscles if m.name == "PECM1")
    assert muscle.ignore_tendon_compliance
    ours = np.array([float(rigid_tendon_force(muscle, a, lm, v))
                     for a, lm, v in zip(activation, length, speed, strict=True)])
    assert np.ptp(theirs) > 100.0                        # the states span real forces
    # measured 9.5e-14 relative, 2.9e-11 N: the same force law to roundoff
    np.testing.assert_allclose(ours, theirs, rtol=1e-11, atol=1e-9)


def test_forward_simulation_with_a_rigid_tendon_muscle():
    """A rigid-tendon Millard muscle across the elbow of the two-link pendulum: brachium's
    simulation against the same ODE written out by hand (straight-line path, analytic
    dynamics), integrated by SciPy."""
    from scipy.integrate import solve_ivp

    from brachium import simulate
    from brachium.model import GeometryPath, Millard2012Curves, Muscle, PathPoint
    from tests.test_dynamics import L1, analytic, pendulum

    origin, insertion = np.array([0.03, -0.1]), np.array([0.03, -0.1])

    def length(theta2):                       # in link1's frame; link2 hinged at (0, -L1)
        c, s = np.cos(theta2), np.sin(theta2)
        tip = np.array([0.0, -L1]) + [c * insertion[0] - s * insertion[1],
                                      s * insertion[0] + c * insertion[1]]
        return np.linalg.norm(tip - origin)

    def slope(theta2, h=1e-6):
        return (length(theta2 + h) - length(theta2 - h)) / (2 * h)

    path = GeometryPath((PathPoint("o", "link1", (*origin, 0.0)),
                         PathPoint("i", "link2", (*insertion, 0.0))))
    muscle = Muscle("flexor", path, 300.0, 0.1, length(0.3) - 0.1, ignore_tendon_compliance=True,
                    curves=Millard2012Curves(), minimum_activation=0.0)
    model = pendulum()
    model = type(model)(model.name, model.bodies, model.joints, gravity=model.gravity,
                        muscles=(muscle,))
    start = dict(q=[0.2, 0.3], qdot=[0.0, 0.0], activation=[1.0])
    result = simulate(model, lambda t: [1.0], t_end=0.4, initial=start, step=0.02,
                      rtol=1e-10, atol=1e-12)
    assert result.success, result.message
    assert list(result.states.columns) == ["theta1", "theta2", "theta1_u", "theta2_u",
                                           "flexor.activation"]

    def rhs(t, x):
        q, qdot = x[:2], x[2:]
        force = float(rigid_tendon_force(muscle, 1.0, length(q[1]), slope(q[1]) * qdot[1]))
        mass, bias, gravity = analytic(q, qdot)
        tau = np.array([0.0, -slope(q[1]) * force])
        return np.concatenate([qdot, np.linalg.solve(mass, tau - bias - gravity)])

    oracle = solve_ivp(rhs, (0.0, 0.4), [0.2, 0.3, 0.0, 0.0], t_eval=result.states.index,
                       rtol=1e-10, atol=1e-12)
    ours = result.states[["theta1", "theta2", "theta1_u", "theta2_u"]].to_numpy()
    assert np.ptp(ours[:, 1]) > 0.2                      # the muscle really moves the elbow
    np.testing.assert_allclose(ours, oracle.y.T, atol=1e-6)
    expected = [float(rigid_tendon_force(muscle, 1.0, length(q2), slope(q2) * w2))
                for q2, w2 in ours[:, [1, 3]]]
    # measured 2.3e-9: ``slope`` is a central difference (its roundoff, eps l / h)
    np.testing.assert_allclose(result.muscles["flexor.tendon_force"], expected, rtol=1e-8)
