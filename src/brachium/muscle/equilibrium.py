"""Isometric equilibrium: the fibre length at which fibre force along the tendon equals tendon
force at zero fibre velocity (F^M cos(alpha) = F^T), for many postures at once.

The root is bracketed between the shortest admissible fibre length and the length at which the
tendon is slack, then refined by the Illinois variant of regula falsi, so the solve never leaves
the bracket and never returns NaN. Frames whose residual stays above tolerance are flagged.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .. import mathops as mo
from ..model import Muscle
from .families import clamp_activation, curve_family, minimum_fiber_length, stack_curves
from .pennation import fiber_length_along_tendon, fiber_length_from_projection, pennation_angle

FORCE_TOLERANCE = 1e-8   # residual, in units of max isometric force (as OpenSim)
LENGTH_TOLERANCE = 1e-13  # bracket width (m)
MAX_ITERATIONS = 100


@dataclass(frozen=True)
class MuscleState:
    """Fibre and tendon state of M muscles at N frames: arrays of shape (N, M).

    Lengths in m, forces in N (active and passive fibre forces along the fibre), angles in rad.
    ``converged`` is False where the force balance was not met to tolerance;
    ``at_lower_bound`` is True where the fibre sits at its minimum length."""

    fiber_length: np.ndarray
    normalized_fiber_length: np.ndarray
    pennation_angle: np.ndarray
    tendon_length: np.ndarray
    tendon_strain: np.ndarray
    tendon_force: np.ndarray
    active_fiber_force: np.ndarray
    passive_fiber_force: np.ndarray
    converged: np.ndarray
    at_lower_bound: np.ndarray

    def failures(self, muscle_names: list[str]) -> list[str]:
        """One line per (frame, muscle) that did not converge."""
        frames, cols = np.nonzero(~self.converged)
        return [f"frame {f}: muscle '{muscle_names[c]}' did not reach force balance"
                for f, c in zip(frames, cols, strict=True)]


@dataclass(frozen=True)
class _Stack:
    """Muscles of one curve family as parameter arrays of shape (K,), so the solve runs on
    (N, K) arrays at once. Attribute names follow :class:`Muscle`; minimum_fiber_length is the
    shortest admissible fibre (pennation limit, the family's own floor, 1e-6 l_o), in m."""

    family: object
    curves: object
    max_isometric_force: np.ndarray
    optimal_fiber_length: np.ndarray
    tendon_slack_length: np.ndarray
    pennation_angle_at_optimal: np.ndarray
    maximum_pennation_angle: np.ndarray
    minimum_activation: np.ndarray
    minimum_fiber_length: np.ndarray
    rigid: np.ndarray

    @staticmethod
    @functools.lru_cache(maxsize=64)
    def of(muscles: tuple[Muscle, ...]) -> _Stack:
        """The stack of ``muscles`` (cached per muscle set; nothing writes to its arrays)."""
        family = curve_family(muscles[0])
        column = lambda name: np.array([getattr(m, name) for m in muscles], float)  # noqa: E731
        return _Stack(family, stack_curves(family, muscles), column("max_isometric_force"),
                      column("optimal_fiber_length"), column("tendon_slack_length"),
                      column("pennation_angle_at_optimal"), column("maximum_pennation_angle"),
                      column("minimum_activation"),
                      np.array([minimum_fiber_length(m) for m in muscles]),
                      np.array([m.ignore_tendon_compliance for m in muscles]))

    @staticmethod
    def of_one(muscle: Muscle) -> _Stack:
        """One muscle with its own (unstacked) curves and scalar parameters: the form the
        families evaluate symbolically (as the forward dynamics do)."""
        stack = _Stack.of((muscle,))
        scalars = {name: float(getattr(stack, name)[0]) for name in (
            "max_isometric_force", "optimal_fiber_length", "tendon_slack_length",
            "pennation_angle_at_optimal", "maximum_pennation_angle", "minimum_activation",
            "minimum_fiber_length")}
        return _Stack(stack.family, muscle.curves, rigid=bool(stack.rigid[0]), **scalars)

    @property
    def fiber_width(self) -> np.ndarray:
        return self.optimal_fiber_length * np.sin(self.pennation_angle_at_optimal)


def _fiber_state(stack: _Stack, mt_length, fiber_length, activation):
    """Pennation, tendon strain and normalised forces for given fibre lengths (N, K)."""
    alpha = pennation_angle(fiber_length, stack.fiber_width, stack.maximum_pennation_angle)
    tendon_length = mt_length - fiber_length * mo.cos(alpha)
    strain = tendon_length / stack.tendon_slack_length - 1.0
    lceN = fiber_length / stack.optimal_fiber_length
    with np.errstate(over="ignore", invalid="ignore"):
        active = activation * stack.family.active_force_length(lceN, stack.curves)
        passive = stack.family.passive_force_length(lceN, stack.curves)
        tendon = stack.family.tendon_force_length(strain, stack.curves)
    return alpha, tendon_length, strain, active, passive, tendon


def _residual(stack, mt_length, fiber_length, activation):
    alpha, _, _, active, passive, tendon = _fiber_state(stack, mt_length, fiber_length, activation)
    return (active + passive) * mo.cos(alpha) - tendon


@functools.lru_cache(maxsize=64)
def _frame_balance(muscles: tuple[Muscle, ...]) -> ca.Function:
    """:func:`_residual` of one frame as a CasADi function (muscle-tendon lengths, fibre
    lengths, activations; K each) -> K, built once per muscle set."""
    lmt, x, a = (ca.SX.sym(name, len(muscles)) for name in ("lmt", "x", "a"))
    return ca.Function("force_balance", [lmt, x, a], [ca.vertcat(*[
        _residual(_Stack.of_one(mu), lmt[k], x[k], a[k]) for k, mu in enumerate(muscles)])])


def _frame_residual(muscles: tuple[Muscle, ...], mt_length, activation):
    """fibre lengths (1, K) -> :func:`_residual` (1, K) at one frame's ``mt_length`` and
    ``activation`` (1, K), by :func:`_frame_balance` through a buffer (no conversions)."""
    lmt, fibre, a = (np.array(v, float).ravel() for v in (mt_length, mt_length, activation))
    out = np.empty(len(muscles))          # own copies above: ``fibre`` is rewritten per call
    buffer, evaluate = _frame_balance(muscles).buffer()
    for k, value in enumerate((lmt, fibre, a)):
        buffer.set_arg(k, memoryview(value))
    buffer.set_res(0, memoryview(out))

    def residual(fiber_length, kept=(buffer, lmt, a)):   # evaluate reads them: keep them
        fibre[:] = fiber_length.ravel()
        evaluate()
        return out.reshape(1, -1).copy()
    return residual


def _bracket(stack: _Stack, mt_length):
    """Shortest admissible fibre length and the fibre length with a slack tendon (m), (N, K);
    the latter is the former wherever a slack tendon leaves too little room for the fibre."""
    width, l_min = stack.fiber_width, stack.minimum_fiber_length
    projected_min = fiber_length_along_tendon(l_min, width)
    slack = mt_length - stack.tendon_slack_length
    hi = np.where(slack > projected_min, fiber_length_from_projection(slack, width), l_min)
    return np.broadcast_to(l_min, mt_length.shape).copy(), np.maximum(hi, l_min)


def _solve(stack: _Stack, mt_length, activation, residual=None):
    """Fibre lengths (m) and convergence / lower-bound flags, (N, K); ``residual``: fibre
    lengths -> :func:`_residual` at these lengths and activations, if not by NumPy."""
    residual = residual or (lambda x: _residual(stack, mt_length, x, activation))
    lo, hi = _bracket(stack, mt_length)
    rigid = np.broadcast_to(stack.rigid, lo.shape)
    f_lo, f_hi = residual(lo), residual(hi)
    at_bound = (f_lo >= 0.0) & ~rigid
    x = np.where(at_bound, lo, hi)
    fx = np.where(at_bound | rigid, 0.0, f_hi)
    active = ~at_bound & ~rigid & (np.abs(f_hi) > FORCE_TOLERANCE)
    side = np.zeros_like(x)          # Illinois bookkeeping: which end was kept last time
    for _ in range(MAX_ITERATIONS):
        if not active.any():
            break
        x_new = np.where(active, (lo * f_hi - hi * f_lo) / np.where(f_hi != f_lo, f_hi - f_lo, 1), x)
        x_new = np.where(np.isfinite(x_new) & (x_new > lo) & (x_new < hi), x_new, 0.5 * (lo + hi))
        f_new = residual(x_new)
        upper = f_new > 0.0
        keep_lo, keep_hi = active & upper, active & ~upper
        f_lo = np.where(keep_lo & (side == -1), 0.5 * f_lo, f_lo)
        f_hi = np.where(keep_hi & (side == 1), 0.5 * f_hi, f_hi)
        hi, f_hi = np.where(keep_lo, x_new, hi), np.where(keep_lo, f_new, f_hi)
        lo, f_lo = np.where(keep_hi, x_new, lo), np.where(keep_hi, f_new, f_lo)
        side = np.where(keep_lo, -1, np.where(keep_hi, 1, side))
        x, fx = np.where(active, x_new, x), np.where(active, f_new, fx)
        active &= (np.abs(fx) > FORCE_TOLERANCE) & (hi - lo > LENGTH_TOLERANCE)
    converged = rigid | at_bound | (np.abs(fx) <= FORCE_TOLERANCE) | (hi - lo <= LENGTH_TOLERANCE)
    return x, converged, at_bound | (rigid & (hi <= lo))


def _equilibrate_group(muscles: list[Muscle], mt_length, activation, compiled: bool
                       ) -> list[np.ndarray]:
    stack = _Stack.of(tuple(muscles))
    a = clamp_activation(stack.family, stack.minimum_activation, activation)
    fast = compiled and len(mt_length) == 1 and stack.family.FAST_SYMBOLIC
    residual = _frame_residual(tuple(muscles), mt_length, a) if fast else None
    lce, ok, at_bound = _solve(stack, mt_length, a, residual)
    alpha, tl, strain, act, pas, ten = _fiber_state(stack, mt_length, lce, a)
    fo = stack.max_isometric_force
    rigid_force = (act + pas) * np.cos(alpha)
    if stack.family.RIGID_TENDON_SLACK_AT_MINIMUM:
        rigid_force = np.where(at_bound, 0.0, rigid_force)
    tendon_force = np.where(stack.rigid, rigid_force, ten) * fo
    return [lce, lce / stack.optimal_fiber_length, alpha, tl, strain, tendon_force, act * fo,
            pas * fo, ok, at_bound]


def solve_isometric_equilibrium(muscles: list[Muscle], mt_length, activation, *,
                                compiled: bool = False) -> MuscleState:
    """Equilibrate M muscles at N frames.

    mt_length: (N, M) muscle-tendon lengths (m); activation: broadcastable to (N, M), in [0, 1]
    (Thelen and Millard muscles use max(a, minimum_activation), as OpenSim). Muscles with
    ``ignore_tendon_compliance`` use a rigid tendon of slack length (a Millard fibre that the
    rigid tendon would push below its minimum length carries no force, as OpenSim). Muscles of
    one curve family are solved together. ``compiled``: a single frame's force balance is
    evaluated by a CasADi function (built once per muscle set), not by NumPy, whose overhead
    dominates for a handful of muscles (arm26: 0.45 instead of 0.99 ms); for the families with
    closed-form curves (``FAST_SYMBOLIC``: Thelen, De Groote-Fregly; Millard's splines take
    seconds to build for MoBL-ARMS and evaluate no faster)."""
    mt_length = np.atleast_2d(np.asarray(mt_length, float))
    activation = np.broadcast_to(np.asarray(activation, float), mt_length.shape)
    fields = [np.zeros(mt_length.shape) for _ in range(8)] + [
        np.zeros(mt_length.shape, bool) for _ in range(2)]
    groups: dict[type, list[int]] = {}
    for j, muscle in enumerate(muscles):
        groups.setdefault(type(muscle.curves), []).append(j)
    for columns in groups.values():
        values = _equilibrate_group([muscles[j] for j in columns], mt_length[:, columns],
                                    activation[:, columns], compiled)
        for field_array, value in zip(fields, values, strict=True):
            field_array[:, columns] = value
    return MuscleState(*fields)
