"""Ligaments: tension from the force-length curve above resting length, zero below, and the
generalized force they apply equals tension times -dl/dq (central differences)."""

import dataclasses

import numpy as np

import brachium
from brachium.functions import SimmSpline
from brachium.ligament import ligament_forces
from brachium.model import GeometryPath, Ligament, PathPoint


def _model(resting):
    model = brachium.load_model("ejc")
    path = GeometryPath((PathPoint("a", "humerus", (0.0, -0.2, 0.02)),
                         PathPoint("b", "radius", (0.01, -0.05, 0.0))))
    curve = SimmSpline((0.0, 1.0, 1.1, 1.5), (0.0, 0.0, 0.2, 1.0))
    return dataclasses.replace(model, ligaments=(Ligament("lig", path, resting, 300.0, curve),))


def test_tension_and_generalized_force():
    q = np.array([[0.3, 0.1], [1.2, -0.4], [2.0, 0.5]])
    lengths, _, _ = ligament_forces(_model(1.0), q)
    resting = float(np.median(lengths))
    model = _model(resting)
    lengths, tension, generalized = ligament_forces(model, q)
    curve = model.ligaments[0].force_length_curve
    expected = np.where(lengths > resting, 300.0 * np.asarray(curve(lengths / resting)), 0.0)
    np.testing.assert_allclose(tension, expected, rtol=1e-12, atol=1e-12)
    assert (tension == 0).sum() >= 1 and (tension > 0).sum() >= 1
    h = 1e-6
    for k in range(2):
        up, down = q.copy(), q.copy()
        up[:, k] += h
        down[:, k] -= h
        arm = -(ligament_forces(model, up)[0] - ligament_forces(model, down)[0]) / (2 * h)
        # measured 1.4e-8 relative: the central difference's roundoff (eps l / h)
        np.testing.assert_allclose(generalized[:, k], (tension * arm)[:, 0], rtol=1e-7,
                                   atol=1e-8)
