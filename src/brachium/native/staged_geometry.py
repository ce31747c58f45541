"""Muscle geometry for compiled code that computes a path's wraps only where they can act, and
its wrap passes only as far as OpenSim's loop.

As one expression, a path is every wrap on every candidate segment in every pass, each time:
``if_else`` evaluates both branches. Compiled code evaluated one state at a time (as an
integrator calls it) can branch instead, with a CasADi ``Switch`` (an ``if`` in the generated C):

* **No wrap can act.** Each muscle with wraps first computes its straight path through the
  active points, and the cheap test of each wrap on each segment it may take
  (:func:`~.path.geometry_path.straight_path`). Where no wrap may take any, that path is the
  result: no wrap is placed in OpenSim's first pass, so none in any.
* **Passes.** Else, a path whose wraps run in passes
  (:func:`~.path.geometry_path.path_length_passes`) computes its first ``FIRST_PASSES`` passes
  with the flag saying whether the loop stops there, and all its passes only where it does not.
  Where it has stopped, both give the same length by construction, and so the same derivative.

On arm26 TRIlong is 2 k instructions with its Jacobian where no wrap can act, 41 k for its first
passes and 85 k for all of them. The virtual machine evaluates every branch; four-lane batches
stage the passes over frames instead (``compile._batch``).
"""

from __future__ import annotations

import casadi as ca

from ..compile import compile_model, muscle_length_passes, muscle_straight_path, staged_muscles
from ..dynamics import full_coordinate_vector
from ..model import Model
from ..path.geometry_path import FIRST_PASSES


def staged_geometry(model: Model, names: list[str]) -> ca.Function:
    """MX function q (the free coordinates ``names``) -> (muscle-tendon lengths (M) in m,
    their Jacobian dl/dq (M x N)), wraps and later wrap passes behind branches."""
    q = ca.SX.sym("q", len(names))
    full_q = full_coordinate_vector(model, names, q)
    lengths = compile_model(model).lengths(full_q)
    staged = staged_muscles(model)
    rooted: dict[str, dict] = {}
    straight = {m: path for m in range(len(model.muscles))
                if (path := muscle_straight_path(model, m, full_q, rooted)) is not None}
    plain = [m for m in range(len(model.muscles)) if m not in staged and m not in straight]
    q_mx = ca.MX.sym("q", len(names))
    rows: dict[int, ca.MX] = {}
    if plain:
        part = ca.vertcat(*[lengths[m] for m in plain])
        values = _rows(_row_function("unstaged", q, part)(q_mx))
        rows.update(zip(plain, values, strict=True))
    for m in (m for m in range(len(model.muscles)) if m not in plain):
        name = model.muscles[m].name
        wrapped = (_staged_function(model, m, q, full_q, lengths[m], rooted) if m in staged
                   else _row_function(f"{name}_wrapped", q, lengths[m]))
        if m in straight:
            wrapped = _unless_straight(name, q, straight[m], wrapped)
        rows[m] = wrapped(q_mx)
    table = ca.vertcat(*[rows[m] for m in range(len(model.muscles))])
    return ca.Function("staged_geometry", [q_mx], [table[:, 0], table[:, 1:]], ["q"],
                       ["lengths", "jacobian"])


def _row_function(name: str, q: ca.SX, lengths: ca.SX) -> ca.Function:
    """q -> [lengths, d lengths / dq] (rows per length)."""
    return ca.Function(name, [q], [ca.horzcat(lengths, ca.jacobian(lengths, q))], {"cse": True})


def _switch(name: str, flag_row: ca.Function, otherwise: ca.Function, n: int) -> ca.Function:
    """q -> ``flag_row``'s row where its flag is set, else ``otherwise``'s (evaluated only
    then)."""
    held, q_in = ca.MX.sym("row", 1, 1 + n), ca.MX.sym("q", n)
    branch = ca.Function.if_else(name, ca.Function("keep", [held, q_in], [held]),
                                 ca.Function("other", [held, q_in], [otherwise(q_in)]))
    row, flag = flag_row(q_in)
    return ca.Function(name, [q_in], [branch(flag, row, q_in)])


def _staged_function(model: Model, m: int, q: ca.SX, full_q: ca.SX, length: ca.SX,
                     rooted: dict) -> ca.Function:
    """q -> [length, dl/dq] of muscle ``m``: its first passes, and all of them where OpenSim's
    loop goes on."""
    early, stopped = muscle_length_passes(model, m, full_q, FIRST_PASSES, rooted)
    name = model.muscles[m].name
    first = ca.Function(f"{name}_first_passes", [q],
                        [ca.horzcat(early, ca.jacobian(early, q)), stopped], {"cse": True})
    every = _row_function(f"{name}_all_passes", q, length)
    return _switch(f"{name}_passes", first, every, q.shape[0])


def _unless_straight(name: str, q: ca.SX, straight: tuple[ca.SX, ca.SX], wrapped: ca.Function
                     ) -> ca.Function:
    """q -> [length, dl/dq]: the straight path's where no wrap can act, else ``wrapped``'s."""
    length, clear = straight
    plain = ca.Function(f"{name}_straight", [q],
                        [ca.horzcat(length, ca.jacobian(length, q)), clear], {"cse": True})
    return _switch(f"{name}_wraps", plain, wrapped, q.shape[0])


def _rows(table: ca.MX) -> list[ca.MX]:
    return [table[i, :] for i in range(table.shape[0])]
