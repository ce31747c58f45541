"""Inverse kinematics from markers: per frame, the free coordinates that minimise the weighted
sum of squared distances between the model's markers and the measured ones (seed 001 eq. 1),
within the ranges of clamped coordinates (OpenSim's rule), coupled coordinates following their
couplers, warm-started from the previous frame.

Each frame is solved by damped Gauss-Newton (Levenberg-Marquardt) steps on the CasADi residual
and its exact Jacobian, projected onto the bounds, until the step is below ``tolerance``."""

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
    largest marker distance (m), markers used, and the solver's status."""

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
    q = np.clip([model.coordinate(n).default_value for n in names], lower, upper)
    rows, errors = [], []
    for frame, target in enumerate(measured):
        seen = np.isfinite(target)
        if seen.sum() < 3:
            raise InputError(f"frame {frame} (t = {markers.index[frame]:g} s): no marker seen")
        goal = np.where(seen, target, 0.0)
        q, iterations = _solve_frame(markers_and_jacobian, q, goal, w * seen, lower, upper,
                                     tolerance)
        where = np.array(markers_and_jacobian(q)[0]).ravel()
        distance = np.linalg.norm((where - goal).reshape(-1, 3), axis=1)
        distance = distance[seen.reshape(-1, 3).all(axis=1)]
        rows.append(q)
        errors.append((np.sqrt(np.mean(distance**2)), distance.max(), len(distance), iterations))
    index = markers.index
    return InverseKinematicsResult(
        pd.DataFrame(rows, index=index, columns=names),
        pd.DataFrame(errors, index=index, columns=["rms", "max", "markers", "iterations"]))


MAX_ITERATIONS = 100


def _solve_frame(markers_and_jacobian, q, goal, scale, lower, upper, tolerance):
    """Levenberg-Marquardt from q, steps projected onto [lower, upper]; (q, iterations)."""
    damping = 1e-6

    def cost_at(x):
        where, jac = markers_and_jacobian(x)
        r = scale * (np.array(where).ravel() - goal)
        return r, scale[:, None] * np.array(jac), r @ r

    r, J, cost = cost_at(q)
    for iteration in range(1, MAX_ITERATIONS + 1):
        normal = J.T @ J
        step = np.linalg.solve(normal + damping * np.diag(np.diag(normal) + 1e-12), -J.T @ r)
        trial = np.clip(q + step, lower, upper)
        r_new, J_new, cost_new = cost_at(trial)
        if cost_new <= cost:
            moved = np.abs(trial - q).max()
            q, r, J, cost, damping = trial, r_new, J_new, cost_new, max(damping / 10, 1e-12)
            if moved < tolerance:
                return q, iteration
        else:
            damping *= 10
            if damping > 1e12:
                return q, iteration
    return q, MAX_ITERATIONS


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
