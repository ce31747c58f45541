"""Muscle geometry for compiled code that runs a path's wrap passes only as far as OpenSim's loop.

A path whose wraps run in passes (:func:`~.path.geometry_path.path_length_passes`) is, as one
expression, all its passes every time: ``if_else`` evaluates both branches. OpenSim's loop mostly
stops after the second pass, so here each such muscle is two functions: its first
``FIRST_PASSES`` passes with the flag saying whether the loop stops there, and all its passes,
called only where it does not (a CasADi ``Switch``, an ``if`` in generated C). Where the loop has
stopped, both give the same length by construction, and so the same derivative. On arm26 this is
TRIlong: 41 k instead of 85 k instructions with its Jacobian, wherever the loop stops by then.

This is for code that branches per call (a C function evaluated one state at a time, as an
integrator does); the virtual machine evaluates every branch, and four-lane batches stage the
passes over frames instead (``compile._batch``). The muscles staged are those of
:func:`~.compile.staged_muscles`.
"""

from __future__ import annotations

import casadi as ca

from .compile import compile_model, muscle_length_passes, staged_muscles
from .dynamics import full_coordinate_vector
from .model import Model
from .path.geometry_path import FIRST_PASSES


def staged_geometry(model: Model, names: list[str]) -> ca.Function:
    """MX function q (the free coordinates ``names``) -> (muscle-tendon lengths (M) in m,
    their Jacobian dl/dq (M x N)), with the later wrap passes behind a branch."""
    q = ca.SX.sym("q", len(names))
    full_q = full_coordinate_vector(model, names, q)
    lengths = compile_model(model).lengths(full_q)
    staged = staged_muscles(model)
    rest = [m for m in range(len(model.muscles)) if m not in staged]
    q_mx = ca.MX.sym("q", len(names))
    rows: dict[int, ca.MX] = {}
    if rest:
        part = ca.vertcat(*[lengths[m] for m in rest])
        values = _rows(ca.Function("unstaged", [q], [ca.horzcat(part, ca.jacobian(part, q))],
                                   {"cse": True})(q_mx))
        rows.update(zip(rest, values, strict=True))
    rooted: dict[str, dict] = {}
    for m in staged:
        rows[m] = _staged_row(model, m, q, full_q, lengths[m], q_mx, rooted)
    table = ca.vertcat(*[rows[m] for m in range(len(model.muscles))])
    return ca.Function("staged_geometry", [q_mx], [table[:, 0], table[:, 1:]], ["q"],
                       ["lengths", "jacobian"])


def _staged_row(model: Model, m: int, q: ca.SX, full_q: ca.SX, length: ca.SX, q_mx: ca.MX,
                rooted: dict) -> ca.MX:
    """[length, dl/dq] of muscle ``m``: its first passes, and all of them where OpenSim's loop
    goes on."""
    early, stopped = muscle_length_passes(model, m, full_q, FIRST_PASSES, rooted)
    name = model.muscles[m].name
    first = ca.Function(f"{name}_first_passes", [q],
                        [ca.horzcat(early, ca.jacobian(early, q)), stopped], {"cse": True})
    every = ca.Function(f"{name}_all_passes", [q], [ca.horzcat(length, ca.jacobian(length, q))],
                        {"cse": True})
    held, q_in = ca.MX.sym("row", 1, 1 + q.shape[0]), ca.MX.sym("q", q.shape[0])
    branch = ca.Function.if_else(f"{name}_passes", ca.Function("stopped", [held, q_in], [held]),
                                 ca.Function("going_on", [held, q_in], [every(q_in)]))
    row, done = first(q_mx)
    return branch(done, row, q_mx)


def _rows(table: ca.MX) -> list[ca.MX]:
    return [table[i, :] for i in range(table.shape[0])]
