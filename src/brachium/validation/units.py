"""A coordinate's value as the field writes it: radians with degrees beside them, metres."""

from __future__ import annotations

import math

from ..model import Coordinate


def coordinate_value(coordinate: Coordinate, value: float) -> str:
    """``value`` (rad or m) of ``coordinate``, e.g. '2.618 rad (150°)' or '0.012 m'."""
    if coordinate.motion_type == "rotational":
        return f"{value:.6g} rad ({math.degrees(value):.4g}°)"
    return f"{value:.6g} m"


def coordinate_range(coordinate: Coordinate) -> str:
    """The range of ``coordinate``, e.g. '0 .. 130°' or '-0.01 .. 0.02 m'."""
    lo, hi = coordinate.range
    if coordinate.motion_type == "rotational":
        return f"{math.degrees(lo):.4g} .. {math.degrees(hi):.4g}°"
    return f"{lo:.6g} .. {hi:.6g} m"
