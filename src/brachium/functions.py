"""Functions of coordinates used by joint transforms (OpenSim's ``Function`` family).

Each is a frozen dataclass that evaluates with plain arithmetic, so it accepts floats, NumPy
arrays and CasADi symbols alike. A function receives one argument per coordinate it depends on.
Splines and other families are added here as further dataclasses with a ``__call__``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from . import mathops as mo
from .errors import ModelError


class CoordinateFunction(Protocol):
    """Maps coordinate values (rad or m) to a rotation angle (rad) or translation (m)."""

    n_arguments: int

    def __call__(self, *x): ...


@dataclass(frozen=True)
class Constant:
    """f() = value, independent of any coordinate."""

    value: float = 0.0
    n_arguments: int = 0

    def __call__(self, *x):
        return self.value


@dataclass(frozen=True)
class LinearFunction:
    """f(x) = slope·x + intercept (OpenSim ``LinearFunction`` coefficients ``slope intercept``)."""

    slope: float = 1.0
    intercept: float = 0.0
    n_arguments: int = 1

    def __call__(self, x):
        return self.slope * x + self.intercept


def _knots(x, y, kind: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    xs, ys = tuple(float(v) for v in x), tuple(float(v) for v in y)
    if len(xs) != len(ys) or len(xs) < 2:
        raise ModelError(f"{kind}: needs at least 2 points and as many x as y values, got "
                         f"{len(xs)} x and {len(ys)} y")
    if any(b <= a for a, b in zip(xs[:-1], xs[1:], strict=True)):
        raise ModelError(f"{kind}: x values must increase strictly, got {list(xs)}")
    return xs, ys


def _piecewise(x, knots: tuple[float, ...], pieces: list):
    """pieces[i](x) on [knots[i], knots[i+1]); pieces[0] below, pieces[-1] above the range."""
    value = pieces[-1](x)
    for i in range(len(pieces) - 2, -1, -1):
        value = mo.where(x < knots[i + 1], pieces[i](x), value)
    return value


@dataclass(frozen=True)
class PiecewiseLinearFunction:
    """Linear interpolation through (x, y), extrapolated along the end segments."""

    x: tuple[float, ...]
    y: tuple[float, ...]
    n_arguments: int = 1

    def __post_init__(self):
        _knots(self.x, self.y, "PiecewiseLinearFunction")

    def __call__(self, x):
        xs, ys = self.x, self.y
        pieces = [lambda v, i=i: ys[i] + (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i]) * (v - xs[i])
                  for i in range(len(xs) - 1)]
        return _piecewise(x, xs, pieces)


def _fmm_coefficients(x, y):
    """Cubic spline coefficients b, c, d of Forsythe, Malcolm & Moler (1977), whose end
    conditions match the third derivative of the cubic through the 4 end points (SIMM's and
    OpenSim's SimmSpline): s(u) = y_i + b_i t + c_i t^2 + d_i t^3, t = u - x_i."""
    n = len(x)
    x, y = np.asarray(x), np.asarray(y)
    if n < 3:
        slope = (y[1] - y[0]) / (x[1] - x[0])
        return np.full(n, slope), np.zeros(n), np.zeros(n)
    h = np.diff(x)
    secant = np.diff(y) / h
    A = np.zeros((n, n))
    rhs = np.zeros(n)
    for i in range(1, n - 1):
        A[i, i - 1:i + 2] = h[i - 1], 2 * (h[i - 1] + h[i]), h[i]
        rhs[i] = secant[i] - secant[i - 1]
    A[0, :2] = -h[0], h[0]
    A[-1, -2:] = h[-1], -h[-1]
    if n > 3:
        d3 = np.diff(secant) / (x[2:] - x[:-2])          # second divided differences
        rhs[0] = (d3[1] - d3[0]) / (x[3] - x[0]) * h[0] ** 2
        rhs[-1] = -(d3[-1] - d3[-2]) / (x[-1] - x[-4]) * h[-1] ** 2
    sigma = np.linalg.solve(A, rhs)
    b = np.empty(n)
    b[:-1] = secant - h * (sigma[1:] + 2 * sigma[:-1])
    b[-1] = secant[-1] + h[-1] * (sigma[-2] + 2 * sigma[-1])
    d = np.append((sigma[1:] - sigma[:-1]) / h, (sigma[-1] - sigma[-2]) / h[-1])
    return b, 3 * sigma, d


def _natural_coefficients(x, y):
    """Natural cubic spline (zero second derivative at both ends), same form as above."""
    n = len(x)
    x, y = np.asarray(x), np.asarray(y)
    if n < 3:
        slope = (y[1] - y[0]) / (x[1] - x[0])
        return np.full(n, slope), np.zeros(n), np.zeros(n)
    h = np.diff(x)
    A = np.zeros((n, n))
    rhs = np.zeros(n)
    A[0, 0] = A[-1, -1] = 1.0
    for i in range(1, n - 1):
        A[i, i - 1:i + 2] = h[i - 1], 2 * (h[i - 1] + h[i]), h[i]
        rhs[i] = 3 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1])
    c = np.linalg.solve(A, rhs)
    b = np.empty(n)
    b[:-1] = (y[1:] - y[:-1]) / h - h * (2 * c[:-1] + c[1:]) / 3
    b[-1] = b[-2] + h[-1] * (c[-2] + c[-1])
    d = np.append((c[1:] - c[:-1]) / (3 * h), 0.0)
    return b, c, d


def _cubic_pieces(xs, ys, b, c, d):
    """Cubic pieces on each interval; linear extrapolation with the end slopes outside."""
    n = len(xs)
    first = [lambda v: ys[0] + b[0] * (v - xs[0])]
    inner = [lambda v, i=i: ys[i] + (v - xs[i]) * (b[i] + (v - xs[i]) * (c[i] + (v - xs[i]) * d[i]))
             for i in range(n - 1)]
    last = [lambda v: ys[-1] + b[-1] * (v - xs[-1])]
    return first + inner + last, (xs[0] - 1.0, *xs)


@dataclass(frozen=True)
class SimmSpline:
    """OpenSim's ``SimmSpline``: the Forsythe-Malcolm-Moler cubic spline through (x, y),
    extrapolated linearly with the end slopes."""

    x: tuple[float, ...]
    y: tuple[float, ...]
    n_arguments: int = 1

    def __post_init__(self):
        _knots(self.x, self.y, "SimmSpline")

    def __call__(self, x):
        pieces, knots = _cubic_pieces(self.x, self.y, *_fmm_coefficients(self.x, self.y))
        return _piecewise(x, (knots[0], *knots[1:]), pieces)


@dataclass(frozen=True)
class NaturalCubicSpline:
    """OpenSim's ``NaturalCubicSpline``: natural end conditions, linear extrapolation."""

    x: tuple[float, ...]
    y: tuple[float, ...]
    n_arguments: int = 1

    def __post_init__(self):
        _knots(self.x, self.y, "NaturalCubicSpline")

    def __call__(self, x):
        pieces, knots = _cubic_pieces(self.x, self.y, *_natural_coefficients(self.x, self.y))
        return _piecewise(x, knots, pieces)


@dataclass(frozen=True)
class MultiplierFunction:
    """scale × function(x) (OpenSim ``MultiplierFunction``)."""

    function: CoordinateFunction
    scale: float = 1.0
    n_arguments: int = 1

    def __call__(self, *x):
        return self.scale * self.function(*x)
