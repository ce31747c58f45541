"""Wrapping of a straight segment over an ellipsoid, as OpenSim 4.6 ``WrapEllipsoid`` does it.

Works in the ellipsoid's own frame (centre at the origin, semi-axes ``dimensions`` along x, y, z);
inputs and outputs in m. Internally, like OpenSim, everything is scaled by
factor = 3 / sum(dimensions). Returns CasADi SX expressions, branch-free (``if_else``).

Reproduced: the inside and segment-intersection tests, the choice of the wrapping plane through
P1, P2 and a surface point c1 (methods hybrid / midpoint / axial with OpenSim's blending of the
"Frans" axis point and the "fan" direction, the 0.3 boundary fade and the quadrant flip with its
blend toward 0), tangent points in that plane, the wrong-way (far side) check, and the arc length
as OpenSim's 1 mm central-projection polyline.

Departures from OpenSim (measured against OpenSim on arm26, see the report in the commit):
* Tangent points: OpenSim runs a damped least-squares iteration from the seed (stops at
  ssq <= 1e-8); we take the exact points in closed form (plane ∩ polar plane of P ∩ ellipsoid).
  Of the two, we take the one OpenSim's iteration goes to: its first ``LM_STEPS`` steps are
  emulated and the point nearer to where they end (in the ellipsoid's unit-sphere coordinates) is
  taken.
* Closest points (Eberly's problem): a fixed number of Newton steps on the rational form, started
  at a lower bound of the root so the iteration is monotone, instead of up to 64 steps on the
  polynomial.
* The fan: OpenSim sums 298 unit directions to the nearest surface point along the chord; we
  integrate that field with ``FAN_NODES`` Gauss-Legendre nodes placed around where it turns
  abruptly (see ``_fan_nodes``) and subtract the Riemann sum's end terms (``FAN_END_WEIGHTS``).
  Against OpenSim's 298-sample fan the direction differs by at most 2e-3 rad at arm26 (the sum's
  dependence on where its grid meets the abrupt turn, which the integral does not follow); the
  largest BIClong segment-length error vs OpenSim fell from 0.028 mm (32 midpoint samples) to
  0.0012 mm, at 2,300 instead of 4,700 SX operations (cse) for the whole wrap. Triaxial and oblate
  ellipsoids (not in arm26) split the nodes at the medial-disk plane and add the sum's share of
  the field's jump there (``TRIAXIAL_FAN_NODES``, ``_jump_term``).
* TRIlong (TRIlonghh): up to 0.023 mm, with any fan (also OpenSim's exact 298-sample one): OpenSim's
  tangent iteration stops short there (its r1 misses tangency by ~5e-3 in its residual, both
  points lie ~8e-3 off the plane through P1, P2 and our c1, scaled units): the first item.
* Method "axial": OpenSim seeds the tangent search with the chord's entry/exit points when the
  chord misses the axis plane; we always seed with c1.
* Arc length: OpenSim's polyline of int(chord/1 mm) chords between central projections at equal
  angle steps about a point of the plane; we take its two end chords as they are and its inner
  chords as the smooth arc less their chord deficit (Gauss-Legendre integrals), not chord by chord.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from .segment_wrap import (
    INSIDE_RADIUS,
    MANDATORY_WRAP,
    NO_WRAP,
    QUADRANT_AXIS_SIGN,
    SegmentWrap,
    norm,
    on_side,
    safe_acos,
    safe_sqrt,
    unit,
)

__all__ = ["SegmentWrap", "ellipsoid_code", "wrap_ellipsoid"]

SURFACE_TOLERANCE = 1e-4
"""OpenSim: |ellipsoid equation| below which a point counts as on the surface (inside test too)."""
MU_BLEND_MIN, MU_BLEND_MAX = 0.7073, 0.9
"""Direction cosines between which hybrid blends the Frans point (above) and the fan (below)."""
BOUNDARY_BLEND = 0.3
"""Fraction of the chord at each end over which the Frans weight fades out."""
SEG_LENGTH = 0.001
"""OpenSim's arc polyline step (m)."""
MAX_SEGMENTS = 499
FAN_NODES = 6
"""Gauss-Legendre nodes (closest-point solves) for the fan's integral (OpenSim sums 298 samples).
With the sinh substitution (spheroid), the fan direction's largest difference from the exact
integral at the arm26 BIClong / TRIlong postures: 4 -> 5e-3 / 2e-4, 6 -> 3e-4 / 3e-6,
8 -> 2e-5 / 2e-7; equally spaced nodes in t need hundreds for 1e-3. Even: the triaxial and
oblate case splits them half and half at the plane."""
TRIAXIAL_FAN_NODES = 12
"""Gauss-Legendre nodes (half each side of the medial-disk plane) for a triaxial or oblate fan.
With ``_jump_term``, the fan direction's difference from OpenSim's 298-sample sum on 160 random
chords over MoBL-ARMS's triaxial ellipsoids: median / 90th percentile / largest 1.5e-4 / 1.7e-3 /
1.9e-2 rad (6 nodes without the jump term: 5.7e-3 / 2.5e-2 / 8.5e-2)."""
JUMP_OFFSET = 1e-9
"""Either side of the medial-disk crossing (in t) at which the field's jump is measured."""
FAN_SPACING_INV = 300
"""OpenSim's fan samples lie at t = i/300."""
FAN_END_WEIGHTS = (0.5, 1.5)
"""Sum_{i=1..298} f(i/300) = 300 * integral - f(0)/2 - 3 f(1)/2 + O(f'/300) (trapezoid rule
without its end and second-to-last samples); f at the chord's ends is the surface normal there.
The sum nearly cancels, so these end terms matter: without them the fan direction differs from
OpenSim's by up to 0.12 rad at arm26 (BIClong), with them by 2e-3 rad, the part of the 298-sample
sum that depends on where its grid falls against the field's abrupt turn."""
FAN_TINY = 1e-12
"""Keeps the fan finite: node placement (chord parallel to the axis or plane, chord through the
axis), zero directions, and closest-point solves for points exactly on the medial set."""
PLANE_BOUND = 1e3
"""Stands in for -infinity in the Newton start bound for a skipped axis (scaled units, a ~ 1)."""
NEWTON_STEPS = 3
"""Newton steps per closest-point solve; 3 gives the same lengths as 40 (to 1e-7 m) on arm26."""
ARC_NODES = 8
"""Gauss-Legendre nodes for the arc length and the chord deficit of OpenSim's polyline (6,000
random segments: 8 and 12 nodes give the same departures from OpenSim, 6 nodes 25 % more)."""
LM_STEPS = 1
"""Steps of OpenSim's tangent search emulated to tell its two end points apart: on 6,846 random
tangent searches (ellipsoids of 4 shapes, all quadrants) the chosen point agrees with a replica of
OpenSim's search at 6,837 (2 steps: 6,841, at 1,500 more instructions per wrap; the point nearer
the seed: 6,809). On MoBL-ARMS 1 and 2 steps give the same lengths."""
LM_DAMPING = 0.01
LM_DOUBLINGS = 8


def _select(index_conditions, options):
    """options[i] where the i-th condition holds (first true wins; last = default)."""
    out = options[-1]
    for cond, opt in reversed(list(zip(index_conditions, options[:-1], strict=True))):
        out = ca.if_else(cond, opt, out)
    return out


def _argmax3(v):
    """Conditions 'index 0', 'index 1' for OpenSim's argmax (first maximum wins, strict >)."""
    is0 = ca.logic_and(v[0] >= v[1], v[0] >= v[2])
    is1 = ca.logic_and(ca.logic_not(is0), v[1] >= v[2])
    return is0, is1


def _closest(u, a, skip=(0, 0, 0)):
    """Closest point of the ellipsoid sum((x/a)^2) = 1 (scaled semi-axes a) to point u; with
    ``skip`` (0/1 per axis) set on the axis normal to a coordinate plane holding u, the closest
    point within that plane.

    Newton on F(t) = sum((a_i u_i / (t + a_i^2))^2) - 1, which is convex and decreasing for
    t > -min(a_i^2); started at the lower bound max(a_i |u_i| - a_i^2), the steps rise monotonically
    to the root. x_i = a_i^2 u_i / (t + a_i^2). ``FAN_TINY`` keeps it finite where u lies exactly
    on the medial set (there the bound is a pole) or at the centre."""
    bounds = [ca.if_else(skip[i], -PLANE_BOUND, a[i] * ca.fabs(u[i]) - a[i] ** 2) for i in range(3)]
    t = FAN_TINY + ca.fmax(ca.fmax(bounds[0], bounds[1]), bounds[2])
    a2 = [ai**2 for ai in a]
    for _ in range(NEWTON_STEPS):
        w = [a[i] * u[i] / (t + a2[i]) for i in range(3)]
        f = w[0] ** 2 + w[1] ** 2 + w[2] ** 2 - 1
        df = -2 * (w[0] ** 2 / (t + a2[0]) + w[1] ** 2 / (t + a2[1]) + w[2] ** 2 / (t + a2[2]))
        df = ca.fmin(df, -FAN_TINY)
        t = t - f / df
    return ca.vertcat(*[a2[i] * u[i] / (t + a2[i]) for i in range(3)])


def _frans(r1, e, a, axis_conds):
    """OpenSim's axial ('Frans') point: the chord crosses the plane x_b = 0 at sv;
    c1 = closest point to sv within that plane. Returns (c1, t_b)."""
    sv_t = []
    for i in range(3):
        t = -r1[i] / e[i]
        sv = r1 + t * e
        sv_t.append((ca.vertcat(*[0 if j == i else sv[j] for j in range(3)]), t))
    sv = _select(axis_conds, [s for s, _ in sv_t])
    t_b = _select(axis_conds, [t for _, t in sv_t])
    is0, is1 = axis_conds
    skip = (is0, ca.logic_and(ca.logic_not(is0), is1), ca.logic_not(ca.logic_or(is0, is1)))
    return _closest(sv, a, skip), t_b


def _unit_or_zero(v):
    """v / |v|, or about 0 (OpenSim: exactly 0) where |v| is below FAN_TINY."""
    return v / ca.fmax(norm(v), FAN_TINY)


def _fan_nodes(r1, e, a):
    """Quadrature nodes t_k in [0, 1] and weights w_k (sum w_k f(t_k) ~ integral of f over t)
    for the fan's direction field along the chord r1 + t e, placed around where it is not smooth.

    The field turns abruptly where the chord passes the ellipsoid's medial set. Spheroid with a
    distinct long axis (or sphere): that set is a piece of the axis (the centre), and the field's
    part across the axis turns by about pi over a width delta = (chord's distance from the axis) /
    (chord's speed across it) around the closest approach t*; t = t* + delta sinh(u) makes it smooth
    in u, and Gauss-Legendre in u integrates it. Otherwise the set is a disk in the plane normal to
    the smallest axis, across which the field jumps: Gauss-Legendre on each side of the crossing."""
    gl_x, gl_w = np.polynomial.legendre.leggauss(FAN_NODES)
    if not _has_medial_disk(a):
        axis = a.index(max(a))
        across = [i for i in range(3) if len(set(a)) == 1 or i != axis]
        q1 = ca.vertcat(*[r1[i] for i in across])
        qe = ca.vertcat(*[e[i] for i in across])
        qq = ca.fmax(ca.dot(qe, qe), FAN_TINY)
        t_star = ca.fmax(-1, ca.fmin(2, -ca.dot(q1, qe) / qq))
        delta = ca.fmax(FAN_TINY, norm(q1 + t_star * qe) / ca.sqrt(qq))
        u0, u1 = ca.asinh(-t_star / delta), ca.asinh((1 - t_star) / delta)
        us = [0.5 * (u0 + u1) + 0.5 * (u1 - u0) * x for x in gl_x]
        ts = [t_star + delta * ca.sinh(u) for u in us]
        ws = [0.5 * (u1 - u0) * w * delta * ca.cosh(u) for u, w in zip(us, gl_w, strict=True)]
        return ts, ws
    t_c = _plane_crossing(r1, e, a)
    half_x, half_w = np.polynomial.legendre.leggauss(TRIAXIAL_FAN_NODES // 2)
    ts = [0.5 * t_c * (1 + x) for x in half_x] + [t_c + 0.5 * (1 - t_c) * (1 + x) for x in half_x]
    ws = [0.5 * t_c * w for w in half_w] + [0.5 * (1 - t_c) * w for w in half_w]
    return ts, ws


def _has_medial_disk(a) -> bool:
    """Triaxial or oblate: the medial set is a disk (prolate or sphere: a piece of the axis)."""
    return not (len(set(a)) == 1 or (len(set(a)) == 2 and a.count(max(a)) == 1))


def _plane_crossing(r1, e, a):
    """Where (t in [0, 1]) the chord r1 + t e crosses the plane normal to the smallest axis (the
    plane of a triaxial or oblate ellipsoid's medial disk)."""
    k = a.index(min(a))
    return ca.if_else(ca.fabs(e[k]) > FAN_TINY, ca.fmax(0, ca.fmin(1, -r1[k] / e[k])), 0.5)


def _blade(x, a):
    """The fan's unit direction from x to its nearest surface point."""
    return _unit_or_zero(_closest(x, a) - x)


def _fan(r1, e, a):
    """OpenSim's unit fan direction: the sum over i = 1..298 of the unit directions from
    x_i = r1 + (i/300) e to their nearest surface points, from the integral of that field (see
    ``FAN_NODES``) less the Riemann sum's end terms (see ``FAN_END_WEIGHTS``) and, where the
    field jumps (across a medial disk), plus the sum's share of the jump (see ``_jump_term``)."""
    vsum = ca.SX.zeros(3)
    for t, w in zip(*_fan_nodes(r1, e, a), strict=True):
        vsum += w * _blade(r1 + t * e, a)
    normals = [unit(_scaled(r, a)) for r in (r1, r1 + e)]
    w1, w2 = FAN_END_WEIGHTS
    total = FAN_SPACING_INV * vsum - w1 * normals[0] - w2 * normals[1]
    if _has_medial_disk(a):
        total += _jump_term(r1, e, a)
    return _unit_or_zero(total)


def _jump_term(r1, e, a):
    """Sum minus integral at a jump of the field at t_c (where the chord crosses the medial
    disk): samples at i/300 past t_c take the far value, so the sum exceeds 300 * integral by
    (f(t_c+) - f(t_c-)) (frac(300 t_c) - 1/2). Zero where the chord passes outside the disk (no
    jump). It makes OpenSim's fan a sawtooth in t_c, which this follows."""
    t_c = _plane_crossing(r1, e, a)
    inside = ca.logic_and(t_c > JUMP_OFFSET, t_c < 1 - JUMP_OFFSET)
    jump = _blade(r1 + (t_c + JUMP_OFFSET) * e, a) - _blade(r1 + (t_c - JUMP_OFFSET) * e, a)
    grid = FAN_SPACING_INV * t_c
    return ca.if_else(inside, jump * (grid - ca.floor(grid) - 0.5), ca.DM.zeros(3))


def _plane_point(p1, p2, r1, r2, a, method, axis, sign):
    """OpenSim's surface point c1 through which the wrapping plane passes, and the seed for the
    tangent points (scaled coordinates)."""
    e = r2 - r1
    mu = ca.fabs(unit(p1 - p2))
    axis_conds = _argmax3(mu)
    mu_b = _select(axis_conds, [mu[0], mu[1], mu[2]])
    mid = r1 + 0.5 * e
    if method == "midpoint":
        c1 = _closest(mid, a)
        fan_weight = None
    else:
        c1_frans, t_b = _frans(r1, e, a, axis_conds)
        if method == "axial":
            c1 = c1_frans
            fan_weight = None
        else:
            fade = ca.if_else(
                ca.logic_or(t_b < 0, t_b > 1), 0, ca.fmin(1, ca.fmin(t_b, 1 - t_b) / BOUNDARY_BLEND)
            )
            mu_b = ca.if_else(
                mu_b > MU_BLEND_MIN, MU_BLEND_MIN + fade * (mu_b - MU_BLEND_MIN), mu_b
            )
            tt = ca.fmax(0, ca.fmin(1, (mu_b - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN)))
            cf = _closest(mid + _fan(r1, e, a), a)
            c1 = _closest(tt * c1_frans + (1 - tt) * cf, a)
            fan_weight = ca.if_else(mu_b < MU_BLEND_MAX, 1 - tt, -math.inf)
    seed = c1
    if sign != 0:
        flip = ca.logic_not(on_side(c1[axis], sign))
        flipped = ca.vertcat(*[-c1[i] if i == axis else c1[i] for i in range(3)])
        seed = ca.if_else(flip, flipped, c1)
        fw_default = ca.fmin(1, 1 - (mu_b - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN))
        fw = (
            fw_default
            if fan_weight is None
            else ca.if_else(fan_weight == -math.inf, fw_default, fan_weight)
        )
        damped = ca.vertcat(*[flipped[i] * (1 - fw) if i == axis else flipped[i] for i in range(3)])
        c1 = ca.if_else(flip, ca.if_else(fw > 0, _closest(damped, a), flipped), c1)
    return c1, seed


def _scaled(x, a):
    """x_i / a_i^2: half the gradient of the ellipsoid's equation at x."""
    return ca.vertcat(*[x[i] / a[i] ** 2 for i in range(3)])


def _residual_ssq(r, d, p, n, h, a):
    """Squared residual of OpenSim's tangent-point system: r in the plane n.x = h, on the
    ellipsoid, and the plane g.x + d = 0 (g = 2 r / a^2) tangent at r and through p."""
    g = 2 * _scaled(r, a)
    e = ca.vertcat(ca.dot(n, r) - h, sum((r[i] / a[i]) ** 2 for i in range(3)) - 1,
                   ca.dot(g, r) + d, ca.dot(g, p) + d)
    return ca.sumsqr(e), e


def _ray_ssq(e, r, dr, dd, p, n, a, distances):
    """:func:`_residual_ssq` at (r + s dr, d + s dd) for each s in ``distances``, ``e`` its
    residual at s = 0: each residual is a polynomial of degree <= 2 in s (the same values in
    less than half the instructions)."""
    wide = _scaled(dr, a)
    along, across, toward = ca.dot(wide, r), ca.dot(wide, dr), ca.dot(wide, p)
    terms = [(e[0], ca.dot(n, dr), 0), (e[1], 2 * along, across),
             (e[2], 4 * along + dd, 2 * across), (e[3], 2 * toward + dd, 0)]
    return [sum((c0 + s * (c1 + s * c2)) ** 2 for c0, c1, c2 in terms) for s in distances]


def _spd_solve(m, b):
    """x with m x = b, m symmetric positive definite (SX), by Cholesky (CasADi's symbolic
    solve, a QR, takes 222 instructions for a 4 x 4 system, this 96)."""
    size = m.shape[0]
    low = [[None] * size for _ in range(size)]
    for j in range(size):
        low[j][j] = ca.sqrt(m[j, j] - sum(low[j][k] ** 2 for k in range(j)))
        for i in range(j + 1, size):
            low[i][j] = (m[i, j] - sum(low[i][k] * low[j][k] for k in range(j))) / low[j][j]
    y = []
    for i in range(size):
        y.append((b[i] - sum(low[i][k] * y[k] for k in range(i))) / low[i][i])
    x = [None] * size
    for i in reversed(range(size)):
        x[i] = (y[i] - sum(low[k][i] * x[k] for k in range(i + 1, size))) / low[i][i]
    return ca.vertcat(*x)


def _descend(p, n, h, a, seed):
    """Where OpenSim's damped least-squares tangent search has got to after LM_STEPS steps from
    ``seed``: the same Levenberg-Marquardt step (damping 0.01, divided by 8 each step; step / 16,
    doubled while the residual falls). Only used to tell which of the two tangent points that
    search ends at."""
    r = seed
    d = -2 * ca.dot(_scaled(r, a), r)
    damping = LM_DAMPING
    for _ in range(LM_STEPS):
        _, e = _residual_ssq(r, d, p, n, h, a)
        g = _scaled(r, a)
        jac_t = ca.horzcat(n, 2 * g, 4 * g, 2 * _scaled(p, a))
        jac_t = ca.vertcat(jac_t, ca.DM([[0, 0, 1, 1]]))
        normal = jac_t @ jac_t.T
        normal = normal + ca.diag(ca.diag(normal)) * damping
        pcos = ca.dot(unit(p - r), unit(p))
        scale = ca.if_else(pcos > 0.1, 1 - pcos**100, 1)
        step = scale * _spd_solve(normal, -jac_t @ e) / 16
        ssq = _ray_ssq(e, r, step[:3], step[3], p, n, a,
                       [2**k - 1 for k in range(1, LM_DOUBLINGS + 1)])
        factor, going = ca.DM(1), ca.DM(1)
        for k in range(1, LM_DOUBLINGS):
            going = going * (ssq[k] <= ssq[k - 1])
            factor = ca.if_else(going, 2 ** (k + 1) - 1, factor)
        r, d = r + factor * step[:3], d + factor * step[3]
        damping = damping / 8
    return r


def _tangent_point(p, pe, n, h, a, seed):
    """Point of the ellipsoid in plane n.x = h whose tangent plane contains p: of the two, the one
    OpenSim's search from ``seed`` reaches (nearer, in the ellipsoid's unit-sphere coordinates,
    to where ``_descend`` has got)."""
    g = _scaled(p, a)
    w = ca.cross(n, g)
    nn, ng, gg = ca.dot(n, n), ca.dot(n, g), ca.dot(g, g)
    det = nn * gg - ng**2
    x0 = ((h * gg - ng) * n + (nn - h * ng) * g) / det
    ws = ca.vertcat(*[w[i] / a[i] for i in range(3)])
    xs = ca.vertcat(*[x0[i] / a[i] for i in range(3)])
    qa, qb, qc = ca.dot(ws, ws), 2 * ca.dot(ws, xs), ca.dot(xs, xs) - 1
    root = safe_sqrt(qb**2 - 4 * qa * qc)
    reached = _descend(p, n, h, a, seed)
    rs = ca.vertcat(*[reached[i] / a[i] for i in range(3)])
    side = ca.if_else(ca.dot(rs - xs, ws) + qb / 2 > 0, 1, -1)   # of the roots' midpoint
    r = x0 + ((-qb + side * root) / (2 * qa)) * w
    return ca.if_else(ca.fabs(pe) < SURFACE_TOLERANCE, p, r)


def _arc_points(a0, ar1, vy, a, phis):
    """Central projections from a0 onto the ellipsoid in directions cos(phi) ar1 + sin(phi) vy."""
    a0s = ca.vertcat(*[a0[i] / a[i] for i in range(3)])
    pts = []
    for phi in phis:
        d = ca.cos(phi) * ar1 + ca.sin(phi) * vy
        pts.append(a0 + _projection_distance(a0s, ca.vertcat(*[d[i] / a[i] for i in range(3)]))
                   * d)
    return pts


def _projection_distance(big_a, u):
    """s with |big_a + s u| = 1, the far root (unit-sphere coordinates): how far along u the
    central projection from big_a meets the surface."""
    uu, au = ca.dot(u, u), ca.dot(big_a, u)
    return (-au + safe_sqrt(au**2 - uu * (ca.dot(big_a, big_a) - 1))) / uu


def _arc(r1, r2, n, h, p1, p2, a, factor, constrained):
    """OpenSim's surface length r1 -> r2 in the plane n.x = h (physical units)."""
    chord = norm(r1 - r2) / factor
    nseg = ca.fmin(MAX_SEGMENTS, ca.fmax(1, ca.floor(chord / SEG_LENGTH)))
    is0, is1 = _argmax3(ca.fabs(n))
    a0 = _select(
        (is0, is1),
        [ca.vertcat(h / n[0], 0, 0), ca.vertcat(0, h / n[1], 0), ca.vertcat(0, 0, h / n[2])],
    )
    ar1, ar2 = unit(r1 - a0), unit(r2 - a0)
    phi0 = safe_acos(ca.dot(ar1, ar2))
    vy = ca.cross(unit(ca.cross(ar1, ar2)), ar1)
    span = phi0
    if constrained:
        w1, w2 = _arc_points(a0, ar1, vy, a, [phi0 / nseg, phi0 * (nseg - 1) / nseg])
        wrong = ca.logic_or(ca.dot(p1 - r1, w1 - r1) > 0, ca.dot(p2 - r2, w2 - r2) > 0)
        far = ca.logic_and(nseg >= 2, wrong)
        span = ca.if_else(far, phi0 - 2 * math.pi, phi0)
    polyline = _polyline_length(r1, r2, a0, ar1, vy, a, span, nseg)
    return ca.if_else(chord < SEG_LENGTH, chord, polyline / factor)


def _polyline_length(r1, r2, a0, ar1, vy, a, span, nseg):
    """Length of OpenSim's polyline r1, P(d), ..., P((n-1) d), r2 (n = ``nseg`` chords, P the
    central projections at angle steps d = span / n). The end chords are taken as they are (r1 or
    r2 may lie on the other branch of the projection, where OpenSim's polyline jumps); the inner
    chords as the smooth arc minus the chord deficit, each chord falling short of its arc by
    |P' x P''|^2 d^3 / (24 |P'|^3), both integrals by Gauss-Legendre (``ARC_NODES``)."""
    step = span / nseg
    start, stop = step, span - step
    nodes, weights = np.polynomial.legendre.leggauss(ARC_NODES)
    arc, deficit = 0, 0
    for x, w in zip(nodes, weights, strict=True):
        speed, bend = _arc_rates(a0, ar1, vy, a, start + (stop - start) * (1 + x) / 2)
        arc, deficit = arc + w * speed, deficit + w * bend
    half = ca.fabs(stop - start) / 2
    first, last = _arc_points(a0, ar1, vy, a, [step, span - step])
    inner = half * arc - step**2 * half * deficit / 24
    ends = norm(first - r1) + norm(r2 - last)
    return ca.if_else(nseg < 2, norm(r2 - r1), ends + inner)


def _arc_rates(a0, ar1, vy, a, phi):
    """(|P'|, |P' x P''|^2 / |P'|^3) of the central projection P(phi) = a0 + s(phi) d(phi),
    d = cos(phi) ar1 + sin(phi) vy (ar1, vy orthonormal in the plane).

    With d' = (-sin, cos) and d'' = -d, P' = s' d + s d' and P'' = (s'' - s) d + 2 s' d', so
    |P'|^2 = s'^2 + s^2 and |P' x P''| = |2 s'^2 - s (s'' - s)|. s, s', s'' follow from the
    surface equation |X|^2 = 1 of the point X = A + s u in unit-sphere coordinates (A = a0 / a,
    u = d / a): X.X' = 0 and X.X'' + |X'|^2 = 0."""
    cos_phi, sin_phi = ca.cos(phi), ca.sin(phi)
    big_a = ca.vertcat(*[a0[i] / a[i] for i in range(3)])
    u = ca.vertcat(*[(cos_phi * ar1[i] + sin_phi * vy[i]) / a[i] for i in range(3)])
    du = ca.vertcat(*[(cos_phi * vy[i] - sin_phi * ar1[i]) / a[i] for i in range(3)])
    uu, au, udu = ca.dot(u, u), ca.dot(big_a, u), ca.dot(u, du)
    s = _projection_distance(big_a, u)
    xu, xdu = au + s * uu, ca.dot(big_a, du) + s * udu
    s1 = -s * xdu / xu
    moving = s1**2 * uu + 2 * s1 * s * udu + s**2 * ca.dot(du, du)          # |X'|^2
    s2 = (s * xu - moving - 2 * s1 * xdu) / xu
    speed = ca.sqrt(s1**2 + s**2)
    return speed, (2 * s1**2 - s * (s2 - s)) ** 2 / speed**3


def _intersection(p1, p2, a):
    """OpenSim's wrap code for segment p1-p2 (scaled coordinates), the points' ellipsoid
    equation values, and where the segment line enters and leaves the ellipsoid."""
    p1e = sum((p1[i] / a[i]) ** 2 for i in range(3)) - 1
    p2e = sum((p2[i] / a[i]) ** 2 for i in range(3)) - 1
    inside = ca.logic_or(p1e < -SURFACE_TOLERANCE, p2e < -SURFACE_TOLERANCE)
    same_dir = ca.fabs(ca.dot(unit(p1), unit(p2)) - 1) < SURFACE_TOLERANCE
    d = p1 - p2
    f1 = ca.vertcat(*[d[i] / a[i] for i in range(3)])
    f2 = ca.vertcat(*[p2[i] / a[i] for i in range(3)])
    qa, qb, qc = ca.dot(f1, f1), 2 * ca.dot(f1, f2), ca.dot(f2, f2) - 1
    disc = qb**2 - 4 * qa * qc
    root = safe_sqrt(disc)
    l1, l2 = (-qb + root) / (2 * qa), (-qb - root) / (2 * qa)
    crosses = ca.logic_and(
        disc >= 0, ca.logic_and(ca.logic_and(l1 > 0, l1 < 1), ca.logic_and(l2 > 0, l2 < 1))
    )
    code = ca.if_else(
        inside,
        INSIDE_RADIUS,
        ca.if_else(ca.logic_and(crosses, ca.logic_not(same_dir)), MANDATORY_WRAP, NO_WRAP),
    )
    return code, p1e, p2e, p2 + l1 * d, p2 + l2 * d


def ellipsoid_code(p1, p2, *, dimensions: tuple[float, float, float]) -> ca.SX:
    """Only OpenSim's wrap code for p1->p2 (ellipsoid frame, m): cheap, for choosing the segment.

    An ellipsoid never returns 'wrapped' (2): it wraps exactly the segments that cross it."""
    factor = 3 / sum(dimensions)
    a = [factor * d for d in dimensions]
    return _intersection(factor * ca.SX(p1), factor * ca.SX(p2), a)[0]


def wrap_ellipsoid(
    p1, p2, *, dimensions: tuple[float, float, float], quadrant: str, method: str
) -> SegmentWrap:
    """Wrap segment p1->p2 (3x1, ellipsoid frame, m) as OpenSim's WrapEllipsoid does."""
    axis, sign = QUADRANT_AXIS_SIGN[quadrant]
    method = method.lower()
    factor = 3 / sum(dimensions)
    a = [factor * d for d in dimensions]
    p1, p2 = factor * ca.SX(p1), factor * ca.SX(p2)
    code, p1e, p2e, e1, e2 = _intersection(p1, p2, a)
    c1, seed = _plane_point(p1, p2, e1, e2, a, method, axis, sign)
    n = unit(ca.cross(p1 - p2, p1 - c1))
    h = ca.dot(n, c1)
    r1 = _tangent_point(p1, p1e, n, h, a, seed)
    r2 = _tangent_point(p2, p2e, n, h, a, seed)
    arc = _arc(r1, r2, n, h, p1, p2, a, factor, sign != 0)
    return SegmentWrap(code=code, r1=r1 / factor, r2=r2 / factor, arc_length=arc)
