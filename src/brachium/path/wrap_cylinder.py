"""Wrapping of a straight segment over a finite cylinder, as OpenSim 4.6 ``WrapCylinder`` does it.

Works in the cylinder's own frame (axis = z through the origin, from -length/2 to +length/2); all
lengths in m. Returns CasADi SX expressions, branch-free (``if_else``), so lengths and moment arms
can be differentiated exactly.

Reproduced: the inside test, the infinite-axis intersection test, the 2D tangent points, the
quadrant rules (tangent-pair table, ``far_side`` apex choice, ``long_wrap`` with its
2*pi - atan2 quirk), the sliding of the tangent points onto the P1-P2-apex plane, the finite-length
test and the exact helix length.

Departures from OpenSim:
* Multi-wrap paths (``single_wrap=False``): OpenSim moves r1, r2 along the axis by an
  over-relaxed iteration until the muscle line is tangent to the helix within 0.1 deg. We put them
  at the exact 3D tangency (the geodesic of the unrolled cylinder) in closed form. The length is
  stationary in r1, r2 there: on arm26 TRIlong the segment length P1-r1-arc-r2-P2 differs from
  OpenSim by <= 1.6 um (TRIlongglen, whose 2 mm helix samples make OpenSim's chord-based tangency
  differ slightly from true tangency) and <= 0.01 um (TRI); r1, r2 move by <= 0.14 mm.
* Degenerate inputs OpenSim guards with ``NormalizeOrZero`` or leaves NaN (parallel lines, acos of
  rounded values > 1) are not reproduced; acos arguments are clamped.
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

__all__ = ["SegmentWrap", "cylinder_may_wrap", "wrap_cylinder"]

PLANE_SLIDE_HALF_LENGTH = 10.0
"""Half-length (m) of the axial segment through a tangent point that OpenSim cuts with the plane."""
PLANE_TOLERANCE = 1e-5
"""OpenSim's tolerance on the segment-plane intersection (denominator and parameter)."""
ADJUST_MIN_LENGTH = 0.004
"""OpenSim adjusts the tangent points only when the helix has >= 2 samples of 2 mm."""
_DN = ca.DM([0.0, 0.0, 1.0])


def _all(*conditions):
    out = conditions[0]
    for c in conditions[1:]:
        out = ca.logic_and(out, c)
    return out


def _any(*conditions):
    out = conditions[0]
    for c in conditions[1:]:
        out = ca.logic_or(out, c)
    return out


def _axial(p):
    return ca.vertcat(0, 0, p[2])


def _tangent_points(p, radius):
    """The two 2D tangent points from p to the circle at height p.z; p's axis distance."""
    d = norm(p[:2])
    v = ca.vertcat(p[0], p[1], 0) / d
    u = ca.vertcat(-v[1], v[0], 0)
    foot = _axial(p) + (radius**2 / d) * v
    h = safe_sqrt(radius**2 - (radius**2 / d) ** 2)
    return foot + h * u, foot - h * u, d


def _angle(a, b):
    return safe_acos(ca.dot(a, b) / (norm(a) * norm(b)))


def _choose_unconstrained(r1a, r1b, r2a, r2b, p11, p22):
    """OpenSim's choice for an unconstrained cylinder: the pair of most parallel radial vectors."""
    a1, b1 = unit(r1a - p11), unit(r1b - p11)
    a2, b2 = unit(r2a - p22), unit(r2b - p22)
    d1, d2, d3, d4 = ca.dot(a1, a2), ca.dot(a1, b2), ca.dot(b1, a2), ca.dot(b1, b2)
    c1 = _all(d1 > d2, d1 > d3, d1 > d4)
    c2 = _all(d2 > d3, d2 > d4)
    first_a = ca.logic_or(c1, c2)
    second_a = ca.logic_or(c1, _all(ca.logic_not(c2), d3 > d4))
    r1 = ca.if_else(first_a, r1a, r1b)
    r2 = ca.if_else(second_a, r2a, r2b)
    return r1, r2, ca.SX(0)


def _choose_constrained(r1a, r1b, r2a, r2b, p11, p22, axis, sign):
    """OpenSim's tangent-pair table for a constrained cylinder; returns (r1, r2, far_side)."""
    alpha = _angle(r1a - p11, r2b - p22)
    beta = _angle(r1b - p11, r2a - p22)
    A1, B1 = on_side(r1a[axis], sign), on_side(r1b[axis], sign)
    A2, B2 = on_side(r2a[axis], sign), on_side(r2b[axis], sign)
    nA1, nB1 = ca.logic_not(A1), ca.logic_not(B1)
    none = _all(nA1, nB1, ca.logic_not(A2), ca.logic_not(B2))
    pick_ba = _any(_all(A1, B1, A2), _all(nA1, B1), _all(nA1, nB1, A2), _all(none, alpha <= beta))
    far = ca.if_else(none, 1, ca.if_else(pick_ba, alpha <= beta, alpha > beta))
    return ca.if_else(pick_ba, r1b, r1a), ca.if_else(pick_ba, r2a, r2b), far


def _apex(p1, p2, d1, d2, radius, far):
    """The point of the cylinder through which OpenSim's wrapping plane passes."""
    mpt = p1 + d1 / (d1 + d2) * (p2 - p1)
    axispt = _axial(mpt)
    n = unit(ca.cross(unit(p1 - axispt), unit(p2 - axispt)))
    vert = unit(ca.cross(_DN, n))
    apex1, apex2 = axispt + radius * vert, axispt - radius * vert
    first_nearer = ca.sumsqr(mpt - apex1) < ca.sumsqr(mpt - apex2)
    return ca.if_else(first_nearer != (far > 0), apex1, apex2)


def _slide(r, n, d, z_own, z_other):
    """Move tangent point r along the axis onto the plane n.x + d = 0 when OpenSim accepts it."""
    den = 2 * PLANE_SLIDE_HALF_LENGTH * n[2]
    start = r - PLANE_SLIDE_HALF_LENGTH * _DN
    t = (-d - ca.dot(n, start)) / den
    hit = _all(ca.fabs(den) >= PLANE_TOLERANCE, t >= -PLANE_TOLERANCE, t <= 1 + PLANE_TOLERANCE)
    z_new = start[2] + 2 * PLANE_SLIDE_HALF_LENGTH * t
    accept = _all(hit, z_other != 0, (z_new - z_other) ** 2 < (z_own - z_other) ** 2)
    return ca.vertcat(r[0], r[1], ca.if_else(accept, z_new, r[2]))


def _helix_angle(r1, r2, long_wrap):
    """Signed angle r1 -> r2 about the axis, with OpenSim's 2*pi - theta for long wraps."""
    theta = ca.atan2(r1[0] * r2[1] - r1[1] * r2[0], r1[0] * r2[0] + r1[1] * r2[1])
    return ca.if_else(long_wrap, 2 * math.pi - theta, theta)


def _geodesic_heights(p1, p2, r1, r2, d1, d2, radius, theta):
    """Axial heights of r1, r2 at which the lines P1-r1 and r2-P2 are tangent to the helix."""
    t1 = safe_sqrt(d1**2 - radius**2)
    t2 = safe_sqrt(d2**2 - radius**2)
    slope = (p2[2] - p1[2]) / (t1 + radius * ca.fabs(theta) + t2)
    return p1[2] + slope * t1, p2[2] - slope * t2


def wrap_cylinder(
    p1, p2, *, radius: float, length: float, quadrant: str, single_wrap: bool
) -> SegmentWrap:
    """Wrap segment p1->p2 (3x1, cylinder frame, m) over the cylinder, as OpenSim's WrapCylinder."""
    axis, sign = QUADRANT_AXIS_SIGN[quadrant]
    p1, p2 = ca.SX(p1), ca.SX(p2)
    inside = ca.logic_or(ca.sumsqr(p1[:2]) < radius**2, ca.sumsqr(p2[:2]) < radius**2)
    seg = p2 - p1
    t12 = -ca.dot(p1[:2], seg[:2]) / ca.sumsqr(seg[:2])
    near12 = p1 + t12 * seg
    hits = _all(ca.sumsqr(near12[:2]) < radius**2, t12 > 0, t12 < 1)

    r1a, r1b, d1 = _tangent_points(p1, radius)
    r2a, r2b, d2 = _tangent_points(p2, radius)
    p11, p22 = _axial(p1), _axial(p2)
    if sign == 0:
        code = ca.if_else(hits, MANDATORY_WRAP, NO_WRAP)
        r1, r2, far = _choose_unconstrained(r1a, r1b, r2a, r2b, p11, p22)
        long_wrap = ca.SX(0)
    else:
        s1, s2 = on_side(p1[axis], sign), on_side(p2[axis], sign)
        crosses = _all(
            (p1[axis] >= 0) != (p2[axis] >= 0), ca.logic_not(on_side(near12[axis], sign))
        )
        code = ca.if_else(
            ca.logic_or(s1, s2),
            ca.if_else(hits, MANDATORY_WRAP, ca.if_else(crosses, WRAPPED, NO_WRAP)),
            WRAPPED,
        )
        r1, r2, far = _choose_constrained(r1a, r1b, r2a, r2b, p11, p22, axis, sign)
        long_wrap = ca.dot((r1 - p11) + (r2 - p22), (r1 - p1) + (r2 - p2)) < 0

    apex = _apex(p1, p2, d1, d2, radius, far)
    n = unit(ca.cross(unit(p1 - apex), unit(p2 - apex)))
    d = -ca.dot(p1, n)
    r1 = _slide(r1, n, d, p1[2], p2[2])
    r2 = _slide(r2, n, d, p2[2], p1[2])
    half = length / 2
    beyond = _all(ca.fabs(r1[2]) > half, ca.fabs(r2[2]) > half)
    code = ca.if_else(inside, INSIDE_RADIUS, ca.if_else(beyond, NO_WRAP, code))

    theta = _helix_angle(r1, r2, long_wrap)
    arc = safe_sqrt((radius * theta) ** 2 + (r2[2] - r1[2]) ** 2)
    if not single_wrap:
        z1, z2 = _geodesic_heights(p1, p2, r1, r2, d1, d2, radius, theta)
        adjust = arc >= ADJUST_MIN_LENGTH
        r1 = ca.vertcat(r1[0], r1[1], ca.if_else(adjust, z1, r1[2]))
        r2 = ca.vertcat(r2[0], r2[1], ca.if_else(adjust, z2, r2[2]))
        arc = safe_sqrt((radius * theta) ** 2 + (r2[2] - r1[2]) ** 2)
    return SegmentWrap(code=code, r1=r1, r2=r2, arc_length=arc, long_wrap=long_wrap)


def cylinder_may_wrap(p1, p2, *, radius: float, length: float, quadrant: str) -> ca.SX:
    """0/1: whether :func:`wrap_cylinder` wraps segment p1->p2 (cylinder frame, m): its code
    alone, without the arc and the multi-wrap tangency (which do not change it)."""
    code = wrap_cylinder(p1, p2, radius=radius, length=length, quadrant=quadrant,
                         single_wrap=True).code
    return code >= WRAPPED
