"""One small dense QP per frame, solved by DAQP (a dual active-set solver for dense problems):

    minimise ½ Σ w_i x_i²  subject to  A x = b,  G x <= h,  lower <= x <= upper

Chosen by ``bench/qp_solvers.py``: on arm26's 121 frames this loop takes about 12 µs a frame
(25 µs with the 40-plane stability cone); through ``qpsolvers``, DAQP takes 18, quadprog 37,
ProxQP 93 (and fails with the cone), Clarabel 860 and OSQP 1,200 µs, the last two less exact.
Each frame starts from the previous frame's active set (warm start). Frames that DAQP cannot
solve keep NaN and their status; ``diagnosis.py`` says why.
"""

from __future__ import annotations

from dataclasses import dataclass

import daqp
import numpy as np

EQUALITY, INEQUALITY, ACTIVE, LOWER, SOFT = 5, 0, 1, 2, 8   # DAQP's constraint flags
SOLVED = (1, 2)                      # DAQP: optimal; optimal but a soft constraint is violated
STATUS = {-1: "infeasible", -2: "cycling", -3: "unbounded", -4: "iteration limit",
          -5: "non-convex", -6: "initial active set infeasible"}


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
                 tolerance: float = 1e-10) -> FrameSolutions:
    """Solve the problem of each frame: weights, lower, upper (N, n); A (N, C, n), b (N, C);
    optional G (N, m, n), h (N, m); ``soft``: G x <= h may be violated where it must be (DAQP's
    soft constraints: the violation is penalised). Bounds may be ±inf."""
    N, C, n = A.shape
    m = 0 if G is None else G.shape[1]
    rows = np.ascontiguousarray(A if G is None else np.concatenate([A, G], axis=1))
    sense = np.r_[np.zeros(n), np.full(C, EQUALITY),
                  np.full(m, SOFT if soft else INEQUALITY)].astype(np.int32)
    upper_all = np.hstack([upper, b] + ([] if G is None else [h]))
    lower_all = np.hstack([lower, b] + ([] if G is None else [np.full((N, m), -np.inf)]))
    x = np.full((N, n), np.nan)
    multipliers = np.zeros((N, n + C + m))
    status = np.zeros(N, int)
    linear = np.zeros(n)
    start = sense
    uniform = (weights == weights[0]).all()
    H = np.diag(weights[0]) if uniform else None
    for k in range(N):
        args = (H if uniform else np.diag(weights[k]), linear, rows[k], upper_all[k],
                lower_all[k])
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
    # DAQP's λ: ∇(½xᵀHx) + Σ λ_i a_i = 0, so d(cost)/d(rhs_i) = −λ_i.
    return FrameSolutions(x, -multipliers[:, :n], -multipliers[:, n:n + C],
                          -multipliers[:, n + C:], status)
