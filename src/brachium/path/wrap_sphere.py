"""Wrapping of a straight segment over a sphere, as OpenSim 4.6 ``WrapSphere`` does it.

Works in the sphere's own frame (centre at the origin); all lengths in m. Returns CasADi SX
expressions, branch-free (``if_else``), so lengths and moment arms can be differentiated exactly.

Reproduced: the inside test; the segment-sphere intersection test (both roots of the line-sphere
quadratic strictly inside the segment, else no wrap -- for constrained quadrants too, so a
constrained sphere never wraps a segment that misses it); the tangent points in the plane through
P1, P2 and the centre; the unconstrained choice of the most parallel tangent pair; the quadrant
rules (the mandatory test with OpenSim's closest-point parameter measured in metres, so a foot
point more than 1 m from P1 is not "mandatory"; the choice by the summed muscle direction, the
flip along the wrap axis, the far-side test); the great-circle arc r1 -> r2.

Departures from OpenSim:
* Far-side wraps (constrained quadrants only): OpenSim stores the arc length as
  ``-(2*pi - angle) * radius``, a negative length, so the path gets shorter as it wraps further.
  We return the length of the arc actually travelled, ``(2*pi - angle) * radius``. No MoBL-ARMS
  sphere is constrained, so this never applies there.
* A muscle line through the centre (within 1e-5 of it, direction-normalised) makes OpenSim reuse
  the previous wrap's tangent points (state history); we compute the tangent points anyway (the
  wrapping plane is then ill-defined).
* The acos argument is clamped to [-1, 1] (OpenSim returns NaN for rounded values above 1).
Measured on MoBL-ARMS (4 spheres, 300 random postures, as modelled and with the spheres' quadrants
set to +-x/y/z): r1, r2 within 2e-16 m and the segment length P1-r1-arc-r2-P2 within 8e-15 m of
OpenSim over 808 wrapped samples; no wrap wherever OpenSim has none (8192 samples). The 15
far-side wraps have arc exactly minus OpenSim's.
"""

from __future__ import annotations

import math

import casadi as ca

from .segment_wrap import (
    INSIDE_RADIUS,
    MANDATORY_WRAP,
    NO_WRAP,
    QUADRANT_AXIS_SIGN,
    WRAPPED,
    SegmentWrap,
    norm,
    on_side,
    safe_acos,
    safe_sqrt,
    unit,
)

__all__ = ["SegmentWrap", "sphere_may_wrap", "wrap_sphere"]

MANDATORY_MAX_DISTANCE = 1.0
"""OpenSim's mandatory test requires the foot of the centre on the line within this distance (m)
of P1 -- its closest-point parameter is measured along a normalised direction."""


def _all(*conditions):
    out = conditions[0]
    for c in conditions[1:]:
        out = ca.logic_and(out, c)
    return out


def _crosses(p1, p2, radius):
    """Both intersections of line P2 + l (P1 - P2) with the sphere have 0 < l < 1."""
    d = p1 - p2
    a = ca.sumsqr(d)
    b = 2 * ca.dot(p2, d)
    disc = b**2 - 4 * a * (ca.sumsqr(p2) - radius**2)
    root = safe_sqrt(disc)
    l1, l2 = (-b + root) / (2 * a), (-b - root) / (2 * a)
    return _all(disc >= 0, l1 > 0, l1 < 1, l2 > 0, l2 < 1)


def _tangent_points(p, n, radius):
    """The two tangent points from p to the great circle in the plane with normal n."""
    dist = norm(p)
    toward = -p / dist
    side = ca.cross(n, toward)
    t = safe_sqrt(dist**2 - radius**2)
    along, across = t * t / dist, t * radius / dist
    return p + along * toward - across * side, p + along * toward + across * side


def _choose_unconstrained(r1a, r1b, r2a, r2b):
    """OpenSim's choice: the pair (r1, r2) of most parallel radius vectors; also the others."""
    u1a, u1b, u2a, u2b = unit(r1a), unit(r1b), unit(r2a), unit(r2b)
    j1, j2, j3, j4 = ca.dot(u1a, u2a), ca.dot(u1a, u2b), ca.dot(u1b, u2a), ca.dot(u1b, u2b)
    pick1 = _all(j1 > j2, j1 > j3, j1 > j4)
    pick2 = ca.logic_and(ca.logic_not(pick1), _all(j2 > j3, j2 > j4))
    pick3 = _all(ca.logic_not(pick1), ca.logic_not(pick2), j3 > j4)
    first_a = ca.logic_or(pick1, pick2)
    second_a = ca.logic_or(pick1, pick3)
    return ca.if_else(first_a, r1a, r1b), ca.if_else(second_a, r2a, r2b)


def _choose_constrained(p1, p2, r1a, r1b, r2a, r2b, axis, sign):
    """OpenSim's constrained choice: each tangent point facing the summed muscle direction,
    both swapped if the muscle then heads against the wrap axis; returns (r1, r2, far_side)."""
    toward = unit(-p1 - p2)
    first_a = ca.dot(unit(r1a), toward) > ca.dot(unit(r1b), toward)
    second_a = ca.dot(unit(r2a), toward) > ca.dot(unit(r2b), toward)
    r1, r1_other = ca.if_else(first_a, r1a, r1b), ca.if_else(first_a, r1b, r1a)
    r2, r2_other = ca.if_else(second_a, r2a, r2b), ca.if_else(second_a, r2b, r2a)
    flip = sign * ((r1 - p1) + (r2 - p2))[axis] < 0
    r1, r2 = ca.if_else(flip, r1_other, r1), ca.if_else(flip, r2_other, r2)
    far = ca.dot(r1 + r2, (r1 - p1) + (r2 - p2)) < 0
    return r1, r2, far


def _constrained_code(p1, p2, radius, axis, sign):
    """OpenSim's code for a constrained sphere whose segment crosses it."""
    s1, s2 = on_side(p1[axis], sign), on_side(p2[axis], sign)
    direction = unit(p1 - p2)
    tt = ca.dot(p1, direction)
    foot = p1 - tt * direction
    mandatory = _all(ca.sumsqr(foot) < radius**2, tt > 0, tt < MANDATORY_MAX_DISTANCE)
    straddles = _all((p1[axis] >= 0) != (p2[axis] >= 0), ca.logic_not(on_side(foot[axis], sign)))
    either = ca.if_else(mandatory, MANDATORY_WRAP, ca.if_else(straddles, WRAPPED, NO_WRAP))
    return ca.if_else(ca.logic_or(s1, s2), either, WRAPPED), ca.logic_and(s1, s2)


def sphere_may_wrap(p1, p2, *, radius: float) -> ca.SX:
    """0/1: whether segment p1->p2 (sphere frame, m) may wrap; where 0, :func:`wrap_sphere`
    gives no wrap."""
    p1, p2 = ca.SX(p1), ca.SX(p2)
    outside = ca.logic_and(ca.sumsqr(p1) >= radius**2, ca.sumsqr(p2) >= radius**2)
    return ca.logic_and(outside, _crosses(p1, p2, radius))


def wrap_sphere(p1, p2, *, radius: float, quadrant: str) -> SegmentWrap:
    """Wrap segment p1->p2 (3x1, sphere frame, m) over the sphere, as OpenSim's WrapSphere."""
    axis, sign = QUADRANT_AXIS_SIGN[quadrant.lower()]
    p1, p2 = ca.SX(p1), ca.SX(p2)
    inside = ca.logic_or(ca.sumsqr(p1) < radius**2, ca.sumsqr(p2) < radius**2)
    n = unit(ca.cross(unit(p1 - p2), unit(p2)))
    r1a, r1b = _tangent_points(p1, n, radius)
    r2a, r2b = _tangent_points(p2, n, radius)
    r1, r2 = _choose_unconstrained(r1a, r1b, r2a, r2b)
    if sign == 0:
        code, far = ca.SX(WRAPPED), ca.SX(0)   # never "mandatory" when unconstrained
    else:
        code, both_on_side = _constrained_code(p1, p2, radius, axis, sign)
        c1, c2, c_far = _choose_constrained(p1, p2, r1a, r1b, r2a, r2b, axis, sign)
        r1, r2 = ca.if_else(both_on_side, r1, c1), ca.if_else(both_on_side, r2, c2)
        far = ca.logic_and(ca.logic_not(both_on_side), c_far)
    code = ca.if_else(inside, INSIDE_RADIUS, ca.if_else(_crosses(p1, p2, radius), code, NO_WRAP))
    cos_angle = ca.fmax(-1, ca.fmin(1, ca.dot(unit(r1), unit(r2))))
    angle = safe_acos(cos_angle)
    angle = ca.if_else(far, 2 * math.pi - angle, angle)
    return SegmentWrap(code=code, r1=r1, r2=r2, arc_length=radius * angle)
