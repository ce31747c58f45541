"""Muscle-tendon lengths, lengthening velocities and moment arms over many postures."""

from __future__ import annotations

import numpy as np

from ..compile import CompiledModel, compile_model
from ..errors import InputError
from ..model import Model

PARALLEL_THREADS = 2
PARALLEL_MIN_FRAMES = 64


RANGE_TOLERANCE = 1e-6      # rad or m beyond a coordinate's range still accepted


def as_postures(model: Model, q, what: str = "q", *, check_range: bool = True) -> np.ndarray:
    """Check and shape postures: (N, C) radians/metres, frames first; a single posture is (C,).

    A value outside its coordinate's range is refused (not clamped), naming the frame; columns
    of coupled (dependent) and locked coordinates are not used and not checked."""
    array = np.atleast_2d(np.asarray(q, dtype=float))
    n_coords = len(model.coordinates)
    if array.ndim != 2 or array.shape[1] != n_coords:
        raise InputError(f"{what} must have shape (N, {n_coords}) for coordinates "
                         f"{model.coordinate_names}, got {np.shape(q)}")
    bad = ~np.isfinite(array)
    if bad.any():
        frame, col = np.argwhere(bad)[0]
        raise InputError(f"{what}: frame {frame}, coordinate '{model.coordinate_names[col]}' is "
                         f"{array[frame, col]} (every value must be finite)")
    if check_range:
        _check_ranges(model, array, what)
    return array


def _check_ranges(model: Model, q: np.ndarray, what: str) -> None:
    used = set(model.independent_coordinate_names)
    for i, c in enumerate(model.coordinates):
        if c.name not in used or c.locked:
            continue
        outside = np.flatnonzero((q[:, i] < c.range[0] - RANGE_TOLERANCE)
                                 | (q[:, i] > c.range[1] + RANGE_TOLERANCE))
        if outside.size:
            frame = outside[0]
            unit, scale = ("deg", np.degrees) if c.motion_type == "rotational" else ("m", float)
            raise InputError(f"{what}: frame {frame}, coordinate '{c.name}' = "
                             f"{scale(q[frame, i]):.6g} {unit} is outside its range "
                             f"{scale(c.range[0]):.6g} .. {scale(c.range[1]):.6g} {unit}")


def evaluate_geometry(compiled: CompiledModel, q: np.ndarray, *, with_moment_arms: bool = True):
    """Lengths (N, M) and, if asked, moment arms (N, M, C) at the postures q (N, C)."""
    n = q.shape[0]
    if compiled.batch is not None:
        lengths, arms = compiled.batch(q)
        return (lengths[:, :, 0], arms) if with_moment_arms else lengths[:, :, 0]
    fn = compiled.geometry if with_moment_arms else compiled.lengths
    mapped = (fn.map(n, "thread", PARALLEL_THREADS) if n >= PARALLEL_MIN_FRAMES else fn.map(n))
    out = mapped(q.T)
    if not with_moment_arms:
        return np.array(out).T
    n_m = len(compiled.model.muscles)
    lengths = np.array(out[0]).T
    arms = np.array(out[1]).reshape(n_m, -1, n, order="F").transpose(2, 0, 1)
    return lengths, arms


def muscle_tendon_lengths(model: Model, q, *, jit: bool = False) -> np.ndarray:
    """Muscle-tendon lengths (m), shape (N, M), at postures q (N, C) in rad (or m).

    jit=True: compile to machine code first (worth it for many thousands of postures)."""
    return evaluate_geometry(compile_model(model, jit=jit), as_postures(model, q),
                             with_moment_arms=False)


def moment_arms(model: Model, q, *, jit: bool = False) -> np.ndarray:
    """Moment arms r = -dl/dq (m for rotational coordinates), shape (N, M, C).

    Positive: tension drives the coordinate positive (OpenSim's sign)."""
    return evaluate_geometry(compile_model(model, jit=jit), as_postures(model, q))[1]


def lengths_and_moment_arms(model: Model, q, *, jit: bool = False):
    """Both at once (one evaluation): lengths (N, M) in m and moment arms (N, M, C)."""
    return evaluate_geometry(compile_model(model, jit=jit), as_postures(model, q))


def lengthening_velocities(model: Model, q, qdot) -> np.ndarray:
    """Muscle-tendon lengthening speeds dl/dt = -r(q)·qdot (m/s), shape (N, M)."""
    q = as_postures(model, q)
    qdot = as_postures(model, qdot, "qdot", check_range=False)
    arms = evaluate_geometry(compile_model(model), q)[1]
    return -np.einsum("nmc,nc->nm", arms, qdot)
