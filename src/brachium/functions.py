"""Functions of coordinates used by joint transforms (OpenSim's ``Function`` family).

Each is a frozen dataclass that evaluates with plain arithmetic, so it accepts floats, NumPy
arrays and CasADi symbols alike. A function receives one argument per coordinate it depends on.
Splines and other families are added here as further dataclasses with a ``__call__``.
"""

from __future__ import annotations

import functools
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


@dataclass(frozen=True)
class _KnotFunction:
    """A function through knots (x, y), x strictly increasing, evaluated piecewise: ``_pieces``
    gives (bounds, pieces), piece i applying below bounds[i] (and above the previous bound), the
    last one above every bound. Built once per function object."""

    x: tuple[float, ...]
    y: tuple[float, ...]
    n_arguments: int = 1

    def __post_init__(self):
        kind = type(self).__name__
        if len(self.x) != len(self.y) or len(self.x) < 2:
            raise ModelError(f"{kind}: needs at least 2 points and as many x as y values, got "
                             f"{len(self.x)} x and {len(self.y)} y")
        if any(b <= a for a, b in zip(self.x[:-1], self.x[1:], strict=True)):
            raise ModelError(f"{kind}: x values must increase strictly, got {list(self.x)}")

    @functools.cached_property
    def _pieces(self) -> tuple[tuple[float, ...], list]:
        raise NotImplementedError

    def __call__(self, x):
        bounds, pieces = self._pieces
        value = pieces[-1](x)
        for bound, piece in zip(reversed(bounds), reversed(pieces[:-1]), strict=True):
            value = mo.where(x < bound, piece(x), value)
        return value


@dataclass(frozen=True)
class PiecewiseLinearFunction(_KnotFunction):
    """Linear interpolation through (x, y), extrapolated along the end segments."""

    @functools.cached_property
    def _pieces(self):
        xs, ys = self.x, self.y
        return xs[1:-1], [lambda v, i=i: ys[i] + (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i])
                          * (v - xs[i]) for i in range(len(xs) - 1)]


def _fmm_system(x, y):
    """Tridiagonal system for the Forsythe, Malcolm & Moler (1977) spline (SIMM's and OpenSim's
    SimmSpline): end conditions match the third derivative of the cubic through the 4 end
    points. Solves for sigma = s''/2 at the knots."""
    n, h = len(x), np.diff(x)
    secant = np.diff(y) / h
    A, rhs = _interior_rows(h), np.zeros(n)
    rhs[1:-1] = np.diff(secant)
    A[0, :2] = -h[0], h[0]
    A[-1, -2:] = h[-1], -h[-1]
    if n > 3:
        dd = np.diff(secant) / (x[2:] - x[:-2])              # second divided differences
        rhs[0] = (dd[1] - dd[0]) / (x[3] - x[0]) * h[0] ** 2
        rhs[-1] = -(dd[-1] - dd[-2]) / (x[-1] - x[-4]) * h[-1] ** 2
    return A, rhs


def _natural_system(x, y):
    """Natural end conditions (s'' = 0 at both ends), same unknown sigma = s''/2."""
    n, h = len(x), np.diff(x)
    A, rhs = _interior_rows(h), np.zeros(n)
    rhs[1:-1] = np.diff(np.diff(y) / h)
    A[0, 0] = A[-1, -1] = 1.0
    return A, rhs


def _interior_rows(h):
    """Continuity of s' at the interior knots: h_{i-1} σ_{i-1} + 2(h_{i-1}+h_i) σ_i + h_i σ_{i+1}."""
    A = np.zeros((len(h) + 1, len(h) + 1))
    for i in range(1, len(h)):
        A[i, i - 1:i + 2] = h[i - 1], 2 * (h[i - 1] + h[i]), h[i]
    return A


def _cubic_pieces(xs, ys, system):
    """s(u) = y_i + b_i t + c_i t² + d_i t³ (t = u - x_i) on each interval, with linear
    extrapolation along the end slopes; ``system`` gives the equations for sigma = c."""
    x, y = np.asarray(xs), np.asarray(ys)
    if len(x) < 3:
        slope = (y[1] - y[0]) / (x[1] - x[0])
        return (), [lambda v: ys[0] + slope * (v - xs[0])]
    h = np.diff(x)
    c = np.linalg.solve(*system(x, y))
    b = np.diff(y) / h - h * (c[1:] + 2 * c[:-1])
    b_end = (y[-1] - y[-2]) / h[-1] + h[-1] * (c[-2] + 2 * c[-1])
    d = np.diff(c) / h
    first = [lambda v: ys[0] + b[0] * (v - xs[0])]
    inner = [lambda v, i=i: ys[i] + (v - xs[i]) * (b[i] + (v - xs[i]) * (3 * c[i]
                                                                       + (v - xs[i]) * d[i]))
             for i in range(len(xs) - 1)]
    last = [lambda v: ys[-1] + b_end * (v - xs[-1])]
    return xs, first + inner + last


@dataclass(frozen=True)
class SimmSpline(_KnotFunction):
    """OpenSim's ``SimmSpline``: the Forsythe-Malcolm-Moler cubic spline through (x, y),
    extrapolated linearly with the end slopes."""

    @functools.cached_property
    def _pieces(self):
        return _cubic_pieces(self.x, self.y, _fmm_system)


@dataclass(frozen=True)
class NaturalCubicSpline(_KnotFunction):
    """OpenSim's ``NaturalCubicSpline``: natural end conditions, linear extrapolation."""

    @functools.cached_property
    def _pieces(self):
        return _cubic_pieces(self.x, self.y, _natural_system)


@dataclass(frozen=True)
class MultiplierFunction:
    """scale × function(x) (OpenSim ``MultiplierFunction``)."""

    function: CoordinateFunction
    scale: float = 1.0
    n_arguments: int = 1

    def __call__(self, *x):
        return self.scale * self.function(*x)
