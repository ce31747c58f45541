"""Search results as placeholders, differentiated implicitly instead of through the iteration.

The torus's closest-point search (``lmdif``, ten unrolled trial steps) costs far more to
differentiate through than to evaluate. While :func:`collecting`, :func:`unknowns` stands a fresh
symbol u in for each search result and :func:`record` keeps it with its value and with a
condition C(u) that holds where the search stops, and its slope dC/du; :func:`differentiate` then
takes du = -(dC at fixed u) / (dC/du) (the implicit function theorem) and puts the values in
place of the symbols only after differentiating. Outside :func:`collecting` the values are used
as they are (derivatives through the iteration).

MoBL-ARMS: 5.1 M instead of 6.3 M instructions for lengths and moment arms, the same lengths;
moment arms the same (within 1e-6 m) but for 34 of 350,000 at 1,000 random postures, where the
ECU or INFSP search stalls short of its condition (up to 1.2 mm apart, about as far from
OpenSim's central differences as the iteration's derivative).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import casadi as ca

FORWARD = {"allow_reverse": False}
"""Forward-mode derivatives only: in reverse mode an unused if_else branch whose partial
derivatives are infinite (a square root at 0, a point inside a surface) receives a zero adjoint
and turns it into NaN (0 x inf); forward mode masks such a branch's derivative instead."""
FLAT = 1e-12
"""Smallest |dC/du| divided by (a search whose condition is flat where it stopped gets a finite,
large, derivative instead of NaN)."""


@dataclass(frozen=True)
class Search:
    """One search: its placeholder symbol, its value, and its stop condition and the
    condition's slope at the symbol (scalars)."""

    symbol: ca.SX
    value: ca.SX
    condition: ca.SX
    slope: ca.SX


_open: list[list[Search]] = []


@contextmanager
def collecting() -> Iterator[list[Search]]:
    """Within: search results are placeholders, recorded in the list yielded."""
    found: list[Search] = []
    _open.append(found)
    try:
        yield found
    finally:
        _open.pop()


def unknowns(values: ca.SX) -> ca.SX:
    """Fresh symbols standing for ``values`` (n x 1) while collecting, else ``values``."""
    return ca.SX.sym("u", values.shape[0]) if _open else values


def record(symbols: ca.SX, values: ca.SX, conditions: ca.SX, slopes: ca.SX) -> None:
    """Keep the searches whose results ``symbols`` (from :func:`unknowns`) stand for, with their
    stop conditions at the symbols (zero where they stop) and d/du of those."""
    if _open and symbols is not values:
        _open[-1].extend(Search(symbols[k], values[k], conditions[k], slopes[k])
                         for k in range(symbols.shape[0]))


def differentiate(expr: ca.SX, x: ca.SX, searches: list[Search]) -> tuple[ca.SX, ca.SX]:
    """``expr`` (n x 1, of x and the searches' symbols) and its total Jacobian d expr / dx
    (n x len(x), forward mode), with the searches' values in place of their symbols."""
    if not searches:
        return expr, ca.jacobian(expr, x, FORWARD)
    u = ca.vertcat(*[s.symbol for s in searches])
    seeds = ca.SX.sym("du", len(searches), x.shape[0])
    args, directions = ca.vertcat(x, u), ca.vertcat(ca.SX.eye(x.shape[0]), seeds)
    changes = ca.jtimes(ca.vertcat(*[s.condition for s in searches]), args, directions)
    names, definitions = [], []
    for k, search in enumerate(searches):
        rest = ca.substitute(changes[k, :], seeds[k, :], ca.SX.zeros(1, x.shape[0]))
        slope = ca.if_else(ca.fabs(search.slope) < FLAT, FLAT, search.slope)
        names += [search.symbol, seeds[k, :].T]
        definitions += [search.value, -rest.T / slope]
    _, (value, jacobian) = ca.substitute_inplace(
        names, definitions, [expr, ca.jtimes(expr, args, directions)], False)
    return value, jacobian
