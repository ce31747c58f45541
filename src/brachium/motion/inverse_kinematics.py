"""Inverse kinematics from markers: per frame, the free coordinates that minimise the weighted
sum of squared distances between the model's markers and the measured ones (seed 001 eq. 1),
within the ranges of clamped coordinates (OpenSim's rule), coupled coordinates following their
couplers, warm-started from the previous frame.

Each frame is solved by damped Gauss-Newton (Levenberg-Marquardt) steps on the CasADi residual
and its exact Jacobian, projected onto the bounds, until the step is below ``tolerance``; frames
are solved BLOCK at a time (one batched evaluation per step), each block warm-started from the
last solution of the block before."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np
import pandas as pd

from ..dynamics import free_coordinates, full_coordinate_vector
from ..errors import InputError
from ..io.storage import write_storage
from ..kinematics import body_transforms
from ..model import Model


@dataclass(frozen=True)
class InverseKinematicsResult:
    """``coordinates`` (rad, m) per frame (index time, s); ``errors`` per frame: RMS and
    largest marker distance (m), markers used, the model markers missing from the frame, and
    the solver's iterations."""

    coordinates: pd.DataFrame
    errors: pd.DataFrame

    def to_mot(self, model: Model, path: str | Path) -> Path:
        """Write the coordinates as an OpenSim motion (rotational coordinates in degrees)."""
        table = self.coordinates.copy()
        for name in table.columns:
            if model.coordinate(name).motion_type == "rotational":
                table[name] = np.degrees(table[name])
        return write_storage(table, path, name="Coordinates", in_degrees=True)


def inverse_kinematics(model: Model, markers: pd.DataFrame, *,
                       weights: dict[str, float] | None = None,
                       tolerance: float = 1e-8) -> InverseKinematicsResult:
    """Coordinates per frame from ``markers`` (DataFrame as ``io.read_trc`` gives it: index time,
    columns (marker, axis), m). Markers named in both the model's MarkerSet and the table are
    used, with ``weights`` (default 1); a marker missing (NaN) in a frame is left out there."""
    names = free_coordinates(model)
    used = [m.name for m in model.markers if m.name in markers.columns.get_level_values(0)]
    if not used:
        raise InputError(f"no marker of model '{model.name}' ({[m.name for m in model.markers]}) "
                         f"is in the marker table")
    weights = weights or {}
    unknown = set(weights) - {m.name for m in model.markers}
    if unknown:
        raise InputError(f"weights for unknown marker(s) {sorted(unknown)}")
    w = np.sqrt(np.repeat([weights.get(n, 1.0) for n in used], 3))
    markers_and_jacobian = _marker_function(model, tuple(names), tuple(used))
    lower, upper = _bounds(model, names)
    measured = markers.loc[:, used].to_numpy(float)
    seen = np.isfinite(measured)
    blind = np.flatnonzero(seen.sum(axis=1) < 3)
    if blind.size:
        raise InputError(f"frame {blind[0]} (t = {markers.index[blind[0]]:g} s): fewer than 3 "
                         "marker coordinates seen")
    goal, scale = np.where(seen, measured, 0.0), w * seen
    q = np.clip([model.coordinate(n).default_value for n in names], lower, upper)
    solved, iterations = [], []
    for first in range(0, len(goal), BLOCK):
        block = slice(first, first + BLOCK)
        q_block, its = _solve_block(markers_and_jacobian, q, goal[block], scale[block], lower,
                                    upper, tolerance)
        solved.append(q_block)
        iterations.append(its)
        q = q_block[-1]
    q_all = np.vstack(solved)
    where = _evaluate(markers_and_jacobian, q_all)[0]
    distance = np.linalg.norm((where - goal).reshape(len(goal), -1, 3), axis=2)
    distance = np.where(seen.reshape(len(goal), -1, 3).all(axis=2), distance, np.nan)
    errors = pd.DataFrame({"rms": np.sqrt(np.nanmean(distance**2, axis=1)),
                           "max": np.nanmax(distance, axis=1),
                           "markers": np.isfinite(distance).sum(axis=1),
                           "missing": [", ".join(np.array(used)[~np.isfinite(row)])
                                       for row in distance],
                           "iterations": np.concatenate(iterations)}, index=markers.index)
    return InverseKinematicsResult(pd.DataFrame(q_all, index=markers.index, columns=names),
                                   errors)


MAX_ITERATIONS = 100
BLOCK = 64
"""Frames solved together; each block starts from the last solution of the one before."""


def _evaluate(markers_and_jacobian, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Model markers (F, 3M) and their Jacobians (F, 3M, N) at F postures q (F, N)."""
    where, jac = _mapped(markers_and_jacobian, len(q))(q.T)
    where = np.array(where).T
    return where, np.array(jac).reshape(where.shape[1], len(q), q.shape[1]).transpose(1, 0, 2)


@functools.lru_cache(maxsize=64)
def _mapped(fn: ca.Function, frames: int) -> ca.Function:
    return fn.map(frames)


def _solve_block(markers_and_jacobian, start, goal, scale, lower, upper, tolerance):
    """Levenberg-Marquardt for F frames at once, each from ``start``, steps projected onto
    [lower, upper]; (q (F, N), iterations (F,))."""
    frames = len(goal)
    q = np.tile(start, (frames, 1))
    damping = np.full(frames, 1e-6)
    iterations = np.zeros(frames, int)
    live = np.ones(frames, bool)

    def cost_at(x):
        where, jac = _evaluate(markers_and_jacobian, x)
        r = scale * (where - goal)
        return r, scale[:, :, None] * jac, np.einsum("fi,fi->f", r, r)

    r, J, cost = cost_at(q)
    for _ in range(MAX_ITERATIONS):
        iterations += live
        normal = np.einsum("fij,fik->fjk", J, J)
        diagonal = np.einsum("fjj->fj", normal) + 1e-12
        damped = normal + damping[:, None, None] * np.einsum("fj,jk->fjk", diagonal,
                                                              np.eye(q.shape[1]))
        step = np.linalg.solve(damped, -np.einsum("fij,fi->fj", J, r)[:, :, None])[:, :, 0]
        trial = np.clip(q + step, lower, upper)
        r_new, J_new, cost_new = cost_at(trial)
        better = live & (cost_new <= cost)
        moved = np.abs(trial - q).max(axis=1)
        q[better], r[better], J[better], cost[better] = (trial[better], r_new[better],
                                                          J_new[better], cost_new[better])
        damping = np.where(better, np.maximum(damping / 10, 1e-12), damping * 10)
        live &= (moved >= tolerance) & (damping <= 1e12)     # a step below tolerance: done
        if not live.any():
            break
    return q, iterations


@functools.lru_cache(maxsize=16)
def _marker_function(model, names, used) -> ca.Function:
    q = ca.SX.sym("q", len(names))
    poses = body_transforms(model, full_coordinate_vector(model, names, q))
    by_name = {m.name: m for m in model.markers}
    points = [poses[by_name[n].body].apply(ca.DM(by_name[n].location)) for n in used]
    where = ca.vertcat(*points)
    return ca.Function("markers", [q], [where, ca.jacobian(where, q)], {"cse": True})


def _bounds(model, names) -> tuple[np.ndarray, np.ndarray]:
    """Ranges of clamped coordinates (OpenSim's IK bounds only those); others free."""
    lower = [model.coordinate(n).range[0] if model.coordinate(n).clamped else -np.inf
             for n in names]
    upper = [model.coordinate(n).range[1] if model.coordinate(n).clamped else np.inf
             for n in names]
    return np.array(lower), np.array(upper)
