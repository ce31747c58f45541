"""Direct collocation of an :class:`OptimalControlProblem` on N intervals of equal length
h = t_f / N, solved by IPOPT (MUMPS) with exact first derivatives and a limited-memory Hessian
(as Moco's default).

- trapezoidal: x_{k+1} − x_k = h/2 (f_k + f_{k+1});
- Hermite–Simpson (compressed): x_m = (x_k + x_{k+1})/2 + h/8 (f_k − f_{k+1}), x_{k+1} − x_k =
  h/6 (f_k + 4 f_m + f_{k+1}), with the midpoint controls the mean of the interval's end
  controls (as Moco constrains them), so controls are linear in time within an interval.

Decision vector z = (states scaled by their bounds, node by node; excitations, node by node;
t_f if free). Bounds, boundary values (fixed variables) and the final time's range are bounds on
z, so IPOPT meets them exactly. The defect Jacobian is assembled from one interval's symbolic
Jacobian evaluated on every interval (``Function.map``): building it costs one interval's
differentiation, and it is as sparse as the transcription. Integrals (effort, tracking) use the
scheme's quadrature.
"""

from __future__ import annotations

import functools
import os
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import InputError
from ..motion.forward import _compliant, _system
from .problem import OptimalControlProblem
from .solution import Solution, guess_from, linear_guess

IPOPT = {"ipopt.hessian_approximation": "limited-memory", "ipopt.max_iter": 3000,
         "ipopt.tol": 1e-8, "ipopt.constr_viol_tol": 1e-8, "ipopt.print_level": 0,
         "print_time": False, "ipopt.sb": "yes"}


@dataclass(frozen=True)
class _Layout:
    """Where the states (scaled), excitations and final time sit in z."""

    n_x: int
    n_u: int
    nodes: int                 # N intervals, N + 1 nodes
    free_time: bool

    @property
    def size(self) -> int:
        return (self.n_x + self.n_u) * (self.nodes + 1) + int(self.free_time)

    def split(self, z):
        """(scaled states (n_x, N + 1), excitations (n_u, N + 1), t_f or None)."""
        n_X = self.n_x * (self.nodes + 1)
        n_U = self.n_u * (self.nodes + 1)
        X = ca.reshape(z[:n_X], self.n_x, self.nodes + 1)
        U = ca.reshape(z[n_X:n_X + n_U], self.n_u, self.nodes + 1)
        return X, U, (z[-1] if self.free_time else None)

    def join(self, X, U, T=None) -> np.ndarray:
        parts = [np.ravel(X, order="F"), np.ravel(U, order="F")]
        return np.concatenate(parts + ([np.atleast_1d(T)] if self.free_time else []))


def solve(problem: OptimalControlProblem, guess: Solution | None = None,
          options: dict | None = None) -> Solution:
    """Transcribe and solve ``problem`` from ``guess`` (default: states linear between the
    given initial and final values, excitations 0.1, t_f mid-range)."""
    problem.check()
    system = problem.system
    layout = _Layout(system.rhs.nnz_in(0), system.rhs.nnz_in(1), problem.nodes,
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
    """IPOPT's problem (z, the objective, the constraints: defects, rest accelerations, fibre
    force balances) and the constraints' lower and upper bounds."""
    point = _point_jacobian(problem.model)
    z = ca.MX.sym("z", layout.size)
    Xs, U, T = layout.split(z)
    T = T if layout.free_time else float(problem.final_time)
    X = ca.mtimes(ca.DM(np.diag(scale)), Xs)
    rhs = problem.system.rhs
    defects = _defect_constraints(rhs, point, problem.scheme == "hermite-simpson", scale,
                                  layout, float(np.mean(problem.final_time)))
    constraints, bounds = [defects(z)], [(0.0, 0.0, layout.n_x * layout.nodes)]
    if problem.rest_acceleration:
        rest = _rest_accelerations(problem, rhs, point, scale, layout)
        constraints.append(rest(z))
        bounds.append((0.0, 0.0, rest.nnz_out(0)))
    if _compliant(problem.model):
        balance = _pointwise(problem.system.residual, scale, layout, "balance")
        constraints.append(balance(z))
        bounds.append((0.0, 0.0, balance.nnz_out(0)))
    lbg = np.concatenate([np.full(n, lo) for lo, _, n in bounds])
    ubg = np.concatenate([np.full(n, hi) for _, hi, n in bounds])
    return {"x": z, "f": _objective(problem, X, U, T), "g": ca.vertcat(*constraints)}, lbg, ubg


def _defect_constraints(rhs, point, hermite_simpson, scale, layout, final_time) -> ca.Function:
    """z → all defects (n_x·N,), interval by interval, in the states' scaled units, with a
    custom Jacobian assembled from the right-hand side's Jacobians at the nodes (and the
    midpoints): each point's Jacobian is computed once and the interval blocks follow by the
    chain rule, which is far cheaper than differentiating each interval's defect whole."""
    N = layout.nodes
    z = ca.MX.sym("z", layout.size)
    Xs, U, T = layout.split(z)
    T = T if layout.free_time else ca.MX(final_time)
    X = ca.mtimes(ca.DM(np.diag(scale)), Xs)
    unscale = ca.DM(np.diag(1.0 / scale))
    h = T / N
    f = _parallel(rhs, N + 1)(X, U)
    if hermite_simpson:
        Xm, Um = _midpoints(X, U, f, h)
        defects = X[:, 1:] - X[:, :-1] - h / 6 * (f[:, :-1] + 4 * _parallel(rhs, N)(Xm, Um) + f[:, 1:])
    else:
        defects = X[:, 1:] - X[:, :-1] - h / 2 * (f[:, :-1] + f[:, 1:])
    g = ca.vec(ca.mtimes(unscale, defects))
    f, A, B = _parallel(point, N + 1)(X, U)
    n_x, n_u = layout.n_x, layout.n_u
    args = [A[:, :-n_x], B[:, :-n_u], f[:, :-1], A[:, n_x:], B[:, n_u:], f[:, 1:]]
    if hermite_simpson:
        Xm, Um = _midpoints(X, U, f, h)
        fm, Am, Bm = _parallel(point, N)(Xm, Um)
        args += [Am, Bm, fm]
    blocks = _interval_blocks(rhs, point, hermite_simpson, scale, N).map(N)
    J_xk, J_xn, J_uk, J_un, J_T = blocks(*args, ca.repmat(T, 1, N))
    columns = [_two_diagonals(J_xk, J_xn, n_x), _two_diagonals(J_uk, J_un, n_u)]
    if layout.free_time:
        columns.append(ca.vec(J_T))
    jacobian = ca.Function("jac_defects", [z, ca.MX.sym("g", g.sparsity())],
                           [ca.horzcat(*columns)])
    return ca.Function("defects", [z], [g], {"custom_jacobian": jacobian, "jac_penalty": 0})


def _parallel(function: ca.Function, count: int) -> ca.Function:
    """``function`` evaluated at ``count`` points, on as many threads as there are cores."""
    threads = min(os.cpu_count() or 1, count)
    return function.map(count, "thread", threads) if threads > 1 else function.map(count)


def _midpoints(X, U, f, h):
    """Hermite–Simpson's midpoint states and controls of every interval."""
    Xm = 0.5 * (X[:, :-1] + X[:, 1:]) + h / 8 * (f[:, :-1] - f[:, 1:])
    return Xm, 0.5 * (U[:, :-1] + U[:, 1:])


@functools.lru_cache(maxsize=8)
def _point_jacobian(model) -> ca.Function:
    """(x, u) → (f, A = ∂f/∂x, B = ∂f/∂u), sparse, for ``model``'s dynamics."""
    rhs = _system(model, implicit=True).rhs
    x, u = ca.SX.sym("x", rhs.nnz_in(0)), ca.SX.sym("u", rhs.nnz_in(1))
    f = rhs(x, u)
    return ca.Function("point_jacobian", [x, u], [f, ca.jacobian(f, x), ca.jacobian(f, u)])


def _interval_blocks(rhs, point, hermite_simpson, scale, N) -> ca.Function:
    """One interval's defect Jacobian blocks (scaled x_k, scaled x_{k+1}, u_k, u_{k+1}, t_f)
    from f, A, B at its ends (and midpoint), by the chain rule through the midpoint state."""
    n_x = rhs.nnz_in(0)

    def at(tag):
        return [ca.SX.sym(f"f{tag}", n_x), ca.SX.sym(f"A{tag}", point.sparsity_out(1)),
                ca.SX.sym(f"B{tag}", point.sparsity_out(2))]

    (fk, Ak, Bk), (fn, An, Bn), T = at("k"), at("n"), ca.SX.sym("T")
    h, eye = T / N, ca.SX.eye(n_x)
    if hermite_simpson:
        fm, Am, Bm = at("m")
        d_xk = -eye - h / 6 * (Ak + 4 * ca.mtimes(Am, eye / 2 + h / 8 * Ak))
        d_xn = eye - h / 6 * (An + 4 * ca.mtimes(Am, eye / 2 - h / 8 * An))
        d_uk = -h / 6 * (Bk + 4 * (ca.mtimes(Am, h / 8 * Bk) + Bm / 2))
        d_un = -h / 6 * (Bn + 4 * (ca.mtimes(Am, -h / 8 * Bn) + Bm / 2))
        d_T = -(fk + 4 * fm + fn) / (6 * N) - h / 6 * 4 * ca.mtimes(Am, fk - fn) / (8 * N)
        inputs = [Ak, Bk, fk, An, Bn, fn, Am, Bm, fm, T]
    else:
        d_xk, d_xn = -eye - h / 2 * Ak, eye - h / 2 * An
        d_uk, d_un = -h / 2 * Bk, -h / 2 * Bn
        d_T = -(fk + fn) / (2 * N)
        inputs = [Ak, Bk, fk, An, Bn, fn, T]
    rows, columns = ca.DM(np.diag(1.0 / scale)), ca.DM(np.diag(scale))
    blocks = [ca.mtimes([rows, d_xk, columns]), ca.mtimes([rows, d_xn, columns]),
              ca.mtimes(rows, d_uk), ca.mtimes(rows, d_un), ca.mtimes(rows, d_T)]
    return ca.Function("interval_blocks", inputs, blocks)


def _two_diagonals(first, second, width):
    """Blocks (n_x, width·N) of d defect_k / d v_k and d defect_k / d v_{k+1} placed as the
    (N·n_x, (N + 1)·width) Jacobian with respect to v on all nodes."""
    rows = first.size1() * (first.size2() // width)
    on = ca.diagcat(*ca.horzsplit(first, width))
    above = ca.diagcat(*ca.horzsplit(second, width))
    return ca.horzcat(on, ca.MX(rows, width)) + ca.horzcat(ca.MX(rows, width), above)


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


def _rest_accelerations(problem, rhs, point, scale, layout) -> ca.Function:
    """z → q̈ at the first and last nodes (rest), with a custom Jacobian from the point
    Jacobians there."""
    n = len([c for c in problem.state_names if c.endswith("_u")])
    N = layout.nodes
    z = ca.MX.sym("z", layout.size)
    Xs, U, _ = layout.split(z)
    X = ca.mtimes(ca.DM(np.diag(scale)), Xs)
    values, rows = [], []
    for node in (0, N):
        values.append(rhs(X[:, node], U[:, node])[n:2 * n])
        _, A, B = point(X[:, node], U[:, node])
        columns = [_place(ca.mtimes(A[n:2 * n, :], ca.DM(np.diag(scale))), node, N + 1),
                   _place(B[n:2 * n, :], node, N + 1)]
        rows.append(ca.horzcat(*columns, ca.MX(n, int(layout.free_time))))
    g = ca.vertcat(*values)
    jacobian = ca.Function("jac_rest", [z, ca.MX.sym("g", g.sparsity())], [ca.vertcat(*rows)])
    return ca.Function("rest", [z], [g], {"custom_jacobian": jacobian, "jac_penalty": 0})


def _pointwise(function: ca.Function, scale, layout, name: str) -> ca.Function:
    """z → ``function`` (x, u) at every node ((rows·(N + 1),), node by node), with a
    block-diagonal custom Jacobian."""
    N = layout.nodes
    x, u = ca.SX.sym("x", layout.n_x), ca.SX.sym("u", layout.n_u)
    r = function(ca.DM(scale) * x, u)
    point = ca.Function(f"{name}_jacobian", [x, u], [ca.jacobian(r, x), ca.jacobian(r, u)])
    z = ca.MX.sym("z", layout.size)
    Xs, U, _ = layout.split(z)
    g = ca.vec(_parallel(ca.Function(name, [x, u], [r]), N + 1)(Xs, U))
    J_x, J_u = _parallel(point, N + 1)(Xs, U)
    columns = [ca.diagcat(*ca.horzsplit(J_x, layout.n_x)),
               ca.diagcat(*ca.horzsplit(J_u, layout.n_u))]
    columns += [ca.MX(g.numel(), 1)] if layout.free_time else []
    jacobian = ca.Function(f"jac_{name}", [z, ca.MX.sym("g", g.sparsity())],
                           [ca.horzcat(*columns)])
    return ca.Function(name, [z], [g], {"custom_jacobian": jacobian, "jac_penalty": 0})


def _place(block, node, count):
    """``block`` (rows, width) in the columns of ``node`` among ``count`` nodes."""
    rows, width = block.size1(), block.size2()
    return ca.horzcat(ca.MX(rows, width * node), block, ca.MX(rows, width * (count - 1 - node)))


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
    balance = g[layout.n_x * N + rest.size:]
    if balance.size and np.abs(balance).max() > 1e-6:
        node, k = np.unravel_index(np.argmax(np.abs(balance)), (N + 1, balance.size // (N + 1)))
        muscle = problem.control_names[len(problem.model.muscles) + k].split(".")[0]
        parts.append(f"fibre force balance of {muscle} off by {np.abs(balance).max():.3g} F_o "
                     f"at node {node}")
    return "; ".join(parts)


def require_success(solution: Solution) -> Solution:
    """``solution``, or an InputError with IPOPT's status, where it fails and a suggestion."""
    if solution.success:
        return solution
    raise InputError(f"IPOPT: {solution.status} after {solution.iterations} iterations "
                     f"({solution.violations}). Try more nodes, a guess from a coarser solve "
                     "(solve(problem, guess=coarse)), or wider bounds on the final time.")
