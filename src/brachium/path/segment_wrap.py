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
    tangent points r1 (nearest P1) and r2 (3x1), and the surface length r1->r2 (meaningful where
    code >= 2)."""

    code: ca.SX
    r1: ca.SX
    r2: ca.SX
    arc_length: ca.SX


def on_side(x, sign: int):
    """OpenSim's ``DSIGN(x) == sign`` test (zero counts as positive)."""
    return x >= 0 if sign > 0 else x < 0


def unit(v):
    """v / |v|."""
    return v / ca.norm_2(v)
