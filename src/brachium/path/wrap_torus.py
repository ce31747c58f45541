"""Wrapping of a straight segment over a torus, as OpenSim 4.6 ``WrapTorus`` does it.

Works in the torus's own frame (centre at the origin, symmetry axis z, tube centre circle of
radius ``outer_radius`` in z = 0, tube radius ``inner_radius``); all lengths in m. Returns CasADi
SX expressions, branch-free (``if_else``, fixed Newton iteration count).

OpenSim does not wrap over the torus surface. It finds a point on the tube's centre circle close to
the muscle line, puts an (effectively infinite) cylinder of radius ``inner_radius`` there, tangent
to the circle, constrained to its side facing the torus axis ("+x" in the cylinder frame), and
wraps the segment over that cylinder. So only a muscle that passes through the hole and presses on
the inner rim wraps. Reproduced:
* the closest-point search: OpenSim drives to zero, from u = 0 at either end of the line, a
  residual that is the derivative along the line of (rho - 2 R)^2 + z^2 -- a factor-2 slip makes it
  the stationary point w.r.t. a circle of radius 2 * outer_radius, not outer_radius. It runs
  MINPACK ``lmdif`` (1 unknown, 1 residual, tolerances 1e-4); we take a fixed number of Newton
  steps on the same residual from the same starts. Of the two passes it keeps the one nearer the
  true circle (radius ``outer_radius``), or the one on the constrained side of the torus's
  quadrant; none on that side means no wrap;
* the cylinder frame at the chosen circle point and the cylinder wrap itself (``wrap_cylinder``
  with quadrant "+x", length ``CYLINDER_LENGTH``, and OpenSim's single/multi-wrap behaviour);
* OpenSim's code: a torus reports "wrapped" (never "mandatory") whenever the search succeeds,
  whatever the cylinder did; the wrap takes effect only if the cylinder produced tangent points.

Departures from OpenSim:
* Where the cylinder does not wrap, OpenSim still reports "wrapped" but with no wrap points and the
  previous wrap's tangent points (state history); on a path with several candidate segments such a
  segment can then win OpenSim's least-length-change choice and suppress a genuine wrap on another
  segment. We report NO_WRAP there.
* Damped Newton instead of lmdif. Where the residual has a root near the start both find it to
  rounding. Where it has none (a line nearly along the torus axis), lmdif stalls at a local minimum
  of |residual| that depends on its trust-region history, and ours stalls elsewhere; the cylinder
  is then placed differently. Measured on MoBL-ARMS (11 tori, 300 random postures, neighbours of
  the wrap not moved by other wrap objects): 2758 wrapped samples, median length error 2e-14 m,
  42 above 1e-7 m and 15 above 1e-5 m (up to 6 cm, 5 of them not wrapped by us); with quadrants set
  to +-x/y/z, 112 of 1719 and 160 of 1222 above 1e-5 m. Emulating lmdif's 1-D iteration brings
  the unconstrained failures to 6 (scipy's MINPACK ``leastsq`` as a stand-in).
* Multi-wrap paths inherit ``wrap_cylinder``'s closed-form tangency: up to 1.9e-6 m in length.
"""

from __future__ import annotations

import casadi as ca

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

__all__ = ["SegmentWrap", "wrap_torus"]

CYLINDER_LENGTH = 10000.0
"""Length (m) of OpenSim's stand-in cylinder: effectively infinite."""
CYLINDER_QUADRANT = "+x"
"""The stand-in cylinder wraps on its side facing the torus axis."""
SEARCH_RADIUS_FACTOR = 2.0
"""OpenSim's closest-point residual is stationary w.r.t. a circle of this times outer_radius."""
NEWTON_ITERATIONS = 16
"""Fixed Newton steps of the closest-point search."""
STEP_HALVINGS = 4
"""Shortened Newton steps tried (step / 2, ..., step / 2**STEP_HALVINGS) when a full one fails."""


def _residual(u, c2, c3, c4, c5, k):
    """OpenSim's closest-point residual at u and its derivative."""
    rho = safe_sqrt(c4 * u**2 + 2 * c3 * u + c5)
    lin = c4 * u + c3
    return c2 + 2 * u - k * lin / rho, 2 - k * (c4 * rho**2 - lin**2) / rho**3


def _search(start, end, radius):
    """OpenSim's closest point on the line start->end, searched from u = 0 at start: Newton
    steps on the residual, each the longest of step / 2**j (j <= STEP_HALVINGS) that lowers
    |residual| (none: stay), so that like lmdif it descends |residual| and stalls where it has a
    local minimum instead of a root."""
    n = (end - start) / norm(end - start)
    coefficients = (
        2 * ca.dot(start, n),
        start[0] * n[0] + start[1] * n[1],
        n[0] ** 2 + n[1] ** 2,
        start[0] ** 2 + start[1] ** 2,
        2 * SEARCH_RADIUS_FACTOR * radius,
    )
    u = ca.SX(0)
    for _ in range(NEWTON_ITERATIONS):
        g, dg = _residual(u, *coefficients)
        step = -g / dg
        new = u
        for j in range(STEP_HALVINGS, -1, -1):
            trial = u + step / 2**j
            new = ca.if_else(ca.fabs(_residual(trial, *coefficients)[0]) < ca.fabs(g), trial, new)
        u = new
    a = start + u * n
    rho = norm(a[:2])
    distance = safe_sqrt(ca.sumsqr(a) + radius**2 - 2 * radius * rho)
    return a, distance


def _choose(a1, d1, a2, d2, axis, sign):
    """OpenSim's choice of the two search results; (point, found)."""
    nearer_first = d1 < d2
    if sign == 0:
        return ca.if_else(nearer_first, a1, a2), ca.SX(1)
    s1, s2 = on_side(a1[axis], sign), on_side(a2[axis], sign)
    first = ca.if_else(ca.logic_and(s1, s2), nearer_first, s1)
    return ca.if_else(first, a1, a2), ca.logic_or(s1, s2)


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
) -> SegmentWrap:
    """Wrap segment p1->p2 (3x1, torus frame, m) as OpenSim's WrapTorus does. ``single_wrap``:
    the path has only this wrap object (OpenSim then skips the cylinder's tangency iteration)."""
    axis, sign = QUADRANT_AXIS_SIGN[quadrant.lower()]
    p1, p2 = ca.SX(p1), ca.SX(p2)
    a1, d1 = _search(p1, p2, outer_radius)
    a2, d2 = _search(p2, p1, outer_radius)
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
