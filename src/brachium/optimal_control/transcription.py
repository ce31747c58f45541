"""Direct collocation of an :class:`OptimalControlProblem` on N intervals of equal length
h = t_f / N, solved by IPOPT (MUMPS) with CasADi's exact first derivatives and a limited-memory
Hessian (as Moco's default).

- trapezoidal: x_{k+1} − x_k = h/2 (f_k + f_{k+1});
- Hermite–Simpson (compressed): x_m = (x_k + x_{k+1})/2 + h/8 (f_k − f_{k+1}), x_{k+1} − x_k =
  h/6 (f_k + 4 f_m + f_{k+1}), with the midpoint controls the mean of the interval's end
  controls (as Moco constrains them), so controls are linear in time within an interval.

Integrals (effort, tracking) use the same quadrature. Variables are scaled by their bounds (or
the guess) so IPOPT sees values of order one.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from ..errors import InputError
from ..motion.forward import _system
from .problem import OptimalControlProblem
from .solution import Solution, guess_from, linear_guess

IPOPT = {"expand": True, "ipopt.hessian_approximation": "limited-memory", "ipopt.max_iter": 3000,
         "ipopt.tol": 1e-8, "ipopt.constr_viol_tol": 1e-8, "ipopt.print_level": 0,
         "print_time": False, "ipopt.sb": "yes"}


def solve(problem: OptimalControlProblem, guess: Solution | None = None,
          options: dict | None = None) -> Solution:
    """Transcribe and solve ``problem`` from ``guess`` (default: states linear between the
    given initial and final values, excitations 0.1, t_f mid-range)."""
    problem.check()
    system = _system(problem.model)
    n_x, n_u, N = system.rhs.nnz_in(0), system.rhs.nnz_in(1), problem.nodes
    hs = problem.scheme == "hermite-simpson"
    guess = guess_from(problem, guess) if guess is not None else linear_guess(problem)
    opti = ca.Opti()
    lower, upper = problem.state_bounds()
    scale = _scales(lower, upper, guess.x)
    X_scaled = opti.variable(n_x, N + 1)
    X = ca.mtimes(ca.DM(np.diag(scale)), X_scaled)
    U = opti.variable(n_u, N + 1)
    Um = 0.5 * (U[:, :-1] + U[:, 1:]) if hs else None
    free_time = isinstance(problem.final_time, tuple)
    T = opti.variable() if free_time else problem.final_time
    h = T / N
    defects = _defects(system.rhs, hs).map(N)
    args = [X[:, :-1], X[:, 1:], U[:, :-1], U[:, 1:]] + ([Um] if hs else [])
    opti.subject_to(defects(*args, ca.repmat(h, 1, N)) == 0)
    _bounds(opti, problem, X, U, Um, lower, upper)
    if free_time:
        opti.subject_to(opti.bounded(problem.final_time[0], T, problem.final_time[1]))
    objective = _objective(problem, X, U, Um, T, h, hs)
    opti.minimize(objective)
    _initial_values(opti, problem, guess, X_scaled, U, T, scale)
    opti.solver("ipopt", {**IPOPT, **(options or {})})
    began = time.perf_counter()
    try:
        raw = opti.solve()
        stats, ok = raw.stats(), True
    except RuntimeError:
        raw, stats, ok = opti.debug, opti.stats(), False
    elapsed = time.perf_counter() - began
    return Solution.from_raw(problem, raw, X, U, T, objective, stats, ok, elapsed,
                             _violations(problem, raw, X, U, lower, upper) if not ok else "")


def _defects(rhs: ca.Function, hermite_simpson: bool) -> ca.Function:
    """One interval's collocation defects as one SX function (its Jacobian is then built once,
    symbolically, for the map over intervals)."""
    n_x, n_u = rhs.nnz_in(0), rhs.nnz_in(1)
    xk, xn, uk, un, h = (ca.SX.sym(s, n) for s, n in (("xk", n_x), ("xn", n_x), ("uk", n_u),
                                                      ("un", n_u), ("h", 1)))
    fk, fn = rhs(xk, uk), rhs(xn, un)
    if hermite_simpson:
        um = ca.SX.sym("um", n_u)
        xm = 0.5 * (xk + xn) + h / 8 * (fk - fn)
        inputs, defect = [xk, xn, uk, un, um, h], xn - xk - h / 6 * (fk + 4 * rhs(xm, um) + fn)
    else:
        inputs, defect = [xk, xn, uk, un, h], xn - xk - h / 2 * (fk + fn)
    name = "hermite_simpson" if hermite_simpson else "trapezoidal"
    return ca.Function(name, inputs, [defect], {"cse": True})


def _scales(lower, upper, guess_x) -> np.ndarray:
    """Per state: the larger of its finite bound magnitudes and its guess, at least 1e-3."""
    bound = np.where(np.isfinite(lower), np.abs(lower), 0.0)
    bound = np.maximum(bound, np.where(np.isfinite(upper), np.abs(upper), 0.0))
    return np.maximum(np.maximum(bound, np.abs(guess_x).max(axis=1)), 1e-3)


def _bounds(opti, problem, X, U, Um, lower, upper):
    names = problem.state_names
    for i in range(len(names)):
        if np.isfinite(lower[i]):
            opti.subject_to(X[i, :] >= lower[i])
        if np.isfinite(upper[i]):
            opti.subject_to(X[i, :] <= upper[i])
    opti.subject_to(opti.bounded(0, ca.vec(U), 1))
    for column, values in ((0, problem.initial), (-1, problem.final)):
        for name, value in values.items():
            opti.subject_to(X[names.index(name), column] == value)
    if problem.rest_acceleration:
        system = _system(problem.model)
        n = len([c for c in names if c.endswith("_u")])
        for column in (0, -1):
            opti.subject_to(system.rhs(X[:, column], U[:, column])[n:2 * n] == 0)


def _objective(problem, X, U, Um, T, h, hs):
    def integral(values_at_nodes, values_at_midpoints=None):
        if hs:
            return h / 6 * (ca.sum2(values_at_nodes[:, :-1] + values_at_nodes[:, 1:])
                            + 4 * ca.sum2(values_at_midpoints))
        return h / 2 * ca.sum2(values_at_nodes[:, :-1] + values_at_nodes[:, 1:])

    total = problem.time_weight * T
    if problem.effort_weight:
        total += problem.effort_weight * integral(ca.sum1(U ** 2), ca.sum1(Um ** 2) if hs else None)
    names = problem.state_names
    N = problem.nodes
    for name, (times, values, weight) in problem.tracking.items():
        tau = np.linspace(0, 1, N + 1)
        ref = ca.interpolant(f"ref_{name}", "linear", [np.asarray(times) / times[-1]],
                             np.asarray(values, float))
        error = (X[names.index(name), :] - ca.horzcat(*[ref(t) for t in tau])) ** 2
        mid = None
        if hs:
            tau_m = (tau[:-1] + tau[1:]) / 2
            mid_x = 0.5 * (X[names.index(name), :-1] + X[names.index(name), 1:])
            mid = (mid_x - ca.horzcat(*[ref(t) for t in tau_m])) ** 2
        total += weight * integral(error, mid)
    return total


def _initial_values(opti, problem, guess, X_scaled, U, T, scale):
    opti.set_initial(X_scaled, guess.x / scale[:, None])
    opti.set_initial(U, guess.u)
    if isinstance(problem.final_time, tuple):
        opti.set_initial(T, guess.final_time)


def _violations(problem, raw, X, U, lower, upper) -> str:
    """Where the failed iterate breaks the bounds or the boundary values (for the report)."""
    x = np.array(raw.value(X))
    names = problem.state_names
    worst = []
    for i, name in enumerate(names):
        over = max(np.max(x[i] - upper[i], initial=0), np.max(lower[i] - x[i], initial=0))
        if np.isfinite(over) and over > 1e-6:
            worst.append(f"{name} outside its bounds by {over:.3g}")
    for column, values, what in ((0, problem.initial, "initial"), (-1, problem.final, "final")):
        for name, value in values.items():
            gap = abs(x[names.index(name), column] - value)
            if gap > 1e-6:
                worst.append(f"{what} {name} off by {gap:.3g}")
    return "; ".join(worst) or "bounds and boundary values met; the dynamics defects are not"


def require_success(solution: Solution) -> Solution:
    """``solution``, or an InputError with IPOPT's status, where it fails and a suggestion."""
    if solution.success:
        return solution
    raise InputError(f"IPOPT: {solution.status} after {solution.iterations} iterations "
                     f"({solution.violations}). Try more nodes, a guess from a coarser solve "
                     "(solve(problem, guess=coarse)), or wider bounds on the final time.")
