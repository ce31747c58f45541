"""Paths given as functions of coordinates (OpenSim's ``FunctionBasedPath`` with a
``MultivariatePolynomialFunction``): the length is a polynomial of the path's coordinates, its
moment arms the polynomial's negative derivatives (by the same automatic differentiation as any
other path).

A polynomial of order p in d coordinates has every term whose exponents sum to at most p, in
OpenSim's order: exponent tuples ascending, the first coordinate's power changing slowest
(measured against OpenSim 4.6's ``MultivariatePolynomialFunction``)."""

from __future__ import annotations

import itertools

import casadi as ca
import numpy as np

from ..model.path import FunctionBasedPath


def polynomial_exponents(dimension: int, order: int) -> np.ndarray:
    """(T, dimension) the exponents of each term, in OpenSim's order."""
    return np.array([e for e in itertools.product(range(order + 1), repeat=dimension)
                     if sum(e) <= order], int).reshape(-1, dimension)


def function_path_length(path: FunctionBasedPath, values: dict[str, ca.SX]) -> ca.SX:
    """The path's length (m) at the coordinate ``values`` (every coordinate's, by name)."""
    x = [values[name] for name in path.coordinates]
    total = ca.SX(0)
    for c, exponents in zip(path.coefficients, polynomial_exponents(len(x), path.order),
                            strict=True):
        if c != 0.0:
            term = ca.SX(c)
            for value, e in zip(x, exponents, strict=True):
                if e:
                    term = term * value ** int(e)
            total = total + term
    return total
