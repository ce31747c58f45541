"""Ligament lengths, tensions and generalized forces (OpenSim ``Ligament`` semantics).

A ligament's path is a :class:`~brachium.model.GeometryPath` like a muscle's, so its length and
moment arms come from the same path engine (compiled once per model, exact derivatives).
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from .analysis.geometry import as_postures
from .compile import path_geometry
from .model import Model


@functools.lru_cache(maxsize=8)
def _ligament_geometry(model: Model) -> ca.Function:
    q = ca.SX.sym("q", len(model.coordinates))
    lengths, moment_arms = path_geometry(model, model.ligaments, q)
    return ca.Function("ligament_geometry", [q], [ca.vertcat(*lengths), moment_arms],
                       {"cse": True})


def ligament_forces(model: Model, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """At postures q (N, C): path lengths (N, L, m), tensions (N, L, N) and the generalized
    forces they apply (N, C: sum of tension times moment arm, N·m or N)."""
    q = as_postures(model, q, "ligament_forces")
    if not model.ligaments:
        return np.zeros((len(q), 0)), np.zeros((len(q), 0)), np.zeros_like(q)
    lengths, arms = _ligament_geometry(model).map(len(q))(q.T)
    lengths = np.array(lengths).T
    arms = np.array(arms).reshape(len(model.ligaments), len(q), -1).transpose(1, 0, 2)
    tension = np.zeros_like(lengths)
    for j, ligament in enumerate(model.ligaments):
        ratio = lengths[:, j] / ligament.resting_length
        stretched = ratio > 1.0
        tension[stretched, j] = ligament.pcsa_force * np.asarray(
            ligament.force_length_curve(ratio[stretched]), float)
    return lengths, tension, np.einsum("nl,nlc->nc", tension, arms)
