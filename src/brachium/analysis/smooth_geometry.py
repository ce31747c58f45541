"""Lengths and moment arms of the smooth paths (:mod:`brachium.path.smooth_path`) at many
postures: the nodes found by damped Newton steps, the moment arms by implicit differentiation.

Per muscle, all postures go together: each step evaluates the path's functions at every posture
not yet converged (one mapped CasADi call) and solves their block-tridiagonal systems at once
(:mod:`brachium.block_tridiagonal`). Two phases: Gauss-Newton steps on the quadratic penalty
(robust: its model holds across the surfaces) bring the nodes near their place, then Newton
steps on the cubic (the Hessian's convex part where the exact one is not positive definite)
converge to a stationary point of the smooth energy. A step moves no node by more than
MAX_STEP and is halved until the energy falls. A posture that has not converged after the
steps given is NaN, and named in a warning."""

from __future__ import annotations

import warnings

import casadi as ca
import numpy as np

from ..block_tridiagonal import cholesky
from ..errors import BrachiumWarning
from ..model import Model, WrapObject
from ..native.batch import map_frames
from ..path.smooth_path import SmoothPathFunctions, smooth_path_functions
from ..validation.postures import as_postures

FIRST_TOLERANCE = 1e-3
"""mm: the energy gradient at which the first phase hands over to the second."""
TOLERANCE = 1e-8
"""mm: the energy gradient (largest entry) at which a path has converged."""
STEPS = 80
"""Steps per phase at most."""
HALVINGS = 16
ARMIJO = 1e-4
THREADS = 2
ROUNDING = 1e-12


class SmoothPathWarning(BrachiumWarning):
    """Smooth paths not found at some postures (their lengths and moment arms are NaN)."""


def smooth_lengths_and_moment_arms(model: Model, q) -> tuple[np.ndarray, np.ndarray]:
    """Every muscle's smooth-path length (N, M) in m and moment arms −∂l/∂q (N, M, C) in m at
    the postures ``q`` (N, C). Muscles no wrap acts on have their straight path through their
    points. Where a path's nodes do not converge, NaN and a :class:`SmoothPathWarning`."""
    from ..compile import compile_model
    from .geometry import raw_geometry

    q = as_postures(model, q)
    lengths, arms = raw_geometry(compile_model(model.without_wraps(WrapObject), jit=False), q)
    lengths, arms = lengths.copy(), arms.copy()
    for m in range(len(model.muscles)):
        functions = smooth_path_functions(model, m)
        if functions is not None:
            lengths[:, m], arms[:, m], failed = smooth_path_geometry(functions, q)
            if failed.any():
                warnings.warn(SmoothPathWarning(
                    f"muscle '{functions.muscle}': smooth path not found at {failed.sum()} of "
                    f"{len(q)} postures (first: row {int(np.flatnonzero(failed)[0])}); their "
                    "lengths and moment arms are NaN"), stacklevel=2)
    return lengths, arms


def smooth_path_geometry(functions: SmoothPathFunctions, q: np.ndarray
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One muscle's smooth path at the postures q (N, C): lengths (N,) m, moment arms (N, C)
    m, and (N,) True where the nodes did not converge (NaN there)."""
    x = _at(functions.start, q)[0][:, :, 0]
    x, _ = _descend(functions.quadratic, functions.quadratic_energy, None, x, q, FIRST_TOLERANCE,
                    functions.max_step)
    x, converged = _descend(functions.cubic, functions.cubic_energy, functions.exact, x, q,
                            TOLERANCE, functions.max_step)
    length, dl_dx = (a[:, :, 0] for a in _at(functions.length, x, q))
    factors = cholesky(*_block_arrays(*_at(functions.exact, x, q), functions.nodes))
    lam = factors.solve(dl_dx.reshape(len(q), -1, 3)).reshape(len(q), -1)
    dl_dq = _at(functions.adjoint, x, q, lam)[0][:, 0, :]
    failed = ~(converged & factors.ok)
    length = length[:, 0]
    length[failed] = np.nan
    dl_dq[failed] = np.nan
    return length, -dl_dq, failed


def _descend(terms, energy, exact, x, q, tolerance, max_step):
    """Damped (Gauss-)Newton steps at every posture until the gradient's largest entry is below
    ``tolerance``, no node moving more than ``max_step`` (mm) in a step; ``exact`` (optional):
    the Hessian's blocks, used where positive definite.
    Returns the nodes and (N,) whether each posture converged."""
    x = x.copy()
    going = np.arange(len(q))
    converged = np.zeros(len(q), bool)
    for _ in range(STEPS):
        e, g, diagonal, below = _at(terms, x[going], q[going])
        g = g[:, :, 0]
        done = np.abs(g).max(axis=1) < tolerance
        converged[going[done]] = True
        keep = ~done
        going, e, g = going[keep], e[keep, 0, 0], g[keep]
        if not len(going):
            break
        direction = _newton_direction(exact, x[going], q[going], g, diagonal[keep],
                                      below[keep], max_step)
        x[going] = _line_search(energy, x[going], q[going], e, g, direction)
    return x, converged


def _newton_direction(exact, x, q, g, diagonal, below, max_step):
    """The step: ``exact``'s Hessian blocks where positive definite (or none given), the convex
    model's (``diagonal``, ``below``) elsewhere; scaled so that no node moves more than
    ``max_step``."""
    n = g.shape[1] // 3
    rhs = -g.reshape(len(g), n, 3)
    direction = np.empty_like(rhs)
    convex = np.ones(len(g), bool)
    if exact is not None:
        factors = cholesky(*_block_arrays(*_at(exact, x, q), n))
        direction[factors.ok] = factors.solve(rhs)[factors.ok]
        convex = ~factors.ok
    if convex.any():
        direction[convex] = cholesky(*_block_arrays(diagonal[convex], below[convex], n)
                                     ).solve(rhs[convex])
    direction = direction.reshape(len(g), -1)
    largest = np.abs(direction).max(axis=1, initial=0)
    return direction * np.minimum(1, max_step / np.maximum(largest, 1e-300))[:, None]


def _line_search(energy, x, q, e, g, direction):
    """x + α d with α halved from 1 until Armijo's rule holds (x where none does). Where the
    decrease predicted is below the energy's rounding (near convergence), the full step."""
    slope = np.einsum("ni,ni->n", g, direction)
    rounding = np.abs(slope) < ROUNDING * np.maximum(np.abs(e), 1)
    out = x.copy()
    pending = np.arange(len(x))
    alpha = 1.0
    for _ in range(HALVINGS):
        trial = x[pending] + alpha * direction[pending]
        fine = rounding[pending] | (_at(energy, trial, q[pending])[0][:, 0, 0] <= (
            e[pending] + ARMIJO * alpha * slope[pending]))
        out[pending[fine]] = trial[fine]
        pending = pending[~fine]
        if not len(pending):
            break
        alpha /= 2
    return out


def _at(fn: ca.Function, *inputs: np.ndarray) -> list[np.ndarray]:
    """:func:`~brachium.native.batch.map_frames` on THREADS threads, the frames padded to a
    power of two so that a few mapped functions serve every size of the shrinking batch."""
    n = len(inputs[0])
    size = 1 << max(n - 1, 0).bit_length()
    padded = [np.concatenate([x, np.repeat(x[-1:], size - n, axis=0)]) for x in inputs]
    return [y[:n] for y in map_frames(fn, *padded, threads=THREADS)]


def _block_arrays(diagonal, below, n):
    """(N, n, 3, 3) diagonal and (N, n−1, 3, 3) sub-diagonal blocks from the functions' column-
    major 9-vectors."""
    N = len(diagonal)
    diagonal = diagonal.reshape(N, n, 3, 3).transpose(0, 1, 3, 2)
    below = below.reshape(N, max(n - 1, 0), 3, 3).transpose(0, 1, 3, 2)
    return diagonal, below
