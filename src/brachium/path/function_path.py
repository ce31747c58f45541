"""Paths given as functions of coordinates (OpenSim's ``FunctionBasedPath`` with a
``MultivariatePolynomialFunction``): the length is a polynomial of the path's coordinates, its
moment arms the polynomial's negative derivatives (in expressions, by the same automatic
differentiation as any other path; in numbers, from the terms' derivatives, which fitting needs
one by one).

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
    return polynomial_expression(path.coefficients, path.order,
                                 [values[name] for name in path.coordinates])


def polynomial_expression(coefficients, order: int, x: list) -> ca.SX:
    """The polynomial of order ``order`` with ``coefficients`` (OpenSim's term order) at the
    expressions ``x``."""
    total = ca.SX(0)
    for c, exponents in zip(coefficients, polynomial_exponents(len(x), order), strict=True):
        if c != 0.0:
            term = ca.SX(c)
            for value, e in zip(x, exponents, strict=True):
                if e:
                    term = term * value ** int(e)
            total = total + term
    return total


def polynomial_basis(x: np.ndarray, exponents: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The terms (N, T) at x (N, d) and their partial derivatives (N, d, T)."""
    powers = x[:, :, None] ** exponents.T[None]                       # (N, d, T)
    values = powers.prod(axis=1)
    slopes = np.empty((len(x),) + exponents.T.shape)
    for i in range(exponents.shape[1]):
        lowered = np.where(exponents[:, i] > 0, exponents[:, i] - 1, 0)
        factor = exponents[:, i] * x[:, i, None] ** lowered
        slopes[:, i] = factor * np.delete(powers, i, axis=1).prod(axis=1)
    return values, slopes


def scaled_least_squares(design: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The least-squares solution of ``design`` @ c ≈ ``target`` (a vector or columns), the
    design's columns scaled to unit norm for the solve (polynomial terms differ by orders of
    magnitude)."""
    scale = np.linalg.norm(design, axis=0)
    scale[scale == 0] = 1.0
    solution = np.linalg.lstsq(design / scale, target, rcond=None)[0]
    return solution / (scale if solution.ndim == 1 else scale[:, None])


def function_path_geometry(path: FunctionBasedPath, x: np.ndarray
                           ) -> tuple[np.ndarray, np.ndarray]:
    """Lengths (N,) m and moment arms -dl/dx (N, d) at x (N, d), columns the path's
    coordinates."""
    values, slopes = polynomial_basis(np.asarray(x, float),
                                      polynomial_exponents(len(path.coordinates), path.order))
    c = np.asarray(path.coefficients)
    return values @ c, -(slopes @ c)
