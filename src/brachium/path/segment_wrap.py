"""Result of wrapping one straight path segment over a wrap surface (wrap-object frame, m)."""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

NO_WRAP, INSIDE_RADIUS, WRAPPED, MANDATORY_WRAP = 0, 1, 2, 3
"""OpenSim's wrap action codes."""

QUADRANT_AXIS_SIGN = {
    "all": (0, 0),
    "x": (0, 1),
    "+x": (0, 1),
    "-x": (0, -1),
    "y": (1, 1),
    "+y": (1, 1),
    "-y": (1, -1),
    "z": (2, 1),
    "+z": (2, 1),
    "-z": (2, -1),
}
"""Quadrant name -> (wrap axis, wrap sign); sign 0 means unconstrained."""


@dataclass(frozen=True)
class SegmentWrap:
    """How segment P1->P2 wraps: OpenSim code (0 noWrap, 1 insideRadius, 2 wrapped,
    3 mandatoryWrap),
    tangent points r1 (nearest P1) and r2 (3x1), the surface length r1->r2 (meaningful where
    code >= 2), and (cylinders) 0/1 whether OpenSim takes it as a wrap the long way round."""

    code: ca.SX
    r1: ca.SX
    r2: ca.SX
    arc_length: ca.SX
    long_wrap: ca.SX | float = 0.0


def on_side(x, sign: int):
    """OpenSim's ``DSIGN(x) == sign`` test (zero counts as positive)."""
    return x >= 0 if sign > 0 else x < 0


SAFE = 1e-30
"""Floor under the arguments of sqrt and norms: an unused branch (a point inside a surface, a
segment of zero length) then has finite derivatives, which CasADi's if_else would otherwise
carry into the derivative of the chosen branch as NaN."""


def safe_sqrt(x):
    """sqrt(max(x, SAFE)): equal to sqrt(x) above 1e-15, finite derivative everywhere."""
    return ca.sqrt(ca.fmax(x, SAFE))


def safe_acos(x):
    """acos of x clamped just inside [-1, 1] (angle error below 5e-8 rad)."""
    limit = 1 - 1e-15
    return ca.acos(ca.fmax(-limit, ca.fmin(limit, x)))


def norm(v):
    """|v| with a finite derivative at v = 0."""
    return safe_sqrt(ca.sumsqr(v))


def unit(v):
    """v / |v|."""
    return v / norm(v)
