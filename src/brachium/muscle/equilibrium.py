"""Isometric equilibrium: the fibre length at which fibre force along the tendon equals tendon
force at zero fibre velocity (F^M cos(alpha) = F^T), for many postures at once.

The root is bracketed between the shortest admissible fibre length and the length at which the
tendon is slack, then refined by the Illinois variant of regula falsi, so the solve never leaves
the bracket and never returns NaN. Frames whose residual stays above tolerance are flagged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import Muscle
from .families import clamp_activation, curve_family
from .pennation import (
    fiber_length_along_tendon,
    fiber_length_from_projection,
    minimum_fiber_length,
    pennation_angle,
)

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


def _fiber_state(muscle: Muscle, mt_length, fiber_length, activation):
    """Pennation, tendon strain and normalised forces for a given fibre length."""
    family = curve_family(muscle)
    width = muscle.fiber_width
    alpha = pennation_angle(fiber_length, width, muscle.maximum_pennation_angle)
    cos_alpha = np.cos(alpha)
    tendon_length = mt_length - fiber_length * cos_alpha
    strain = tendon_length / muscle.tendon_slack_length - 1.0
    lceN = fiber_length / muscle.optimal_fiber_length
    with np.errstate(over="ignore", invalid="ignore"):
        active = activation * family.active_force_length(lceN, muscle.curves)
        passive = family.passive_force_length(lceN, muscle.curves)
        tendon = family.tendon_force_length(strain, muscle.curves)
    return alpha, tendon_length, strain, active, passive, tendon


def _residual(muscle, mt_length, fiber_length, activation):
    alpha, _, _, active, passive, tendon = _fiber_state(muscle, mt_length, fiber_length, activation)
    return (active + passive) * np.cos(alpha) - tendon


def _bracket(muscle: Muscle, mt_length):
    """Shortest admissible fibre length and the fibre length with a slack tendon (m)."""
    width = muscle.fiber_width
    l_min = float(minimum_fiber_length(muscle.optimal_fiber_length,
                                       muscle.pennation_angle_at_optimal,
                                       muscle.maximum_pennation_angle))
    l_min = max(l_min, 1e-6 * muscle.optimal_fiber_length)
    projected_min = float(fiber_length_along_tendon(l_min, width))
    slack = np.maximum(mt_length - muscle.tendon_slack_length, projected_min)
    return np.full_like(mt_length, l_min), fiber_length_from_projection(slack, width)


def _solve_column(muscle: Muscle, mt_length, activation):
    """Fibre length (m) and convergence/lower-bound flags for one muscle over N frames."""
    lo, hi = _bracket(muscle, mt_length)
    if muscle.ignore_tendon_compliance:
        return hi, np.ones_like(hi, bool), hi <= lo
    f_lo = _residual(muscle, mt_length, lo, activation)
    f_hi = _residual(muscle, mt_length, hi, activation)
    at_bound = f_lo >= 0.0
    x = np.where(at_bound, lo, hi)
    fx = np.where(at_bound, 0.0, f_hi)
    active = ~at_bound & (np.abs(f_hi) > FORCE_TOLERANCE)
    side = np.zeros_like(x)          # Illinois bookkeeping: which end was kept last time
    for _ in range(MAX_ITERATIONS):
        if not active.any():
            break
        x_new = np.where(active, (lo * f_hi - hi * f_lo) / np.where(f_hi != f_lo, f_hi - f_lo, 1), x)
        x_new = np.where(np.isfinite(x_new) & (x_new > lo) & (x_new < hi), x_new, 0.5 * (lo + hi))
        f_new = _residual(muscle, mt_length, x_new, activation)
        upper = f_new > 0.0
        keep_lo, keep_hi = active & upper, active & ~upper
        f_lo = np.where(keep_lo & (side == -1), 0.5 * f_lo, f_lo)
        f_hi = np.where(keep_hi & (side == 1), 0.5 * f_hi, f_hi)
        hi, f_hi = np.where(keep_lo, x_new, hi), np.where(keep_lo, f_new, f_hi)
        lo, f_lo = np.where(keep_hi, x_new, lo), np.where(keep_hi, f_new, f_lo)
        side = np.where(keep_lo, -1, np.where(keep_hi, 1, side))
        x, fx = np.where(active, x_new, x), np.where(active, f_new, fx)
        active &= (np.abs(fx) > FORCE_TOLERANCE) & (hi - lo > LENGTH_TOLERANCE)
    converged = at_bound | (np.abs(fx) <= FORCE_TOLERANCE) | (hi - lo <= LENGTH_TOLERANCE)
    return x, converged, at_bound


def solve_isometric_equilibrium(muscles: list[Muscle], mt_length, activation) -> MuscleState:
    """Equilibrate M muscles at N frames.

    mt_length: (N, M) muscle-tendon lengths (m); activation: broadcastable to (N, M), in [0, 1]
    (Thelen muscles use max(a, minimum_activation), as OpenSim). Muscles with
    ``ignore_tendon_compliance`` use a rigid tendon of slack length."""
    mt_length = np.atleast_2d(np.asarray(mt_length, float))
    activation = np.broadcast_to(np.asarray(activation, float), mt_length.shape)
    columns = []
    for j, muscle in enumerate(muscles):
        a = np.asarray(clamp_activation(muscle, activation[:, j]), float)
        lce, ok, at_bound = _solve_column(muscle, mt_length[:, j], a)
        alpha, tl, strain, act, pas, ten = _fiber_state(muscle, mt_length[:, j], lce, a)
        fo = muscle.max_isometric_force
        tendon_force = (act + pas) * np.cos(alpha) * fo if muscle.ignore_tendon_compliance \
            else ten * fo
        columns.append((lce, lce / muscle.optimal_fiber_length, alpha, tl, strain, tendon_force,
                        act * fo, pas * fo, ok, at_bound))
    stacked = [np.column_stack(c) if columns else np.zeros(mt_length.shape) for c in zip(*columns,
                                                                                      strict=True)]
    return MuscleState(*stacked)
