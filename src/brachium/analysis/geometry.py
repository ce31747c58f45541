"""Muscle-tendon lengths, lengthening velocities and moment arms over many postures."""

from __future__ import annotations

import numpy as np

from ..compile import CompiledModel, compile_model
from ..model import Model
from ..validation.postures import as_postures

PARALLEL_THREADS = 2
PARALLEL_MIN_FRAMES = 64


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
