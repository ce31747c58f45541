"""One small dense QP per frame, solved by DAQP (a dual active-set solver for dense problems):

    minimise ½ Σ w_i x_i²  subject to  A x = b,  G x <= h,  lower <= x <= upper

All frames go to DAQP at once, through CasADi's DAQP interface mapped over the frames (one call,
no Python per frame); each answer is then checked against the optimality conditions (equations,
bounds, stationarity, signs of the multipliers). Frames that fail the check, and problems with
soft constraints, are solved one by one through DAQP's own Python interface, each starting from
the previous frame's active set; frames that DAQP cannot solve keep NaN and their status, and
``diagnosis.py`` says why. Chosen by ``bench/qp_solvers.py``: on arm26's 121 frames the mapped
call takes 3 µs a frame (10 µs with the 40-plane stability cone), the frame loop 13 (16); through
``qpsolvers``, DAQP takes 18, quadprog 38, ProxQP 83 (and fails with the cone), OSQP 670 and
Clarabel 1,000 µs, the last two less exact.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import casadi as ca
import daqp
import numpy as np

from ..native.batch import map_frames

EQUALITY, INEQUALITY, ACTIVE, LOWER, SOFT = 5, 0, 1, 2, 8   # DAQP's constraint flags
SOLVED = (1, 2)                      # DAQP: optimal; optimal but a soft constraint is violated
STATUS = {-1: "infeasible", -2: "cycling", -3: "unbounded", -4: "iteration limit",
          -5: "non-convex", -6: "initial active set infeasible"}
CHECK_TOLERANCE = 1e-8
"""Largest residual of an optimality condition, relative to the problem's scale, that the
mapped solve may leave before a frame is solved again one by one."""


@dataclass(frozen=True)
class FrameSolutions:
    """``x`` (N, n); multipliers of the bounds (N, n), of A x = b (N, C) and of G x <= h
    (N, m), each the derivative of the optimal cost with respect to its right-hand side (zero
    where a bound is not active); DAQP's ``status`` per frame (1: optimal)."""

    x: np.ndarray
    bound_multipliers: np.ndarray
    equality_multipliers: np.ndarray
    inequality_multipliers: np.ndarray
    status: np.ndarray

    @property
    def solved(self) -> np.ndarray:
        return np.isin(self.status, SOLVED)


def solve_frames(weights, A, b, lower, upper, G=None, h=None, *, soft: bool = False,
                 tolerance: float = 1e-10, mapped: bool = True) -> FrameSolutions:
    """Solve the problem of each frame: weights, lower, upper (N, n); A (N, C, n), b (N, C);
    optional G (N, m, n), h (N, m); ``soft``: G x <= h may be violated where it must be (DAQP's
    soft constraints: the violation is penalised). Bounds may be ±inf. ``mapped=False``: frame
    by frame only (for comparison)."""
    N, C, n = A.shape
    m = 0 if G is None else G.shape[1]
    rows = np.ascontiguousarray(A if G is None else np.concatenate([A, G], axis=1))
    upper_all = np.hstack([upper, b] + ([] if G is None else [h]))
    lower_all = np.hstack([lower, b] + ([] if G is None else [np.full((N, m), -np.inf)]))
    x = np.full((N, n), np.nan)
    multipliers = np.zeros((N, n + C + m))
    status = np.zeros(N, int)
    again = np.arange(N)
    if mapped and not soft and N:
        x, multipliers = _mapped_solve(weights, rows, lower_all, upper_all, tolerance)
        good = _optimal(weights, rows, lower_all, upper_all, x, multipliers, C)
        status[good] = 1
        x[~good], multipliers[~good] = np.nan, 0.0
        again = np.flatnonzero(~good)
    sense = np.r_[np.zeros(n), np.full(C, EQUALITY),
                  np.full(m, SOFT if soft else INEQUALITY)].astype(np.int32)
    _frame_loop(weights, rows, lower_all, upper_all, sense, again, tolerance,
                x, multipliers, status)
    # DAQP's λ: ∇(½xᵀHx) + Σ λ_i a_i = 0, so d(cost)/d(rhs_i) = −λ_i.
    return FrameSolutions(x, -multipliers[:, :n], -multipliers[:, n:n + C],
                          -multipliers[:, n + C:], status)


def _mapped_solve(weights, rows, lower_all, upper_all, tolerance):
    """x (N, n) and DAQP's multipliers (N, n + rows) of every frame from one mapped call."""
    n = rows.shape[2]
    x, lam_x, lam_a = map_frames(_frame_qp(n, rows.shape[1], tolerance), weights, rows,
                                 lower_all[:, :n], upper_all[:, :n], lower_all[:, n:],
                                 upper_all[:, n:])
    return x[:, :, 0], np.hstack([lam_x[:, :, 0], lam_a[:, :, 0]])


@functools.lru_cache(maxsize=32)
def _frame_qp(n: int, rows: int, tolerance: float) -> ca.Function:
    """(w, A, lbx, ubx, lba, uba) -> (x, lam_x, lam_a) of DAQP on one frame."""
    qp = ca.conic("frame_qp", "daqp", {"h": ca.Sparsity.diag(n), "a": ca.Sparsity.dense(rows, n)},
                  {"error_on_fail": False, "daqp": {"primal_tol": tolerance}})
    w, a = ca.MX.sym("w", n), ca.MX.sym("a", rows, n)
    bounds = [ca.MX.sym(name, size) for name, size in
              (("lbx", n), ("ubx", n), ("lba", rows), ("uba", rows))]
    out = qp(h=ca.diag(w), a=a, **dict(zip(("lbx", "ubx", "lba", "uba"), bounds, strict=True)))
    return ca.Function("frame_qp", [w, a, *bounds], [out["x"], out["lam_x"], out["lam_a"]])


def _optimal(weights, rows, lower_all, upper_all, x, multipliers, C) -> np.ndarray:
    """Frames (N,) whose x and multipliers meet the optimality conditions: rows and bounds
    hold, w x + Σ λ_i a_i = 0, each λ_i > 0 only at its upper bound and < 0 only at its lower
    (equations take either sign), all within CHECK_TOLERANCE of the problem's scale."""
    n = x.shape[1]
    values = np.hstack([x, np.einsum("krn,kn->kr", rows, x)])
    span = np.where(np.isfinite(upper_all), np.abs(upper_all), 0.0)
    scale = 1.0 + np.maximum(span, np.where(np.isfinite(lower_all), np.abs(lower_all), 0.0))
    slack = CHECK_TOLERANCE * scale
    inside = ((values >= lower_all - slack) & (values <= upper_all + slack)).all(axis=1)
    lam = multipliers
    stationary = weights * x + lam[:, :n] + np.einsum("krn,kr->kn", rows, lam[:, n:])
    size = 1.0 + np.abs(lam).max(axis=1, initial=0.0)
    still = (np.abs(stationary) <= CHECK_TOLERANCE * size[:, None]).all(axis=1)
    equation = np.zeros(lam.shape[1], bool)
    equation[n:n + C] = True
    at_upper = values >= upper_all - slack
    at_lower = values <= lower_all + slack
    tiny = CHECK_TOLERANCE * size[:, None]
    signs = (equation | ((lam <= tiny) | at_upper) & ((lam >= -tiny) | at_lower)).all(axis=1)
    return np.isfinite(values).all(axis=1) & inside & still & signs


def _frame_loop(weights, rows, lower_all, upper_all, sense, frames, tolerance,
                x, multipliers, status) -> None:
    """DAQP frame by frame over ``frames``, each from the previous one's active set; fills
    x, multipliers and status in place."""
    linear = np.zeros(rows.shape[2])
    start = sense
    for k in frames:
        args = (np.diag(weights[k]), linear, rows[k], upper_all[k], lower_all[k])
        solution, _, flag, info = daqp.solve(*args, start.copy(), primal_tol=tolerance)
        if flag not in SOLVED and start is not sense:
            solution, _, flag, info = daqp.solve(*args, sense.copy(), primal_tol=tolerance)
        status[k] = flag
        start = sense
        if flag in SOLVED:
            x[k] = solution
            multipliers[k] = info["lam"]
            lam = info["lam"]
            active = np.where(lam > 0, ACTIVE, np.where(lam < 0, ACTIVE | LOWER, INEQUALITY))
            start = np.where(sense == EQUALITY, sense, active | (sense & SOFT)).astype(np.int32)
