"""Direct collocation of an :class:`OptimalControlProblem` on N intervals of equal length
h = t_f / N, solved by IPOPT (MUMPS) with exact first derivatives and a limited-memory Hessian
(as Moco's default).

- trapezoidal: x_{k+1} − x_k = h/2 (f_k + f_{k+1});
- Hermite–Simpson (compressed): x_m = (x_k + x_{k+1})/2 + h/8 (f_k − f_{k+1}), x_{k+1} − x_k =
  h/6 (f_k + 4 f_m + f_{k+1}), with the midpoint controls the mean of the interval's end
  controls (as Moco constrains them), so controls are linear in time within an interval.

The decision vector and the constraints (defects, rest accelerations, fibre force balances,
each with an assembled sparse Jacobian) are :mod:`constraints`'. Bounds, boundary values (fixed
variables) and the final time's range are bounds on z, so IPOPT meets them exactly; path
constraints are bounded rows of g at every node. Integrals (effort, tracking) use the scheme's
quadrature.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from ..errors import InputError
from ..motion.muscle_ode import compliant_muscles
from .constraints import Layout, defect_constraints, point_jacobian, pointwise, rest_accelerations
from .problem import OptimalControlProblem
from .solution import Solution, guess_from, linear_guess

IPOPT = {"ipopt.hessian_approximation": "limited-memory", "ipopt.max_iter": 3000,
         "ipopt.tol": 1e-8, "ipopt.constr_viol_tol": 1e-8, "ipopt.print_level": 0,
         "print_time": False, "ipopt.sb": "yes"}


def solve(problem: OptimalControlProblem, guess: Solution | None = None,
          options: dict | None = None) -> Solution:
    """Transcribe and solve ``problem`` from ``guess`` (default: states linear between the
    given initial and final values, excitations 0.1, t_f mid-range)."""
    problem.check()
    system = problem.system
    layout = Layout(system.rhs.nnz_in(0), system.rhs.nnz_in(1), problem.nodes,
                     isinstance(problem.final_time, tuple))
    guess = guess_from(problem, guess) if guess is not None else linear_guess(problem)
    lower, upper = problem.state_bounds()
    scale = _scales(lower, upper, guess.x)
    began = time.perf_counter()
    nlp, lbg, ubg = _transcribe(problem, layout, scale)
    solver = ca.nlpsol("collocation", "ipopt", nlp, {**IPOPT, **(options or {})})
    lbz, ubz = _variable_bounds(problem, layout, lower, upper, scale)
    z0 = np.clip(layout.join(guess.x / scale[:, None], guess.u, guess.final_time), lbz, ubz)
    result = solver(x0=z0, lbx=lbz, ubx=ubz, lbg=lbg, ubg=ubg)
    elapsed = time.perf_counter() - began
    stats = solver.stats()
    Xs, U, T = layout.split(result["x"])
    x, u = scale[:, None] * np.array(Xs), np.array(U)
    t_f = float(T) if layout.free_time else float(problem.final_time)
    ok = bool(stats.get("success", False))
    report = "" if ok else _violations(problem, np.array(result["g"]).ravel(), layout, t_f)
    return Solution.from_values(problem, x, u, t_f, float(result["f"]), stats, ok, elapsed,
                                report)


def _transcribe(problem, layout, scale) -> tuple[dict, np.ndarray, np.ndarray]:
    """(IPOPT's problem: z, the objective and the constraints g; lower and upper bounds on g):
    the defects, rest accelerations and fibre force balances are equalities, then each path
    constraint's rows at every node."""
    point = point_jacobian(problem.model)
    z = ca.MX.sym("z", layout.size)
    Xs, U, T = layout.split(z)
    T = T if layout.free_time else float(problem.final_time)
    X = ca.mtimes(ca.DM(np.diag(scale)), Xs)
    rhs = problem.system.rhs
    defects = defect_constraints(rhs, point, problem.scheme == "hermite-simpson", scale,
                                  layout, float(np.mean(problem.final_time)))
    constraints = [defects(z)]
    if problem.rest_acceleration:
        constraints.append(rest_accelerations(problem, rhs, point, scale, layout)(z))
    if compliant_muscles(problem.model):
        constraints.append(pointwise(problem.system.residual, scale, layout, "balance")(z))
    equalities = sum(c.numel() for c in constraints)
    lower, upper = [np.zeros(equalities)], [np.zeros(equalities)]
    for path in problem.path_constraints:
        constraints.append(pointwise(path.function, scale, layout, f"path_{len(lower)}")(z))
        rows = len(path.labels) * (layout.nodes + 1)
        lower.append(np.full(rows, path.lower))
        upper.append(np.full(rows, path.upper))
    nlp = {"x": z, "f": _objective(problem, X, U, T), "g": ca.vertcat(*constraints)}
    return nlp, np.concatenate(lower), np.concatenate(upper)


def _scales(lower, upper, guess_x) -> np.ndarray:
    """Per state: the larger of its finite bound magnitudes and its guess, at least 1e-3."""
    bound = np.where(np.isfinite(lower), np.abs(lower), 0.0)
    bound = np.maximum(bound, np.where(np.isfinite(upper), np.abs(upper), 0.0))
    return np.maximum(np.maximum(bound, np.abs(guess_x).max(axis=1)), 1e-3)


def _variable_bounds(problem, layout, lower, upper, scale):
    """Bounds on z: state bounds (scaled) with the boundary values fixed, control bounds, the
    final time's range."""
    names, N = problem.state_names, problem.nodes
    lx = np.repeat((lower / scale)[:, None], N + 1, axis=1)
    ux = np.repeat((upper / scale)[:, None], N + 1, axis=1)
    for column, values in ((0, problem.initial), (-1, problem.final)):
        for name, value in values.items():
            i = names.index(name)
            lx[i, column] = ux[i, column] = value / scale[i]
    lu, uu = (np.repeat(b[:, None], N + 1, axis=1) for b in problem.control_bounds())
    t = problem.final_time if layout.free_time else (None, None)
    return layout.join(lx, lu, t[0]), layout.join(ux, uu, t[1])


def _objective(problem, X, U, T):
    N, hs = problem.nodes, problem.scheme == "hermite-simpson"
    h = T / N
    Um = 0.5 * (U[:, :-1] + U[:, 1:])

    def integral(values_at_nodes, values_at_midpoints):
        ends = ca.sum2(values_at_nodes[:, :-1] + values_at_nodes[:, 1:])
        return h / 6 * (ends + 4 * ca.sum2(values_at_midpoints)) if hs else h / 2 * ends

    total = problem.time_weight * T
    if problem.effort_weight:
        m = len(problem.model.muscles)            # excitations only
        total += problem.effort_weight * integral(ca.sum1(U[:m, :] ** 2), ca.sum1(Um[:m, :] ** 2))
    tau = np.linspace(0, 1, N + 1)
    tau_m = (tau[:-1] + tau[1:]) / 2
    for name, (times, values, weight) in problem.tracking.items():
        row = _variable_row(problem, name, X, U)
        error = (row - ca.DM(_reference(times, values, tau)).T) ** 2
        middle = (0.5 * (row[:, :-1] + row[:, 1:]) - ca.DM(_reference(times, values, tau_m)).T) ** 2
        total += weight * integral(error, middle)
    return total


def _variable_row(problem, name, X, U):
    """The trajectory (1, N + 1) of a state or a control (excitation) by name."""
    if name in problem.state_names:
        return X[problem.state_names.index(name), :]
    return U[problem.control_names.index(name), :]


def _reference(times, values, tau):
    """A tracked reference at normalised times ``tau`` (its own time span stretched onto
    [0, 1], so onto [0, t_f])."""
    times = np.asarray(times, float)
    return np.interp(times[0] + tau * (times[-1] - times[0]), times, np.asarray(values, float))


def _violations(problem, g, layout, t_f) -> str:
    """Where the failed iterate breaks the dynamics (worst defect: interval, state) or the rest
    accelerations (bounds and boundary values are bounds on z, which IPOPT keeps)."""
    names, N = problem.state_names, problem.nodes
    defects = g[:layout.n_x * N].reshape(N, layout.n_x)
    k, i = np.unravel_index(np.argmax(np.abs(defects)), defects.shape)
    parts = [f"largest dynamics defect {abs(defects[k, i]):.3g} (scaled) in {names[i]} on "
             f"interval {k} (t = {k * t_f / N:.4g} to {(k + 1) * t_f / N:.4g} s)"]
    n = len([c for c in names if c.endswith("_u")])
    rest = g[layout.n_x * N:layout.n_x * N + (2 * n if problem.rest_acceleration else 0)]
    if rest.size and np.abs(rest).max() > 1e-6:
        parts.append(f"acceleration at rest off by {np.abs(rest).max():.3g} rad/s²")
    start = layout.n_x * N + rest.size
    balance = g[start:start + (N + 1) * len(compliant_muscles(problem.model))]
    if balance.size and np.abs(balance).max() > 1e-6:
        node, k = np.unravel_index(np.argmax(np.abs(balance)), (N + 1, balance.size // (N + 1)))
        muscle = problem.model.muscles[compliant_muscles(problem.model)[k]].name
        parts.append(f"fibre force balance of {muscle} off by {np.abs(balance).max():.3g} F_o "
                     f"at node {node}")
    start += balance.size
    for path in problem.path_constraints:
        values = g[start:start + (N + 1) * len(path.labels)].reshape(N + 1, len(path.labels))
        start += values.size
        excess = np.maximum(values - path.upper, path.lower - values)
        node, row = np.unravel_index(np.argmax(excess), excess.shape)
        if excess[node, row] > 1e-6:
            parts.append(f"{path.name} ({path.labels[row]}) violated by "
                         f"{excess[node, row]:.3g} at node {node} (t = {node * t_f / N:.4g} s)")
    return "; ".join(parts)


def require_success(solution: Solution) -> Solution:
    """``solution``, or an InputError with IPOPT's status, where it fails and a suggestion."""
    if solution.success:
        return solution
    raise InputError(f"IPOPT: {solution.status} after {solution.iterations} iterations "
                     f"({solution.violations}). Try more nodes, a guess from a coarser solve "
                     "(solve(problem, guess=coarse)), or wider bounds on the final time.")
