"""Functions of coordinates used by joint transforms (OpenSim's ``Function`` family).

Each is a frozen dataclass that evaluates with plain arithmetic, so it accepts floats, NumPy
arrays and CasADi symbols alike. A function receives one argument per coordinate it depends on.
Splines and other families are added here as further dataclasses with a ``__call__``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol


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
