"""Why a frame has no solution, and the smallest EMG tolerance ε that gives every frame one.

Both are small linear programmes per frame (SciPy's HiGHS):

- ``explain_infeasible``: the generalized forces closest to b that the bounds allow
  (minimise Σ |A x − b| over lower <= x <= upper); the shortfall per coordinate and the muscles
  that bind in its direction name the cause ("r_elbow_flex_moment short by 12 N·m: BIClong,
  BRA at their upper bound").
- ``minimal_epsilon``: per frame the least ε >= 0 with A x = b, the EMG muscles' forces within
  (1 ± ε) F^EMG (and >= 0) and the others within their bounds.
"""

from __future__ import annotations

import numpy as np

from .problem import LoadSharingProblem

EPSILON_LIMIT = 10.0
SHORTFALL = 1e-6           # N·m (or N) below which an equation counts as met
FEASIBLE_WITHOUT_OTHERS = "the equations and bounds alone can be met (other constraints bind)"


def explain_infeasible(problem: LoadSharingProblem, frame: int, lower, upper) -> str:
    """A sentence naming what cannot be met at ``frame`` within ``lower``..``upper`` (n,)."""
    from scipy.optimize import linprog  # on first use: importing scipy costs ~0.5 s
    A, b = problem.A[frame], problem.b[frame]
    C, n = A.shape
    cost = np.r_[np.zeros(n), np.ones(2 * C)]
    equations = np.hstack([A, np.eye(C), -np.eye(C)])
    bounds = list(zip(lower, upper, strict=True)) + [(0, None)] * (2 * C)
    lp = linprog(cost, A_eq=equations, b_eq=b, bounds=bounds, method="highs")
    if lp.status != 0:
        return f"the bounds themselves are inconsistent ({lp.message})"
    x, shortfall = lp.x[:n], lp.x[n:n + C] - lp.x[n + C:]
    parts = []
    for c in np.flatnonzero(np.abs(shortfall) > SHORTFALL):
        helps = A[c] * np.sign(shortfall[c])
        at_upper = [problem.names[i] for i in range(n) if helps[i] > 0 and x[i] >= upper[i] - 1e-9]
        at_lower = [problem.names[i] for i in range(n) if helps[i] < 0 and x[i] <= lower[i] + 1e-9]
        binding = "; ".join(text for text in (
            f"{', '.join(at_upper)} at upper bound" if at_upper else "",
            f"{', '.join(at_lower)} at lower bound" if at_lower else "") if text)
        unit = "N·m" if problem.labels[c].endswith("_moment") else "N"
        direction = "positive" if shortfall[c] > 0 else "negative"
        parts.append(f"{problem.labels[c]} falls {abs(shortfall[c]):.4g} {unit} short in the "
                     f"{direction} direction ({binding or 'no muscle acts there'})")
    return "model too weak: " + "; ".join(parts) if parts else FEASIBLE_WITHOUT_OTHERS


def minimal_epsilon(problem: LoadSharingProblem, emg_force: np.ndarray, emg_columns: list[int]
                    ) -> tuple[np.ndarray, list[int]]:
    """(ε per frame (NaN where no ε <= EPSILON_LIMIT works), frames where none does).
    ``emg_force`` (N, K) F^EMG in N for the unknowns ``emg_columns``."""
    from scipy.optimize import linprog  # on first use: importing scipy costs ~0.5 s
    A, b = problem.A, problem.b
    N, C, n = A.shape
    epsilon = np.full(N, np.nan)
    for k in range(N):
        rows, rhs = [], []
        bounds = list(zip(problem.lower[k], problem.upper[k], strict=True)) + [(0, EPSILON_LIMIT)]
        for j, column in enumerate(emg_columns):
            s, p, F = problem.scale[k, column], problem.passive[k, column], emg_force[k, j]
            row = np.zeros(n + 1)
            row[column], row[n] = s, -F            # s x + p <= (1 + ε) F
            rows.append(row.copy())
            rhs.append(F - p)
            row[column], row[n] = -s, -F           # s x + p >= (1 - ε) F
            rows.append(row)
            rhs.append(p - F)
            bounds[column] = (-p / s if s > 0 else 0.0, None)       # f >= 0
        cost = np.r_[np.zeros(n), 1.0]
        lp = linprog(cost, A_ub=np.array(rows), b_ub=rhs, A_eq=np.hstack([A[k], np.zeros((C, 1))]),
                     b_eq=b[k], bounds=bounds, method="highs")
        if lp.status == 0:
            epsilon[k] = lp.x[n]
    return epsilon, [int(k) for k in np.flatnonzero(np.isnan(epsilon))]
