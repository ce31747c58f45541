"""Generalized force of a :class:`~brachium.model.CoordinateLimitForce`, on arrays or symbols.

As OpenSim 4.6 computes it: stiffness K(q) = K_up · step((q - q_up) / w) above the upper limit
and K_low · (1 - step((q - q_low + w) / w)) below the lower one, with SimTK's quintic step
(0 at 0, 1 at 1, zero slope and curvature at both ends) over the transition width w;
force = -K(q) (q - q_up) + K_low(q) (q_low - q) - damping (K_up(q)/K_up + K_low(q)/K_low) q̇.
"""

from __future__ import annotations

import numpy as np

from . import mathops as mo
from .model import CoordinateLimitForce


def smooth_step(t):
    """0 for t <= 0, 1 for t >= 1, 10t³ - 15t⁴ + 6t⁵ between (SimTK::Function::Step)."""
    t = mo.clip(t, 0.0, 1.0)
    return t**3 * (10.0 - 15.0 * t + 6.0 * t**2)


def limit_force(force: CoordinateLimitForce, q, qdot=0.0):
    """Generalized force (N·m or N) at coordinate value q (rad or m) and speed qdot."""
    w = force.transition
    k_up = force.upper_stiffness * smooth_step((q - force.upper_limit) / w)
    k_low = force.lower_stiffness * (1.0 - smooth_step((q - force.lower_limit + w) / w))
    elastic = -k_up * (q - force.upper_limit) + k_low * (force.lower_limit - q)
    shares = 0.0
    if force.upper_stiffness > 0:
        shares = shares + k_up / force.upper_stiffness
    if force.lower_stiffness > 0:
        shares = shares + k_low / force.lower_stiffness
    return elastic - force.damping * shares * qdot


def coordinate_limit_forces(model, q, qdot=None):
    """Generalized forces (N, C) of all the model's coordinate limit forces at postures q
    (N, C, rad or m) and speeds qdot (N, C; zero if omitted)."""
    q = np.atleast_2d(np.asarray(q, float))
    qdot = np.zeros_like(q) if qdot is None else np.atleast_2d(np.asarray(qdot, float))
    out = np.zeros_like(q)
    for force in model.limit_forces:
        k = model.coordinate_index(force.coordinate)
        out[:, k] += limit_force(force, q[:, k], qdot[:, k])
    return out
