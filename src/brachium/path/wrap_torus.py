"""Wrapping of a straight segment over a torus, as OpenSim 4.6 ``WrapTorus`` does it.

Works in the torus's own frame (centre at the origin, symmetry axis z, tube centre circle of
radius ``outer_radius`` in z = 0, tube radius ``inner_radius``); all lengths in m. Returns CasADi
SX expressions, branch-free (``if_else``, fixed iteration counts).

OpenSim does not wrap over the torus surface. It finds a point on the tube's centre circle close to
the muscle line, puts an (effectively infinite) cylinder of radius ``inner_radius`` there, tangent
to the circle, constrained to its side facing the torus axis ("+x" in the cylinder frame), and
wraps the segment over that cylinder. So only a muscle that passes through the hole and presses on
the inner rim wraps. Reproduced:
* the closest-point search: OpenSim drives to zero, from u = 0 at either end of the line, a
  residual that is the derivative along the line of (rho - 2 R)^2 + z^2 -- a factor-2 slip makes it
  the stationary point w.r.t. a circle of radius 2 * outer_radius, not outer_radius. It runs
  MINPACK ``lmdif`` (1 unknown, 1 residual, tolerances 1e-4, step bound 0.2), and so do we
  (``lmdif.lmdif_1d``, step for step): where the residual has no root near the start, lmdif stops
  near a minimum of |residual| that depends on its trust-region history. Of the two passes it
  keeps the one nearer the true circle (radius ``outer_radius``), or the one on the constrained
  side of the torus's quadrant; none on that side means no wrap. For moment arms the search
  results are differentiated implicitly, from R dR/du = 0 where they stop (``search_conditions``,
  :mod:`.implicit`), not through lmdif's iteration;
* the cylinder frame at the chosen circle point and the cylinder wrap itself (``wrap_cylinder``
  with quadrant "+x", length ``CYLINDER_LENGTH``, and OpenSim's single/multi-wrap behaviour);
* OpenSim's code: a torus reports "wrapped" (never "mandatory") whenever the search succeeds,
  whatever the cylinder did; the wrap takes effect only if the cylinder produced tangent points.

Departures from OpenSim:
* Where the cylinder does not wrap, OpenSim still reports "wrapped" but with no wrap points and the
  previous wrap's tangent points (state history); on a path with several candidate segments such a
  segment can then win OpenSim's least-length-change choice and suppress a genuine wrap on another
  segment. We report NO_WRAP there.
* Measured (tests/validation/test_torus_segments.py, 4,000 random segments through and past 40
  tori in every quadrant, against OpenSim run live): all unconstrained and all but 1 of 3,400
  constrained lengths within 0.1 mm (that one 0.21 mm). With damped Newton steps in place of
  lmdif, 97.5 % and 98.9 % (up to 11 mm).
* Multi-wrap paths inherit ``wrap_cylinder``'s closed-form tangency: up to 1.9e-6 m in length.
"""

from __future__ import annotations

import casadi as ca

from .lmdif import lmdif_1d
from .segment_wrap import (
    NO_WRAP,
    QUADRANT_AXIS_SIGN,
    WRAPPED,
    SegmentWrap,
    norm,
    on_side,
    safe_sqrt,
)
from .wrap_cylinder import wrap_cylinder

__all__ = ["SegmentWrap", "chosen_search_condition", "search_conditions", "searches",
           "wrap_torus"]

CYLINDER_LENGTH = 10000.0
"""Length (m) of OpenSim's stand-in cylinder: effectively infinite."""
CYLINDER_QUADRANT = "+x"
"""The stand-in cylinder wraps on its side facing the torus axis."""
SEARCH_RADIUS_FACTOR = 2.0
"""OpenSim's closest-point residual is stationary w.r.t. a circle of this times outer_radius."""
SEARCH_TOLERANCE = 1e-4
"""lmdif's ftol and xtol in OpenSim's closest-point search."""
SEARCH_STEP_FACTOR = 0.2
"""lmdif's initial step bound in OpenSim's closest-point search."""


def _line(start, end, radius):
    """The unit direction start->end and OpenSim's closest-point residual along that line, of
    u (m from start): the derivative in u of (rho - 2 radius)^2 + z^2 (the factor-2 slip)."""
    n = (end - start) / norm(end - start)
    c2, c3 = 2 * ca.dot(start, n), start[0] * n[0] + start[1] * n[1]
    c4, c5 = n[0] ** 2 + n[1] ** 2, start[0] ** 2 + start[1] ** 2
    k = 2 * SEARCH_RADIUS_FACTOR * radius

    def residual(u):
        return c2 + 2 * u - k * (c4 * u + c3) / safe_sqrt(c4 * u**2 + 2 * c3 * u + c5)

    return n, residual


def searches(p1, p2, *, outer_radius: float) -> ca.SX:
    """Where OpenSim's two closest-point searches stop (2x1, m along the line): lmdif on the
    residual from u = 0 at p1 towards p2, and at p2 towards p1 (where the residual has no root
    near the start, lmdif stops near a minimum of |residual|, and only the same iteration stops
    at the same place)."""
    ends = ((p1, p2), (p2, p1))
    return ca.vertcat(*[lmdif_1d(_line(a, b, outer_radius)[1], 0.0, ftol=SEARCH_TOLERANCE,
                                 xtol=SEARCH_TOLERANCE, factor=SEARCH_STEP_FACTOR)
                        for a, b in ends])


def search_conditions(p1, p2, along, *, outer_radius: float) -> tuple[ca.SX, ca.SX]:
    """What holds where the two searches stop, evaluated at ``along`` (2x1, m): R dR/du = 0
    (m; R the residual: zero at a root of R and at a minimum of |R|, where lmdif stops), and
    the slopes d/du of those (dimensionless)."""
    u = ca.SX.sym("u")
    conditions, slopes = [], []
    for k, (a, b) in enumerate(((p1, p2), (p2, p1))):
        residual = _line(a, b, outer_radius)[1](u)
        condition = residual * ca.jacobian(residual, u)
        conditions.append(ca.substitute(condition, u, along[k]))
        slopes.append(ca.substitute(ca.jacobian(condition, u), u, along[k]))
    return ca.vertcat(*conditions), ca.vertcat(*slopes)


def _closest(start, end, u, radius):
    """The search's point u along start->end and its distance from the true centre circle."""
    a = start + u * _line(start, end, radius)[0]
    rho = norm(a[:2])
    return a, safe_sqrt(ca.sumsqr(a) + radius**2 - 2 * radius * rho)


def _choose(a1, d1, a2, d2, axis, sign):
    """OpenSim's choice of the two search results; (point, found)."""
    first, found = _first_chosen(a1, d1, a2, d2, axis, sign)
    return ca.if_else(first, a1, a2), found


def _first_chosen(a1, d1, a2, d2, axis, sign):
    """(0/1 whether OpenSim keeps the first search's result, 0/1 whether it keeps one)."""
    nearer_first = d1 < d2
    if sign == 0:
        return nearer_first, ca.SX(1)
    s1, s2 = on_side(a1[axis], sign), on_side(a2[axis], sign)
    return ca.if_else(ca.logic_and(s1, s2), nearer_first, s1), ca.logic_or(s1, s2)


def chosen_search_condition(p1, p2, *, outer_radius: float, quadrant: str) -> ca.SX:
    """R dR/du (m) of the closest-point search whose result OpenSim keeps for segment p1->p2
    (torus frame): zero where lmdif stopped at a root of its residual R or a minimum of |R|;
    larger where it stalled short of both."""
    axis, sign = QUADRANT_AXIS_SIGN[quadrant.lower()]
    along = searches(p1, p2, outer_radius=outer_radius)
    a1, d1 = _closest(p1, p2, along[0], outer_radius)
    a2, d2 = _closest(p2, p1, along[1], outer_radius)
    first, _ = _first_chosen(a1, d1, a2, d2, axis, sign)
    conditions, _ = search_conditions(p1, p2, along, outer_radius=outer_radius)
    return ca.if_else(first, conditions[0], conditions[1])


def _cylinder_rotation(a):
    """Rows: the stand-in cylinder's axes in the torus frame (x towards the torus axis, y = -z)."""
    x = -ca.vertcat(a[0], a[1], 0) / norm(a[:2])
    return ca.vertcat(
        ca.horzcat(x[0], x[1], 0), ca.horzcat(0, 0, -1), ca.horzcat(-x[1], x[0], 0)
    )


def wrap_torus(
    p1,
    p2,
    *,
    inner_radius: float,
    outer_radius: float,
    quadrant: str,
    single_wrap: bool = False,
    along=None,
) -> SegmentWrap:
    """Wrap segment p1->p2 (3x1, torus frame, m) as OpenSim's WrapTorus does. ``single_wrap``:
    the path has only this wrap object (OpenSim then skips the cylinder's tangency iteration).
    ``along``: where the two closest-point searches stopped (2x1, m; default :func:`searches`)."""
    axis, sign = QUADRANT_AXIS_SIGN[quadrant.lower()]
    p1, p2 = ca.SX(p1), ca.SX(p2)
    if along is None:
        along = searches(p1, p2, outer_radius=outer_radius)
    a1, d1 = _closest(p1, p2, along[0], outer_radius)
    a2, d2 = _closest(p2, p1, along[1], outer_radius)
    a, found = _choose(a1, d1, a2, d2, axis, sign)
    rot = _cylinder_rotation(a)
    shift = ca.vertcat(outer_radius, 0, 0)
    cyl = wrap_cylinder(
        rot @ p1 + shift,
        rot @ p2 + shift,
        radius=inner_radius,
        length=CYLINDER_LENGTH,
        quadrant=CYLINDER_QUADRANT,
        single_wrap=single_wrap,
    )
    code = ca.if_else(ca.logic_and(found, cyl.code >= WRAPPED), WRAPPED, NO_WRAP)
    r1 = rot.T @ (cyl.r1 - shift)
    r2 = rot.T @ (cyl.r2 - shift)
    return SegmentWrap(code=code, r1=r1, r2=r2, arc_length=cyl.arc_length)
