"""Smooth muscle paths: the shortest path through a muscle's points around its wrap surfaces.

A path is a string pulled tight between its points (fixed, conditional and moving path points)
that may not enter its wrap surfaces (cylinder, ellipsoid, sphere, torus, each a solid in its
own frame). Each straight segment that a wrap may act on (the wrap's range) is a chain of free
nodes; the nodes minimise the discrete energy ½ Σ |x_{k+1} − x_k|² (among paths with that many
nodes its minimiser is the shortest, evenly spaced) plus a stiff penalty κ/3 · depth³ on each
node inside a surface. The energy is twice differentiable, so the minimiser, and the length
through it, are smooth functions of the coordinates wherever the minimiser is unique; the moment
arms are the length's exact derivative, by implicit differentiation
(:mod:`brachium.analysis.smooth_geometry` solves and differentiates).

How it departs from OpenSim's wrapping:
* Every node of a wrap's range feels the wrap: no choice of one segment per wrap, no passes.
* A surface pushes a path only where the path would run through it, to the side where its
  straight line passes the surface's centre (or axis). Engagement and lift-off are tangent.
* A quadrant lets a surface push a segment only if the segment's straight line passes the
  centre on that side, fading across a narrow band about the dividing plane. A path on the other
  side passes unwrapped, as in OpenSim's optional wraps; it is never forced round the allowed
  side, so there are no long ways, and none of OpenSim's "mandatory" wraps either.
* A surface does not wrap a segment with an end inside it (as OpenSim); an end on another body
  fades the surface out as it comes within FADE of it.
* A torus is a ring the path is threaded through (:func:`_threaded`).

This module builds the symbolic parts, per muscle: the chains, the first guess, the energy with
its gradient and its Hessian's 3×3 blocks, the length and the adjoint term of its derivative.
Lengths are in mm inside (all the constants below are), m outside.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import ModelError
from ..kinematics import Transform, body_transforms, common_root, coordinate_values
from ..kinematics.transforms import body_fixed_xyz
from ..model import (
    ConditionalPathPoint,
    GeometryPath,
    Model,
    PathPoint,
    WrapCylinder,
    WrapEllipsoid,
    WrapObject,
    WrapSphere,
    WrapTorus,
)
from .geometry_path import _range, _wrap_frame, active_wraps, point_position
from .segment_wrap import QUADRANT_AXIS_SIGN

MM = 1000.0
SPACING = 2.0
"""Target distance between neighbouring nodes (mm) at the default posture."""
MAX_NODES = 64
"""Nodes per segment at most."""
STIFFNESS = 1e4
"""κ (1/mm) of the penalty κ/3 · depth³: a node presses into a surface by about
spacing / sqrt(κ · radius), ~0.006 mm for 2 mm spacing on a 10 mm radius."""
FIRST_STIFFNESS = 100.0
"""κ₂ (1/mm) of the first phase's penalty κ₂/2 · depth², whose Gauss-Newton model holds across
the surface, so nodes settle in few steps, about as deep as under the cubic."""
FADE = 2.0
"""Clearance (mm) of a segment's end from a surface (on another body) below which the surface
fades out of the segment."""
EDGE = 0.5
"""Rounding (mm) of a finite cylinder's rim."""
THREADING_MARGIN = 0.25
"""How far inside a torus's hole (share of its radius) the first guess threads a path."""
THREADING_REACH = 4.0
"""How far along the path (per mm it is drawn in) the threading spreads."""
MAX_STEP = 2.0
"""mm: the largest move of one node in one step, on paths around large surfaces."""
QUADRANT_BAND = 0.25
"""Width (share of the surface's radius) of the band of closest approaches across which a
signed quadrant's surface stops pushing a segment."""
SEATED = 0.005
"""How deep (mm) the first guess seats a node it moves out of a surface."""


@dataclass(frozen=True)
class Chain:
    """The free nodes of one segment (path points ``start`` → ``start`` + 1) and the indices of
    the wraps that act on it."""

    start: int
    nodes: int
    wraps: tuple[int, ...]


@dataclass(frozen=True)
class SmoothPathFunctions:
    """One muscle's smooth path as CasADi functions of the nodes x (3n, mm) and the coordinates
    q (C): ``start`` q → x₀; ``quadratic`` and ``cubic`` (x, q) → (energy, gradient, diagonal
    blocks (9n), sub-diagonal blocks (9(n−1))) of the first phase's Gauss-Newton model and of
    the cubic penalty's convex part; ``quadratic_energy`` and ``cubic_energy`` (x, q) → energy;
    ``exact`` (x, q) → the cubic energy's Hessian blocks; ``length`` (x, q) → (length (m),
    ∂length/∂x); ``adjoint`` (x, q, λ) → ∂(length − λᵀ gradient)/∂q (1, C). ``max_step``
    (mm): the largest move of a node in one step, half the smallest surface's radius (so that
    no node steps across a surface) or MAX_STEP."""

    muscle: str
    chains: tuple[Chain, ...]
    max_step: float
    start: ca.Function
    quadratic: ca.Function
    quadratic_energy: ca.Function
    cubic: ca.Function
    cubic_energy: ca.Function
    exact: ca.Function
    length: ca.Function
    adjoint: ca.Function

    @property
    def nodes(self) -> int:
        return sum(c.nodes for c in self.chains)


def depth(obj: WrapObject, x):
    """How far (mm) the point ``x`` (wrap frame, mm) lies inside ``obj``'s solid; negative
    outside. Exact for spheres and tori, along the ray from the centre for ellipsoids, rounded by
    EDGE at a cylinder's rim."""
    if isinstance(obj, WrapSphere):
        return obj.radius * MM - ca.norm_2(x)
    if isinstance(obj, WrapCylinder):
        radial = obj.radius * MM - ca.sqrt(x[0] ** 2 + x[1] ** 2)
        axial = obj.length * MM / 2 - ca.fabs(x[2])
        return (radial + axial - ca.sqrt((radial - axial) ** 2 + EDGE ** 2)) / 2
    if isinstance(obj, WrapEllipsoid):
        scaled = ca.sqrt(ca.fmax(ca.sumsqr(x / (ca.DM(obj.dimensions) * MM)), 1e-12))
        return ca.norm_2(x) * (1 - scaled) / scaled
    if isinstance(obj, WrapTorus):
        rho = ca.sqrt(x[0] ** 2 + x[1] ** 2)
        return obj.inner_radius * MM - ca.sqrt((rho - obj.outer_radius * MM) ** 2 + x[2] ** 2)
    raise TypeError(f"no smooth wrap for {type(obj).__name__}")


def chains(model: Model, path) -> tuple[Chain, ...]:
    """The segments some wrap may act on, with node counts from their default-posture lengths."""
    spans = [_range(path, w) for w in active_wraps(model, path)]
    out = []
    for i, length in enumerate(_default_segment_lengths(model, path)):
        acting = tuple(j for j, (first, last) in enumerate(spans) if first <= i < last)
        if acting:
            out.append(Chain(i, int(min(MAX_NODES, max(2, math.ceil(length / SPACING)))), acting))
    return tuple(out)


def _default_segment_lengths(model: Model, path) -> list[float]:
    q = ca.SX.sym("q", len(model.coordinates))
    points = _points(model, path, q)
    at = np.array(ca.Function("points", [q], [points])(
        [c.default_value for c in model.coordinates]))
    return [float(np.linalg.norm(at[:, i + 1] - at[:, i])) for i in range(at.shape[1] - 1)]


def _points(model: Model, path, q):
    """The path points (3, P) in mm, in the frame of the path's common root body."""
    poses = _poses(model, path, q)
    values = coordinate_values(model, q)
    return ca.horzcat(*[point_position(p, poses, values) for p in path.points]) * MM


def _poses(model: Model, path, q):
    bodies = ({p.body for p in path.points}
              | {model.wrap_object(w.wrap_object).body for w in path.wraps})
    return body_transforms(model, q, common_root(model, bodies))


@functools.lru_cache(maxsize=256)
def smooth_path_functions(model: Model, m: int) -> SmoothPathFunctions | None:
    """Muscle ``m``'s smooth-path functions; None where no wrap acts on its path (or its path is
    a function of the coordinates)."""
    path = model.muscles[m].path
    if not isinstance(path, GeometryPath):
        return None
    layout = chains(model, path)
    if not layout:
        return None
    objs = [model.wrap_object(w.wrap_object) for w in active_wraps(model, path)]
    for obj in objs:
        if not isinstance(obj, WrapCylinder | WrapEllipsoid | WrapSphere | WrapTorus):
            raise ModelError(f"muscle '{model.muscles[m].name}': wrap '{obj.name}' is a "
                             f"{type(obj).__name__}, which smooth paths do not support "
                             "(cylinders, ellipsoids, spheres and tori)")
    q = ca.SX.sym("q", len(model.coordinates))
    n = sum(c.nodes for c in layout)
    X = ca.SX.sym("x", 3, n)
    x = ca.vec(X)
    poses = _poses(model, path, q)
    points = _points(model, path, q)
    values = coordinate_values(model, q)
    active = [_active(p, values) for p in path.points]
    frames = [(f.R, f.p * MM) for f in (_wrap_frame(obj, poses) for obj in objs)]
    items = _items(points, active, X, layout)
    chain_energy = _walk(items, _edge_energy)
    contacts = _contacts(path, points, X, frames, objs, layout)
    quadratic = chain_energy + sum(c.weight * FIRST_STIFFNESS / 2
                                   * ca.sum2(ca.fmax(c.depth, 0) ** 2) for c in contacts)
    cubic = chain_energy + sum(c.weight * STIFFNESS / 3 * ca.sum2(ca.fmax(c.depth, 0) ** 3)
                               for c in contacts)
    laplacian = _blocks(ca.hessian(chain_energy, x)[0], n)
    quadratic_model = _with_contacts(laplacian, contacts, lambda d: FIRST_STIFFNESS * (d > 0), n)
    cubic_model = _with_contacts(laplacian, contacts, lambda d: 2 * STIFFNESS * ca.fmax(d, 0), n)
    gradient = ca.gradient(cubic, x)
    length = _walk(items, _edge_length) / MM
    lam = ca.SX.sym("lam", 3 * n)
    name = model.muscles[m].name
    return SmoothPathFunctions(
        name, layout, min([MAX_STEP] + [r / 2 for obj in objs for r in _radii(obj)]),
        ca.Function(f"{name}_start", [q], [ca.vec(_start(points, frames, objs, layout))]),
        ca.Function(f"{name}_quadratic", [x, q], [quadratic, ca.gradient(quadratic, x),
                                                  *quadratic_model]),
        ca.Function(f"{name}_quadratic_energy", [x, q], [quadratic]),
        ca.Function(f"{name}_cubic", [x, q], [cubic, gradient, *cubic_model]),
        ca.Function(f"{name}_cubic_energy", [x, q], [cubic]),
        ca.Function(f"{name}_exact", [x, q], list(_blocks(ca.hessian(cubic, x)[0], n))),
        ca.Function(f"{name}_length", [x, q], [length, ca.gradient(length * MM, x) / MM]),
        ca.Function(f"{name}_adjoint", [x, q, lam],
                    [ca.gradient(length - ca.dot(lam, gradient), q).T]))


def _active(point, values):
    if isinstance(point, ConditionalPathPoint):
        value = values[point.coordinate]
        return (value >= point.range[0]) * (value <= point.range[1])
    return 1


def _items(points, active, nodes, layout):
    """The path in order: each point (position, weight: 0 for an inactive conditional point)
    and, after a chain's first point, its free nodes (3, n)."""
    items, k = [], 0
    starts = {chain.start: chain for chain in layout}
    for i in range(points.shape[1]):
        items.append((points[:, i], active[i]))
        if i in starts:
            items.append((nodes[:, k:k + starts[i].nodes], None))
            k += starts[i].nodes
    return items


def _walk(items, edge):
    """Σ edge(a, b) over consecutive present nodes of the path: a point of weight 0 is
    bridged, its neighbours joined; ``edge`` takes two (3, k) matrices of edge ends."""
    total, last = 0, items[0][0]
    for x, w in items[1:]:
        if w is None:                               # a chain's nodes
            total += edge(ca.horzcat(last, x[:, :-1]), x)
            last = x[:, -1]
        else:
            total += w * edge(last, x)
            last = w * x + (1 - w) * last
    return total


def _edge_energy(a, b):
    return ca.sumsqr(b - a) / 2


def _edge_length(a, b):
    return ca.sum2(ca.sqrt(ca.fmax(ca.sum1((b - a) ** 2), 1e-18)))


@dataclass(frozen=True)
class _Contacts:
    """One surface's penalty on one chain, at s places: ``depth`` (1, s) mm, its ``gradient``
    (3, s) in the path's frame, the surface's ``weight`` on the chain, and ``shares`` (s, n): how
    each place moves with each free node (1 at a node; 1 − t and t at the two ends of an edge,
    none for a path point)."""

    depth: ca.SX
    gradient: ca.SX
    weight: ca.SX
    shares: np.ndarray


def _contacts(path, points, nodes, frames, objs, layout) -> list[_Contacts]:
    """Every surface's penalty on every chain: at each free node, and at points along each edge
    where the surface is small against the spacing (so that no edge cuts through it)."""
    out, k, n = [], 0, nodes.shape[1]
    for chain in layout:
        ends = (chain.start, chain.start + 1)
        own = nodes[:, k:k + chain.nodes]
        first = ca.horzcat(points[:, chain.start], own)
        second = ca.horzcat(own, points[:, chain.start + 1])
        for j in chain.wraps:
            R, p = frames[j]
            places, shares = [own], [_node_shares(k, chain.nodes, n)]
            for t in _edge_samples(objs[j]):
                places.append((1 - t) * first + t * second)
                shares.append(_edge_shares(k, chain.nodes, n, t))
            place = ca.horzcat(*places)
            local = ca.mtimes(R.T, place - ca.repmat(p, 1, place.shape[1]))
            d, g = _depth_function(objs[j]).map(place.shape[1])(local)
            weight = _clearance_weight(objs[j], frames[j], [path.points[i] for i in ends],
                                       [points[:, i] for i in ends])
            out.append(_Contacts(d, ca.mtimes(R, g), weight, np.vstack(shares)))
        k += chain.nodes
    return out


def _node_shares(k, count, n):
    shares = np.zeros((count, n))
    shares[np.arange(count), k + np.arange(count)] = 1
    return shares


def _edge_shares(k, count, n, t):
    """Edges point → node k, node k → k+1, …, last node → point, at t along each."""
    shares = np.zeros((count + 1, n))
    shares[np.arange(1, count + 1), k + np.arange(count)] = 1 - t
    shares[np.arange(count), k + np.arange(count)] += t
    return shares


def _edge_samples(obj: WrapObject) -> tuple[float, ...]:
    """Where along each edge (shares of it) ``obj``'s penalty also acts: none on surfaces large
    against the spacing, the middle, or the quarters on small ones (a torus: its tube)."""
    size = min(_radii(obj))
    if size >= 2 * SPACING:
        return ()
    if size >= SPACING:
        return (0.5,)
    return (0.25, 0.5, 0.75)


def _radii(obj: WrapObject) -> tuple[float, ...]:
    """The surface's radii of curvature, roughly (mm)."""
    if isinstance(obj, WrapEllipsoid):
        return tuple(d * MM for d in obj.dimensions)
    if isinstance(obj, WrapTorus):
        return (obj.inner_radius * MM,)
    return (obj.radius * MM,)


@functools.cache
def _depth_function(obj: WrapObject) -> ca.Function:
    y = ca.SX.sym("y", 3)
    d = depth(obj, y)
    return ca.Function("depth", [y], [d, ca.gradient(d, y)])


def _clearance_weight(obj, frame, ends, positions):
    """1 while both ends of a segment clear the surface by FADE or more, 0 while one is inside,
    a quintic smooth step between. An end fixed to the surface's own body keeps its clearance
    at every posture: 1 if outside, however close, 0 if inside."""
    R, p = frame
    weight = 1
    for end, position in zip(ends, positions, strict=True):
        if type(end) is PathPoint and end.body == obj.body:
            X_BW = Transform(body_fixed_xyz(obj.xyz_body_rotation), ca.DM(obj.translation))
            local = X_BW.inverse().apply(ca.DM(end.location)) * MM
            weight = weight * float(float(depth(obj, local)) < 0)
            continue
        weight = weight * _smooth_step(-depth(obj, ca.mtimes(R.T, position - p)) / FADE)
    return weight * _quadrant_weight(obj, *(ca.mtimes(R.T, x - p) for x in positions))


def _quadrant_weight(obj: WrapObject, a, b):
    """A quadrant ("+y", "-x", ...; "x" is "+x", as in OpenSim) lets the surface push a segment
    whose straight line a-b (wrap frame, mm) passes its centre (or axis) on that side: 1 there,
    0 on the other side, a smooth step across QUADRANT_BAND × the radius about the dividing
    plane."""
    scales = _scales(obj)
    axis, sign = QUADRANT_AXIS_SIGN[obj.quadrant]
    if sign == 0 or scales is None or scales[axis] == 0:
        return 1
    return _smooth_step(sign * _closest_approach(a, b, scales)[axis] / QUADRANT_BAND + 0.5)


def _closest_approach(a, b, scales):
    """The point of segment a-b (wrap frame, mm) closest to the surface's centre (or axis), in
    the surface's scaled coordinates (:func:`_scales`)."""
    sa, sb = a * ca.DM(scales), b * ca.DM(scales)
    t = ca.fmin(ca.fmax(-ca.dot(sa, sb - sa) / ca.fmax(ca.sumsqr(sb - sa), 1e-18), 0), 1)
    return sa + t * (sb - sa)


def _smooth_step(t):
    """0 below 0, 1 above 1, the quintic 10t³ − 15t⁴ + 6t⁵ between (twice differentiable)."""
    t = ca.fmin(ca.fmax(t, 0), 1)
    return t ** 3 * (10 - 15 * t + 6 * t ** 2)


def _with_contacts(blocks, contacts, stiffness, n):
    """The chain's Hessian blocks plus, per penalty place, stiffness(depth) ∇d ∇dᵀ spread over
    the nodes it moves: the blocks of a positive definite matrix."""
    diagonal, below = blocks
    for c in contacts:
        g = c.gradient
        outer = ca.vertcat(*[g[r, :] * g[col, :] for col in range(3) for r in range(3)])
        scaled = outer * ca.repmat(c.weight * stiffness(c.depth), 9, 1)
        diagonal = diagonal + ca.vec(ca.mtimes(scaled, ca.DM(c.shares ** 2)))
        if n > 1:
            coupled = c.shares[:, 1:] * c.shares[:, :-1]
            below = below + ca.vec(ca.mtimes(scaled, ca.DM(coupled)))
    return diagonal, below


def _blocks(H, n):
    """A block-tridiagonal symmetric matrix's 3×3 diagonal blocks (9n) and sub-diagonal blocks
    H[k+1, k] (9(n−1)), each column-major, picked from its nonzeros."""
    rows, cols = H.sparsity().get_triplet()
    where = {(r, c): i for i, (r, c) in enumerate(zip(rows, cols, strict=True))}
    zero = H.nnz()
    values = ca.vertcat(H.nz[:], 0)

    def pick(offset, count):
        return values[[where.get((3 * (k + offset) + r, 3 * k + c), zero)
                       for k in range(count) for c in range(3) for r in range(3)]]
    return pick(0, n), pick(1, n - 1) if n > 1 else ca.SX(0, 1)


def _start(P, frames, objs, layout):
    """The nodes' first guess: evenly along each segment's straight line, then moved out of each
    surface they are inside, all to the side where the line passes the surface's centre (or
    axis), so that no guess straddles a surface."""
    columns = []
    for chain in layout:
        a, b = P[:, chain.start], P[:, chain.start + 1]
        fractions = np.arange(1, chain.nodes + 1) / (chain.nodes + 1)
        nodes = ca.repmat(a, 1, chain.nodes) + ca.mtimes(b - a, ca.DM(fractions).T)
        for j in chain.wraps:
            if isinstance(objs[j], WrapTorus):
                nodes = nodes + _threaded(objs[j], frames[j], a, b, fractions)
        for _ in range(2):
            for j in chain.wraps:
                R, p = frames[j]
                side = _side(objs[j], ca.mtimes(R.T, a - p), ca.mtimes(R.T, b - p))
                local = ca.mtimes(R.T, nodes - ca.repmat(p, 1, chain.nodes))
                moves = _out_of_function(objs[j]).map(chain.nodes)(
                    local, ca.repmat(side, 1, chain.nodes))
                nodes = nodes + ca.mtimes(R, moves)
        columns.append(nodes)
    return ca.horzcat(*columns)


def _threaded(obj: WrapTorus, frame, a, b, fractions):
    """A torus is a ring the path is threaded through (OpenSim wraps a path that misses its hole
    over the inner side of the tube): where the straight line a-b crosses the torus's plane
    outside the hole, the nodes near the crossing (at ``fractions`` along a-b) are drawn into
    it. Returns their moves (3, n)."""
    R, p = frame
    la, lb = ca.mtimes(R.T, a - p), ca.mtimes(R.T, b - p)
    t = ca.fmin(ca.fmax(la[2] / ca.if_else(ca.fabs(la[2] - lb[2]) > 1e-9, la[2] - lb[2], 1e-9),
                        0), 1)
    crossing = la + t * (lb - la)
    rho = ca.sqrt(crossing[0] ** 2 + crossing[1] ** 2) + 1e-12
    hole = (obj.outer_radius - obj.inner_radius) * MM
    inward = ca.fmin(hole * (1 - THREADING_MARGIN) / rho - 1, 0) * (la[2] * lb[2] < 0)
    shift = ca.mtimes(R, ca.vertcat(crossing[0] * inward, crossing[1] * inward, 0))
    reach = (THREADING_REACH * ca.norm_2(shift) + (obj.outer_radius + obj.inner_radius) * MM
             ) / ca.fmax(ca.norm_2(b - a), 1e-9)
    along = ca.fmax(0, 1 - ca.fabs(ca.DM(fractions).T - t) / reach)
    return ca.mtimes(shift, along)


def _scales(obj: WrapObject) -> np.ndarray | None:
    """Per-axis scales (1/mm) under which ``obj``'s side is a unit sphere or an infinite unit
    cylinder (z scale 0); None for a torus."""
    if isinstance(obj, WrapEllipsoid):
        return np.array([1 / (d * MM) for d in obj.dimensions])
    if isinstance(obj, WrapCylinder):
        return np.array([1 / (obj.radius * MM)] * 2 + [0.0])
    if isinstance(obj, WrapSphere):
        return np.array([1 / (obj.radius * MM)] * 3)
    return None


def _side(obj, a, b):
    """Unit direction, in the surface's scaled coordinates, from its centre (or axis) to the
    closest approach of the segment a-b (wrap frame, mm); zero for a torus."""
    scales = _scales(obj)
    if scales is None:
        return ca.DM.zeros(3)
    closest = _closest_approach(a, b, scales)
    return closest / ca.fmax(ca.norm_2(closest), 1e-12)


@functools.cache
def _out_of_function(obj: WrapObject) -> ca.Function:
    """(x, side) → :func:`_out_of` (a torus ignores ``side``)."""
    x, side = ca.SX.sym("x", 3), ca.SX.sym("side", 3)
    return ca.Function("out_of", [x, side],
                       [_out_of(obj, x, None if _scales(obj) is None else side)])


def _out_of(obj, x, side):
    """The move (wrap frame, mm) that takes ``x`` from inside ``obj`` to SEATED below its
    surface, along ``side`` or, for a torus, its depth's gradient; zero outside."""
    d = depth(obj, x)
    if side is None:
        y = ca.SX.sym("y", 3)
        grad = ca.Function("grad", [y], [ca.gradient(depth(obj, y), y)])(x)
        return -grad / ca.fmax(ca.norm_2(grad), 1e-9) * ca.fmax(d + SEATED, 0)
    scales = _scales(obj)
    sx = x * ca.DM(scales)
    a, b, c = ca.sumsqr(side), 2 * ca.dot(sx, side), ca.sumsqr(sx) - 1
    t = (-b + ca.sqrt(ca.fmax(b ** 2 - 4 * a * c, 0))) / (2 * ca.fmax(a, 1e-12))
    move = t * side * ca.DM([1 / v if v else 0.0 for v in scales])
    move = move * (1 - SEATED / ca.fmax(ca.norm_2(move), SEATED + 1e-9))
    return ca.if_else(d > 0, move, ca.DM.zeros(3))
