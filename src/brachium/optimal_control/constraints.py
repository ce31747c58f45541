"""The collocation NLP's variables and its constraints, each a CasADi function of the decision
vector z with a custom Jacobian assembled from the dynamics' sparse point Jacobians.

z = (states scaled by their bounds, node by node; controls, node by node; t_f if free). The
right-hand side's Jacobian is evaluated once at every node and midpoint (threads over points),
and each interval's defect blocks follow by the chain rule through the Hermite–Simpson midpoint
state, so building the constraints costs one differentiation of the dynamics whatever the node
count, and evaluating them one sparse Jacobian per point.
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..motion.muscle_ode import muscle_driven_ode


@dataclass(frozen=True)
class Layout:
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


def defect_constraints(rhs, point, hermite_simpson, scale, layout, final_time) -> ca.Function:
    """z → all defects (n_x·N,), interval by interval, in the states' scaled units, with a
    custom Jacobian assembled from the right-hand side's Jacobians at the nodes (and the
    midpoints): each point's Jacobian is computed once and the interval blocks follow by the
    chain rule, which is far cheaper than differentiating each interval's defect whole."""
    z = ca.MX.sym("z", layout.size)
    Xs, U, T = layout.split(z)
    T = T if layout.free_time else ca.MX(final_time)
    X = ca.mtimes(ca.DM(np.diag(scale)), Xs)
    h = T / layout.nodes
    f = _parallel(rhs, layout.nodes + 1)(X, U)
    if hermite_simpson:
        Xm, Um = _midpoints(X, U, f, h)
        fm = _parallel(rhs, layout.nodes)(Xm, Um)
        defects = X[:, 1:] - X[:, :-1] - h / 6 * (f[:, :-1] + 4 * fm + f[:, 1:])
    else:
        defects = X[:, 1:] - X[:, :-1] - h / 2 * (f[:, :-1] + f[:, 1:])
    g = ca.vec(ca.mtimes(ca.DM(np.diag(1.0 / scale)), defects))
    J = _defect_jacobian(point, hermite_simpson, scale, layout, X, U, T)
    jacobian = ca.Function("jac_defects", [z, ca.MX.sym("g", g.sparsity())], [J])
    return ca.Function("defects", [z], [g], {"custom_jacobian": jacobian, "jac_penalty": 0})


def _defect_jacobian(point, hermite_simpson, scale, layout, X, U, T):
    """d defects / dz from f, A, B at every node (and midpoint)."""
    N, n_x, n_u = layout.nodes, layout.n_x, layout.n_u
    f, A, B = _parallel(point, N + 1)(X, U)
    args = [A[:, :-n_x], B[:, :-n_u], f[:, :-1], A[:, n_x:], B[:, n_u:], f[:, 1:]]
    if hermite_simpson:
        Xm, Um = _midpoints(X, U, f, T / N)
        fm, Am, Bm = _parallel(point, N)(Xm, Um)
        args += [Am, Bm, fm]
    blocks = _interval_blocks(point, hermite_simpson, scale, N).map(N)
    J_xk, J_xn, J_uk, J_un, J_T = blocks(*args, ca.repmat(T, 1, N))
    columns = [_two_diagonals(J_xk, J_xn, n_x), _two_diagonals(J_uk, J_un, n_u)]
    return ca.horzcat(*columns, *([ca.vec(J_T)] if layout.free_time else []))


def _parallel(function: ca.Function, count: int) -> ca.Function:
    """``function`` evaluated at ``count`` points, on as many threads as there are cores."""
    threads = min(os.cpu_count() or 1, count)
    return function.map(count, "thread", threads) if threads > 1 else function.map(count)


def _midpoints(X, U, f, h):
    """Hermite–Simpson's midpoint states and controls of every interval."""
    Xm = 0.5 * (X[:, :-1] + X[:, 1:]) + h / 8 * (f[:, :-1] - f[:, 1:])
    return Xm, 0.5 * (U[:, :-1] + U[:, 1:])


@functools.lru_cache(maxsize=8)
def point_jacobian(model) -> ca.Function:
    """(x, u) → (f, A = ∂f/∂x, B = ∂f/∂u), sparse, for ``model``'s dynamics."""
    rhs = muscle_driven_ode(model, implicit=True).rhs
    x, u = ca.SX.sym("x", rhs.nnz_in(0)), ca.SX.sym("u", rhs.nnz_in(1))
    f = rhs(x, u)
    return ca.Function("point_jacobian", [x, u], [f, ca.jacobian(f, x), ca.jacobian(f, u)])


def _interval_blocks(point, hermite_simpson, scale, N) -> ca.Function:
    """One interval's defect Jacobian blocks (scaled x_k, scaled x_{k+1}, u_k, u_{k+1}, t_f)
    from f, A, B at its ends (and midpoint), by the chain rule through the midpoint state."""
    n_x = point.nnz_in(0)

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


def rest_accelerations(problem, rhs, point, scale, layout) -> ca.Function:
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


def pointwise(function: ca.Function, scale, layout, name: str) -> ca.Function:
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
