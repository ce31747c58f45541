"""Inverse kinematics from markers: per frame, the free coordinates that minimise the weighted
sum of squared distances between the model's markers and the measured ones (seed 001 eq. 1),
within the ranges of clamped coordinates (OpenSim's rule), coupled coordinates following their
couplers, warm-started from the previous frame.

Each frame is solved by damped Gauss-Newton (Levenberg-Marquardt) steps on the CasADi residual
and its exact Jacobian, projected onto the bounds, until the step is below ``tolerance``; frames
are solved BLOCK at a time, each block warm-started from the last solution of the block before.
STEPS_PER_CALL steps of a whole block are one call of one CasADi function (``jit``: its
four-lane machine code), so Python runs once per three steps, not once per operation."""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np
import pandas as pd

from ..dynamics import free_coordinates, full_coordinate_vector
from ..errors import InputError
from ..io.storage import write_storage
from ..io.trc import AXES
from ..kinematics import body_transforms
from ..model import Model
from ..native import native_or_warn
from ..native.batch import map_frames
from ..native.simd import machine_code
from ..results import Result
from ..validation.markers import check_marker_table


@dataclass(frozen=True)
class InverseKinematicsResult(Result):
    """``coordinates`` (rad, m) per frame (index time, s); ``errors`` per frame, tabulated when
    first asked for: RMS and largest marker distance (m), markers used, the model markers
    missing from the frame, and the solver's iterations; ``converged`` per frame (the step
    fell below the tolerance within the iteration limit); ``backend``: ``"simd"`` (four-lane
    machine code) or ``"vm"`` (CasADi's virtual machine)."""

    coordinates: pd.DataFrame
    marker_report: Callable[[], pd.DataFrame] = field(repr=False, compare=False)
    converged: np.ndarray = field(default_factory=lambda: np.zeros(0, bool), repr=False,
                                  compare=False)
    backend: str = "vm"

    @functools.cached_property
    def errors(self) -> pd.DataFrame:
        return self.marker_report()

    @property
    def success(self) -> bool:
        return bool(np.all(self.converged))

    @property
    def message(self) -> str:
        stuck = np.flatnonzero(~self.converged)
        if not stuck.size:
            return f"all {len(self.coordinates)} frames converged"
        times = self.coordinates.index.to_numpy()
        return (f"{stuck.size} frame(s) did not converge in {MAX_ITERATIONS} iterations, "
                f"first frame {stuck[0]} (t = {times[stuck[0]]:.6g} s)")

    def to_dataframe(self) -> pd.DataFrame:
        return self.coordinates

    def tables(self) -> dict[str, pd.DataFrame]:
        return {"coordinates": self.coordinates, "marker_errors": self.errors}

    def to_mot(self, model: Model, path: str | Path) -> Path:
        """Write the coordinates as an OpenSim motion (rotational coordinates in degrees)."""
        table = self.coordinates.copy()
        for name in table.columns:
            if model.coordinate(name).motion_type == "rotational":
                table[name] = np.degrees(table[name])
        return write_storage(table, path, name="Coordinates", in_degrees=True)


def inverse_kinematics(model: Model, markers: pd.DataFrame, *,
                       weights: dict[str, float] | None = None,
                       tolerance: float = 1e-8, jit: bool = False) -> InverseKinematicsResult:
    """Coordinates per frame from ``markers`` (DataFrame as ``io.read_trc`` gives it: index time,
    columns (marker, axis), m). Markers named in both the model's MarkerSet and the table are
    used, with ``weights`` (default 1); a marker missing (NaN) in a frame is left out there.
    ``jit``: the solver's step as machine code (four frames per instruction where AVX2 is
    available; compiled once, cached on disk)."""
    names = free_coordinates(model)
    used = check_marker_table(model, markers, weights)
    column = {label: j for j, label in enumerate(markers.columns)}
    weights = weights or {}
    w = np.sqrt(np.repeat([weights.get(n, 1.0) for n in used], 3))
    markers_and_jacobian = _marker_function(model, tuple(names), tuple(used))
    lower, upper = _bounds(model, names)
    measured = markers.to_numpy(float)[:, [column[(m, a)] for m in used for a in AXES]]
    seen = np.isfinite(measured)
    blind = np.flatnonzero(seen.sum(axis=1) < 3)
    if blind.size:
        raise InputError(f"frame {blind[0]} (t = {markers.index[blind[0]]:g} s): fewer than 3 "
                         "marker coordinates seen")
    goal, scale = np.where(seen, measured, 0.0), w * seen
    q = np.clip([model.coordinate(n).default_value for n in names], lower, upper)
    steps, backend = _stepper(_step_function(markers_and_jacobian, tolerance), lower, upper, jit)
    solved, iterations, converged = [], [], []
    for first in range(0, len(goal), BLOCK):
        block = slice(first, first + BLOCK)
        q_block, its, done = _solve_block(steps, q, goal[block], scale[block])
        solved.append(q_block)
        iterations.append(its)
        converged.append(done)
        q = q_block[-1]
    q_all = np.vstack(solved)

    def marker_report() -> pd.DataFrame:
        where = _positions(markers_and_jacobian, q_all)
        distance = np.linalg.norm((where - goal).reshape(len(goal), -1, 3), axis=2)
        distance = np.where(seen.reshape(len(goal), -1, 3).all(axis=2), distance, np.nan)
        return pd.DataFrame({"rms": np.sqrt(np.nanmean(distance**2, axis=1)),
                             "max": np.nanmax(distance, axis=1),
                             "markers": np.isfinite(distance).sum(axis=1),
                             "missing": _missing(distance, used),
                             "iterations": np.concatenate(iterations)}, index=markers.index)

    return InverseKinematicsResult(pd.DataFrame(q_all, index=markers.index,
                                                columns=_columns(tuple(names))), marker_report,
                                   np.concatenate(converged), backend)


@functools.lru_cache(maxsize=64)
def _columns(names: tuple[str, ...]) -> pd.Index:
    """Coordinate labels (an index is immutable: results of one model share it)."""
    return pd.Index(names)


def _missing(distance: np.ndarray, used: list[str]) -> list[str]:
    """Per frame, the markers (comma separated) whose distance is NaN."""
    names = np.array(used)
    gaps = ~np.isfinite(distance)
    missing = [""] * len(distance)
    for k in np.flatnonzero(gaps.any(axis=1)):
        missing[k] = ", ".join(names[gaps[k]])
    return missing


MAX_ITERATIONS = 100
BLOCK = 64
"""Frames solved together; each block starts from the last solution of the one before."""


def _positions(markers_and_jacobian, q: np.ndarray) -> np.ndarray:
    """Model markers (F, 3M) at F postures q (F, N), without their Jacobians."""
    return map_frames(_positions_only(markers_and_jacobian), q)[0][:, :, 0]


@functools.lru_cache(maxsize=16)
def _positions_only(markers_and_jacobian: ca.Function) -> ca.Function:
    q = ca.SX.sym("q", markers_and_jacobian.nnz_in(0))
    return ca.Function("marker_positions", [q], [markers_and_jacobian(q)[0]])


def _solve_block(steps, start, goal, scale):
    """Levenberg-Marquardt for F frames at once, each from ``start``; (q (F, N), iterations
    (F,), converged (F,)). ``steps`` (from :func:`_stepper`) takes STEPS_PER_CALL steps of all frames."""
    frames = len(goal)
    state = (np.tile(start, (frames, 1)), np.full(frames, 1e-6), np.ones(frames),
             np.zeros(frames))
    for _ in range(0, MAX_ITERATIONS, STEPS_PER_CALL):
        state = steps(*state, goal, scale)
        if not state[2].any():
            break
    q, _, live, iterations = state
    return q, iterations.astype(int), live == 0


STEPS_PER_CALL = 3
"""Solver steps unrolled in one call: most frames of a smooth motion converge in 3 to 5."""


def _stepper(step: ca.Function, lower: np.ndarray, upper: np.ndarray, jit: bool):
    """((q (F, N), damping, live, iterations (F,), goal, weights (F, 3M)) -> the same four after
    :func:`_step_function`'s steps of each frame: one mapped CasADi call, or four-lane machine
    code with ``jit`` where available; the backend's name)."""
    native = native_or_warn(_native_step(step), "inverse kinematics") if jit else None
    if native is None:
        def mapped(q, damping, live, iterations, goal, weight):
            out = map_frames(step, q, damping, live, iterations, goal, weight, lower, upper)
            return out[0][:, :, 0], *(v[:, 0, 0] for v in out[1:])
        return mapped, "vm"

    def machine(q, damping, live, iterations, goal, weight):
        q, damping, live, iterations = native(q, damping[:, None], live[:, None],
                                              iterations[:, None], goal, weight, lower, upper)
        return q, damping[:, 0], live[:, 0], iterations[:, 0]
    return machine, "simd"


@functools.lru_cache(maxsize=16)
def _native_step(step: ca.Function):
    return machine_code(step)


@functools.lru_cache(maxsize=16)
def _step_function(markers_and_jacobian: ca.Function, tolerance: float) -> ca.Function:
    """STEPS_PER_CALL damped Gauss-Newton steps of one frame: (q, damping, live, iterations,
    goal, weights, lower, upper) -> (q, damping, live, iterations). A step is taken while the
    frame is live: the trial point (projected onto the bounds) replaces q if it lowers the
    weighted squared marker error (damping / 10), else damping × 10; the frame stops when a
    proposed step moves no coordinate by ``tolerance`` or the damping exceeds 1e12."""
    n, m = markers_and_jacobian.nnz_in(0), markers_and_jacobian.size1_out(0)
    q, damping, live, count = (ca.SX.sym("q", n), ca.SX.sym("damping"), ca.SX.sym("live"),
                               ca.SX.sym("iterations"))
    goal, weight = ca.SX.sym("goal", m), ca.SX.sym("weights", m)
    lower, upper = ca.SX.sym("lower", n), ca.SX.sym("upper", n)
    inputs = [q, damping, live, count, goal, weight, lower, upper]
    for _ in range(STEPS_PER_CALL):
        where, jac = markers_and_jacobian(q)
        r, J = weight * (where - goal), ca.diag(weight) @ jac
        normal = J.T @ J
        damped = normal + damping * ca.diag(ca.diag(normal) + 1e-12)
        trial = ca.fmin(ca.fmax(q + ca.solve(damped, -J.T @ r), lower), upper)
        r_trial = weight * (markers_and_jacobian(trial)[0] - goal)
        better = ca.dot(r_trial, r_trial) <= ca.dot(r, r)
        moved = ca.mmax(ca.fabs(trial - q))
        count = count + live
        q = ca.if_else(live * better, trial, q)
        damping = ca.if_else(live, ca.if_else(better, ca.fmax(damping / 10, 1e-12),
                                              damping * 10), damping)
        live = live * (moved >= tolerance) * (damping <= 1e12)
    return ca.Function("ik_steps", inputs, [q, damping, live, count], {"cse": True})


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
