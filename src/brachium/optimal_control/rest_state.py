"""Seed 000's initial muscle state: at rest in a posture (zero velocity and acceleration), the
activations (and, with compliant tendons, isometric fibre lengths) that minimise the root sum
of squared muscle stresses while holding the posture against gravity (and with the coordinate
limit forces, which act at rest too), each within 20 % of every member of its synergist group.

Stress is force / PCSA with PCSA ∝ F_o (uniform specific tension), so the unknowns are
y = F / F_o: minimise Σ y² subject to R(q) (F_o y) = τ_gravity(q) and activation bounds. Forces
are taken as F = a·S + P (S: active strength, P: passive; rigid tendons at zero speed, where
this is exact), so each bound on a is a bound on y and "a_i >= 0.8 a_j" is linear in y. One
small QP (DAQP).
"""

from __future__ import annotations

import numpy as np

from ..analysis.geometry import evaluate_geometry
from ..compile import compile_model
from ..dynamics import compile_dynamics, free_coordinates
from ..errors import InputError
from ..load_sharing.qp import solve_frames
from ..load_sharing.strength import compliant_tendon_strength, rigid_tendon_strength
from ..model import Model
from ..motion.muscle_ode import compliant_muscles
from ..muscle.contraction import isometric_state_at_force

SIMILAR = 0.8        # a_i >= 0.8 a_j within a synergist group ("within 20 %")


def rest_state(model: Model, q: np.ndarray, synergists: dict[str, list[str]] | None = None,
               force_rows: tuple[np.ndarray, np.ndarray] | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
    """(activations (M,), fibre lengths (C,) of the compliant-tendon muscles, m) at the free
    coordinates ``q`` (rad), isometric; ``force_rows``: (G (K, M), h (K,)) with G F <= h for
    the muscle forces F (N) as well (the glenohumeral stability cone at rest,
    :func:`.stability.static_cone_rows`). A compliant muscle's strength and passive force are its
    isometric equilibrium forces at activation 1 and 0; the 20 % rule is applied to the
    activations these imply linearly (exact for rigid tendons, close for compliant ones), and
    each compliant muscle's activation and fibre length are then those that hold its optimal
    force exactly (:func:`isometric_state_at_force`)."""
    names = free_coordinates(model)
    dynamics = compile_dynamics(model)
    full = dynamics.full_coordinates(model, np.asarray(q, float))
    lengths, arms = evaluate_geometry(compile_model(model), full)
    lengths, R = lengths[0], arms[0][:, [model.coordinate_index(c) for c in names]].T
    at = np.asarray(q, float)
    tau = (np.array(dynamics.gravity(at)).ravel()     # what the muscles hold: gravity, less
           - np.array(dynamics.limit_forces(at, np.zeros_like(at))).ravel())  # the limit forces
    active, passive = _strength(model, lengths)
    f_max = np.array([m.max_isometric_force for m in model.muscles])
    lower, upper = passive / f_max, (active + passive) / f_max          # a in [0, 1]
    G, h = _similarity_rows(model, synergists or {}, active, passive, f_max)
    if force_rows is not None:
        G, h = np.vstack([G, force_rows[0] * f_max]), np.concatenate([h, force_rows[1]])
    solution = solve_frames(np.ones((1, len(f_max))), (R * f_max)[None], tau[None],
                            lower[None], upper[None], G[None] if len(G) else None,
                            h[None] if len(G) else None)
    if not solution.solved[0]:
        raise InputError(f"no rest state at q = {np.round(q, 4)} rad: the muscles cannot hold "
                         "the posture against gravity within their bounds, synergist rules "
                         "and force rows")
    force = f_max * solution.x[0]
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.where(active > 0, (force - passive) / active, 0.0)
    fibres = []
    for i in compliant_muscles(model):
        a[i], length = isometric_state_at_force(model.muscles[i], lengths[i], force[i])
        fibres.append(float(length))
    return np.clip(a, 0.0, 1.0), np.array(fibres)


def _strength(model: Model, lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(active strength, passive force) per muscle at rest (N): rigid tendons at zero speed,
    compliant ones in isometric equilibrium."""
    muscles, compliant = model.muscles, compliant_muscles(model)
    active, passive = (v[0] for v in rigid_tendon_strength(muscles, lengths[None],
                                                          np.zeros((1, len(muscles)))))
    if compliant:
        S, P = compliant_tendon_strength([muscles[i] for i in compliant],
                                         lengths[compliant][None])
        active[compliant], passive[compliant] = S[0], P[0]
    return active, passive


def _similarity_rows(model, groups, active, passive, f_max) -> tuple[np.ndarray, np.ndarray]:
    """G, h with G y <= h for 0.8 a_j − a_i <= 0 over each group's ordered pairs, where
    a = (F_o y − P) / S."""
    rows, rhs = [], []
    index = {n: i for i, n in enumerate(model.muscle_names)}
    for group, members in groups.items():
        unknown = [m for m in members if m not in index]
        if unknown:
            raise InputError(f"synergist group '{group}': {unknown} are not muscles")
        for i in (index[m] for m in members):
            for j in (index[m] for m in members):
                if i != j and active[i] > 0 and active[j] > 0:
                    row = np.zeros(len(f_max))
                    row[j] += SIMILAR * f_max[j] / active[j]
                    row[i] -= f_max[i] / active[i]
                    rows.append(row)
                    rhs.append(SIMILAR * passive[j] / active[j] - passive[i] / active[i])
    return np.array(rows).reshape(-1, len(f_max)), np.array(rhs)
