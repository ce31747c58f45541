"""Seed 000's initial muscle state: at rest in a posture (zero velocity and acceleration), the
activations that minimise the root sum of squared muscle stresses while holding the posture
against gravity, each within 20 % of every member of its synergist group.

Stress is force / PCSA with PCSA ∝ F_o (uniform specific tension), so the unknowns are
y = F / F_o: minimise Σ y² subject to R(q) (F_o y) = τ_gravity(q) and activation bounds. Forces
are the rigid-tendon forces at zero speed, F = a·S + P (S: active strength, P: passive), so
each bound on a is a bound on y and "a_i >= 0.8 a_j" is linear in y. One small QP (DAQP).
"""

from __future__ import annotations

import numpy as np

from ..analysis.geometry import evaluate_geometry
from ..compile import compile_model
from ..dynamics import compile_dynamics, free_coordinates
from ..errors import InputError
from ..load_sharing.qp import solve_frames
from ..model import Model
from ..muscle.contraction import rigid_tendon_force

SIMILAR = 0.8        # a_i >= 0.8 a_j within a synergist group ("within 20 %")


def rest_activations(model: Model, q: np.ndarray, synergists: dict[str, list[str]] | None = None
                     ) -> np.ndarray:
    """Activations (M,) at the free coordinates ``q`` (rad) for rigid-tendon muscles."""
    names = free_coordinates(model)
    dynamics = compile_dynamics(model)
    full = dynamics.full_coordinates(model, np.asarray(q, float))
    lengths, arms = evaluate_geometry(compile_model(model), full)
    lengths, R = lengths[0], arms[0][:, [model.coordinate_index(c) for c in names]].T
    tau = np.array(dynamics.gravity(np.asarray(q, float))).ravel()
    muscles = model.muscles
    passive = np.array([float(rigid_tendon_force(m, 0.0, lengths[i], 0.0))
                        for i, m in enumerate(muscles)])
    active = np.array([float(rigid_tendon_force(m, 1.0, lengths[i], 0.0))
                       for i, m in enumerate(muscles)]) - passive
    f_max = np.array([m.max_isometric_force for m in muscles])
    lower, upper = passive / f_max, (active + passive) / f_max          # a in [0, 1]
    G, h = _similarity_rows(model, synergists or {}, active, passive, f_max)
    solution = solve_frames(np.ones((1, len(muscles))), (R * f_max)[None], tau[None],
                            lower[None], upper[None], G[None] if len(G) else None,
                            h[None] if len(G) else None)
    if not solution.solved[0]:
        raise InputError(f"no rest state at q = {np.round(q, 4)} rad: the muscles cannot hold "
                         "the posture against gravity within their bounds and synergist rules")
    y = solution.x[0]
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.where(active > 0, (f_max * y - passive) / active, 0.0)
    return np.clip(a, 0.0, 1.0)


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
