"""Muscle-tendon length of a path as a CasADi expression of the coordinates.

Reproduces OpenSim's ``GeometryPath``: the active path points (conditional points switch on
inside their coordinate range), then each ``PathWrap`` in turn wraps one segment of the current
path (the first segment that must wrap, else the wrapped segment that lengthens the path least),
inserting its two tangent points; with several wraps the wrap set is applied in passes, so that
each wrap sees the tangent points of the others. The length is the sum of straight segments
plus the surface arcs.

Discrete choices are ``if_else`` branches, so one expression covers every posture. A wrap's two
tangent points are one pair of nodes wherever it lands: its place along the path is a symbolic
order key (between the keys of the segment's ends), and each node's successor is the active
node with the next larger key. So a wrap is evaluated once per candidate segment per pass, and
the expression grows linearly with the number of wraps and passes. An ellipsoid wraps the first
segment that crosses it: it is chosen by the cheap crossing test and wrapped once. To keep the
expression small, a wrap is only offered segments whose straight line comes near its surface
somewhere in the coordinate ranges (checked on sampled postures when the model is compiled);
``prune=False`` offers every segment in range.

OpenSim's loop is reproduced as it runs (with at most PASSES passes, see there): passes over
the wrap set until the length changes by less than 0.5 mm. OpenSim sums that length, and the
length changes by which it picks a segment, from *cached* ground locations of the wrap tangent
points: a tangent point's ground location is cached the first time it is asked for and stays when
a later pass moves the point (``PathWrapPoint::setLocation`` does not invalidate ``Point``'s
location cache). So its reported length is not always the length of the path it built
(measured: TRIlong of arm26 at 81 of 300 random postures, by up to 4.7 mm). We follow the cache
wherever it steers OpenSim's choices (which segment wraps, when the passes stop), so we build the
same path, and return that path's true length. Not reproduced: OpenSim's swap of the first two
wraps after a first pass in which the first did not wrap and the second found a point inside it.
Where two candidate segments lengthen the path by exactly the same amount, the one met first in
our enumeration wins.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca

from ..kinematics import Transform, coordinate_values
from ..kinematics.transforms import body_fixed_xyz
from ..model import (
    ConditionalPathPoint,
    GeometryPath,
    Model,
    MovingPathPoint,
    PathWrap,
    WrapCylinder,
    WrapEllipsoid,
    WrapObject,
    WrapSphere,
    WrapTorus,
)
from . import implicit
from .segment_wrap import SegmentWrap
from .wrap_cylinder import cylinder_may_wrap, wrap_cylinder
from .wrap_ellipsoid import ellipsoid_code, wrap_ellipsoid
from .wrap_sphere import sphere_may_wrap, wrap_sphere
from .wrap_torus import search_conditions, searches, wrap_torus

MANDATORY, WRAPPED = 3, 2
PASSES = 4
"""Passes over a wrap set of two or more. OpenSim runs up to 8 until its (cached-location) length
changes by less than CONVERGED. 4 cost half as much and give the same path wherever OpenSim stops
within 4 passes and wherever its passes alternate between two paths (pass 3, like pass 7, is the
second of the pair); elsewhere (slow convergence: MoBL-ARMS TMIN, LAT1, TRIlong at ~1 % of
postures) the fourth pass's path. Measured on MoBL-ARMS (200 random postures, 50 muscles) against
8: the same 8 length departures from OpenSim, 516 instead of 524 of the 542 pairs where OpenSim
reports another length than its path's within 0.1 mm of that path; 1.6 M instead of 2.9 M
instructions."""
CONVERGED = 5e-4    # m
FIRST_PASSES = 2
"""Passes after which compiled code asks whether OpenSim's loop has stopped (it mostly has)."""

COINCIDENT = 1e-15   # m: below this, two points count as one (for the derivative)

Scalar = ca.SX | float


@dataclass(frozen=True)
class _Node:
    """A point of the current path: ground position, 0/1 activity, order key along the path, and
    the original path point it is or (for wrap tangent points) precedes; ``bounds`` hold every value
    the key can take and ``segments`` every original point it can be or precede. ``owner`` is the wrap
    of a tangent point; ``first`` marks a wrap's first tangent point, followed by the surface arc
    ``arc`` to its second. ``seen`` (0/1) tells whether OpenSim has cached the point's ground
    location, ``cached`` (None: ``position``), which it uses for distances from then on."""

    position: ca.SX
    active: Scalar
    key: Scalar
    segment: Scalar
    bounds: tuple[float, float]
    segments: frozenset[int]
    owner: int | None = None
    first: bool = False
    arc: Scalar = 0.0
    seen: Scalar = 1.0
    cached: ca.SX | None = None


@dataclass(frozen=True)
class _Slot:
    """A candidate segment: start node, the successor's position, key, original point and key
    bounds, and 0/1 validity."""

    start: _Node
    end: ca.SX
    end_key: Scalar
    end_segment: Scalar
    end_bounds: tuple[float, float]
    end_segments: frozenset[int]
    valid: Scalar
    end_ground: ca.SX


SegmentFilter = Callable[[int, int], bool]   # (wrap index, original end point) -> may wrap there


def path_length(model: Model, path: GeometryPath, poses: dict[str, Transform], q: ca.SX,
                may_wrap: SegmentFilter | None = None) -> ca.SX:
    """Length (m) of ``path`` at the posture whose body poses are ``poses``."""
    return path_length_passes(model, path, poses, q, may_wrap)[0]


def runs_in_passes(model: Model, path: GeometryPath, may_wrap: SegmentFilter | None = None
                   ) -> bool:
    """Whether ``path``'s wraps run in several passes (two or more wraps that may take the
    same segment)."""
    wraps, allowed = _active_wraps(model, path, may_wrap)
    return len(path.wraps) >= 2 and bool(_interacting(path, wraps, allowed))


def path_length_passes(model: Model, path: GeometryPath, poses: dict[str, Transform], q: ca.SX,
                       may_wrap: SegmentFilter | None = None, passes: int = PASSES
                       ) -> tuple[ca.SX, ca.SX]:
    """(length (m) after at most ``passes`` passes, 0/1 whether OpenSim's loop has stopped by
    then). Where it has, more passes give the same length: compiled code may branch on it."""
    points = _point_nodes(model, path, poses, q)
    wraps, allowed = _active_wraps(model, path, may_wrap)
    single = len(path.wraps) < 2
    placed: dict[int, tuple[_Node, _Node]] = {}
    memory: dict[int, tuple[_Node, _Node]] = {}
    orders = [range(len(wraps))] + [_interacting(path, wraps, allowed)] * (passes - 1)
    if not runs_in_passes(model, path, may_wrap):
        # one wrap, or wraps that never share a segment: OpenSim's second pass repeats the first
        _wrap_pass(model, path, points, wraps, orders[0], placed, memory, poses, allowed, single)
        return _length(_current(points, placed)), ca.DM(1)
    length, stopped, last = ca.DM(0), ca.DM(0), ca.DM(ca.inf)
    for order in orders:
        _wrap_pass(model, path, points, wraps, order, placed, memory, poses, allowed, single)
        nodes = _current(points, placed)
        length = ca.if_else(stopped, length, _length(nodes))
        reported = _length(nodes, stale=True)
        stopped = ca.fmax(stopped, ca.fabs(reported - last) < CONVERGED)
        last = reported
    return length, stopped


@dataclass(frozen=True)
class PathNodes:
    """The path as built, a column per node: the original path points, then each active wrap's
    two tangent points. ``positions`` (3 x K, m, in the frame of ``poses``), ``active`` (0/1)
    and ``keys`` (the order along the path) per node, ``segments`` (the original point each
    node is or precedes); ``owners`` (-1, or the wrap's index among the active wraps) and
    ``firsts`` (a wrap's first tangent point, followed by the surface arc) are fixed."""

    positions: ca.SX
    active: ca.SX
    keys: ca.SX
    segments: ca.SX
    owners: tuple[int, ...]
    firsts: tuple[bool, ...]


def path_nodes(model: Model, path: GeometryPath, poses: dict[str, Transform], q: ca.SX,
               may_wrap: SegmentFilter | None = None, passes: int = PASSES) -> PathNodes:
    """The nodes of the path :func:`path_length_passes` measures, after the pass at which
    OpenSim's loop stops (or the last)."""
    points = _point_nodes(model, path, poses, q)
    wraps, allowed = _active_wraps(model, path, may_wrap)
    single = len(path.wraps) < 2
    placed: dict[int, tuple[_Node, _Node]] = {}
    memory: dict[int, tuple[_Node, _Node]] = {}
    in_passes = runs_in_passes(model, path, may_wrap)
    orders = [range(len(wraps))] + ([_interacting(path, wraps, allowed)] * (passes - 1)
                                    if in_passes else [])
    chosen, stopped, last = None, ca.DM(0), ca.DM(ca.inf)
    for order in orders:
        _wrap_pass(model, path, points, wraps, order, placed, memory, poses, allowed, single)
        columns = _node_columns(points, placed, len(wraps))
        chosen = columns if chosen is None else [ca.if_else(stopped, old, new)
                                                 for old, new in zip(chosen, columns, strict=True)]
        if in_passes:
            reported = _length(_current(points, placed), stale=True)
            stopped = ca.fmax(stopped, ca.fabs(reported - last) < CONVERGED)
            last = reported
    positions, active, keys, segments = chosen
    return PathNodes(positions, active, keys, segments, *node_layout(len(points), len(wraps)))


def node_layout(n_points: int, n_wraps: int) -> tuple[tuple[int, ...], tuple[bool, ...]]:
    """(owners, firsts) of :class:`PathNodes` for a path of ``n_points`` points and ``n_wraps``
    active wraps: the points, then each wrap's two tangent points."""
    owners = (-1,) * n_points + tuple(w for w in range(n_wraps) for _ in range(2))
    firsts = (False,) * n_points + (True, False) * n_wraps
    return owners, firsts


def _node_columns(points: list[_Node], placed: dict, n_wraps: int) -> list[ca.SX]:
    """[positions (3 x K), active, keys, segments (1 x K)]: the points, then per wrap its pair
    (inactive zeros where it has none)."""
    nodes: list[_Node | None] = list(points)
    for w in range(n_wraps):
        nodes += list(placed.get(w, (None, None)))
    def column(node, field, size=1):
        return ca.SX.zeros(size) if node is None else ca.SX(getattr(node, field))
    return [ca.horzcat(*[column(n, "position", 3) for n in nodes]),
            ca.horzcat(*[column(n, "active") for n in nodes]),
            ca.horzcat(*[column(n, "key") for n in nodes]),
            ca.horzcat(*[column(n, "segment") for n in nodes])]


def straight_path(model: Model, path: GeometryPath, poses: dict[str, Transform], q: ca.SX,
                  may_wrap: SegmentFilter | None = None) -> tuple[ca.SX, ca.SX] | None:
    """(length (m) through the active path points alone, 0/1 whether no wrap takes any segment
    of that straight path). Where the flag is set, no wrap is placed in OpenSim's first pass, so
    none in any: :func:`path_length_passes` gives this length, and compiled code may branch on
    it. None where there is nothing to skip (no active wrap) or a wrap has no cheap test (a
    torus: its code needs its searches)."""
    wraps, allowed = _active_wraps(model, path, may_wrap)
    if not wraps or any(isinstance(model.wrap_object(w.wrap_object), WrapTorus) for w in wraps):
        return None
    points = _point_nodes(model, path, poses, q)
    clear = ca.DM(1)
    for index, wrap in enumerate(wraps):
        obj = model.wrap_object(wrap.wrap_object)
        X_WG = _wrap_frame(obj, poses).inverse()
        for slot in _slots(path, points, wrap, lambda end, i=index: allowed(i, end)):
            hit = _may_wrap(obj, X_WG.apply(slot.start.position), X_WG.apply(slot.end))
            clear = clear * (1 - slot.valid * hit)
    return _length(points), clear


def points_length(model: Model, path: GeometryPath, poses: dict[str, Transform], q: ca.SX
                  ) -> ca.SX:
    """Length (m) of the straight path through the active path points alone, every wrap left
    out: wrapping over convex surfaces only lengthens a path, so no wrapped path is shorter."""
    return _length(_point_nodes(model, path, poses, q))


def active_wraps(model: Model, path: GeometryPath) -> list[PathWrap]:
    """The path's wraps over active wrap objects, in the path's order."""
    return [w for w in path.wraps if model.wrap_object(w.wrap_object).active]


def _active_wraps(model: Model, path: GeometryPath, may_wrap: SegmentFilter | None
                  ) -> tuple[list[PathWrap], SegmentFilter]:
    """The path's wraps over active wrap objects, and the segment filter (all segments if
    None)."""
    return active_wraps(model, path), may_wrap or (lambda index, end: True)


def _may_wrap(obj: WrapObject, p1: ca.SX, p2: ca.SX) -> ca.SX:
    """0/1: whether ``obj`` may wrap segment p1->p2 (wrap frame); where 0 its code is below
    'wrapped', so OpenSim's rule does not take the segment."""
    if isinstance(obj, WrapEllipsoid):
        return ellipsoid_code(p1, p2, dimensions=obj.dimensions) >= WRAPPED
    if isinstance(obj, WrapCylinder):
        return cylinder_may_wrap(p1, p2, radius=obj.radius, length=obj.length,
                                 quadrant=obj.quadrant)
    return sphere_may_wrap(p1, p2, radius=obj.radius)


def _interacting(path, wraps, allowed) -> list[int]:
    """Indices of the wraps that may take a segment another wrap may also take (the others
    never see each other's tangent points, so one pass places them for good)."""
    ends = []
    for index, wrap in enumerate(wraps):
        first, last = _range(path, wrap)
        ends.append({e for e in range(first + 1, last + 1) if allowed(index, e)})
    return [i for i, mine in enumerate(ends)
            if any(mine & other for j, other in enumerate(ends) if j != i)]


def _wrap_pass(model, path, points, wraps, order, placed, memory, poses, allowed, single):
    """One pass of OpenSim's loop over the wraps in ``order``, updating ``placed`` (current
    tangent-point pairs) and ``memory`` (each wrap's last pair, for its location cache)."""
    for index in order:
        wrap = wraps[index]
        if index in placed:
            memory[index] = placed.pop(index)
        nodes = _current(points, placed)
        slots = _slots(path, nodes, wrap, lambda end, i=index: allowed(i, end))
        placed_pair = _place(model, wrap, slots, poses, index, single)
        if placed_pair is None:
            continue
        pair, queried = placed_pair
        for j, nodes_j in list(placed.items()):
            placed[j] = tuple(_query(n, slots, queried) for n in nodes_j)
        before = memory.get(index, (None, None))
        placed[index] = tuple(_remember(n, before[k]) for k, n in enumerate(pair))
    for j, pair in list(placed.items()):
        placed[j] = tuple(_cache(n, n.active) for n in pair)


def _ground(node: _Node) -> ca.SX:
    """The ground location OpenSim uses for distances from ``node``: a wrap tangent point's
    location is cached the first time it is asked for and not updated when the wrap moves it
    (``PathWrapPoint::setLocation`` leaves ``Point``'s cache valid); see the module docstring."""
    cached = node.position if node.cached is None else node.cached
    if _static(node.seen):
        return cached if node.seen else node.position
    return ca.if_else(node.seen, cached, node.position)


def _cache(node: _Node, asked: Scalar) -> _Node:
    """``node`` after OpenSim asks (0/1 ``asked``) for its ground location."""
    if node.owner is None or (_static(asked) and asked == 0) or (_static(node.seen) and node.seen):
        return node
    return dataclasses.replace(node, seen=ca.fmax(node.seen, asked), cached=_ground(node))


def _remember(node: _Node, before: _Node | None) -> _Node:
    """A wrap's new tangent point keeps the cache of the same point before the wrap moved it."""
    if before is None:
        return dataclasses.replace(node, seen=0.0, cached=None)
    return dataclasses.replace(node, seen=before.seen, cached=_ground(before))


def _query(node: _Node, slots: list[_Slot], queried: list[Scalar]) -> _Node:
    """OpenSim asks for the ground locations of both ends of each segment whose length change
    it computes (0/1 ``queried`` per slot): a first tangent point can only end a segment, a
    second one only start it."""
    if node.owner is None:
        return node
    asked: Scalar = 0.0
    for slot, flag in zip(slots, queried, strict=True):
        hit = _equal(slot.end_key, node.key) if node.first else float(slot.start is node)
        if _static(hit) and hit == 0:
            continue
        asked = asked + flag * hit
    return _cache(node, asked if _static(asked) else asked > 0)


def _equal(a: Scalar, b: Scalar) -> Scalar:
    return float(a == b) if _static(a) and _static(b) else a == b


def point_position(point, poses, values) -> ca.SX:
    """A path point in ground; a moving point's location follows its coordinates."""
    location = ca.DM(point.location)
    if isinstance(point, MovingPathPoint):
        location = ca.vertcat(*[point.location[k] if entry is None else entry[1](values[entry[0]])
                                for k, entry in enumerate(point.functions)])
    return poses[point.body].apply(location)


def _point_nodes(model, path, poses, q) -> list[_Node]:
    nodes = []
    values = coordinate_values(model, q)
    for i, point in enumerate(path.points):
        active: Scalar = 1.0
        if isinstance(point, ConditionalPathPoint):
            value = values[point.coordinate]
            active = (value >= point.range[0]) * (value <= point.range[1])
        nodes.append(_Node(point_position(point, poses, values), active, float(i), i,
                           (float(i), float(i)), frozenset([i])))
    return nodes


def _current(points, placed) -> list[_Node]:
    return points + [node for pair in placed.values() for node in pair]


def _static(x) -> bool:
    return isinstance(x, int | float)


def _successor(node: _Node, nodes: list[_Node]):
    """(position, key, original point, 0/1 found, ground location as OpenSim uses it) of the
    active node that follows ``node``.

    A second tangent point only ever follows its first, so only original points and first
    tangent points compete; nodes whose key bounds put them before ``node``, or after an
    original point that is always active and always follows it, never are next."""
    low, high = node.bounds
    cap = min((o.key for o in nodes if o.owner is None and o.key > high and _static(o.active)),
              default=math.inf)
    best_key: Scalar = math.inf
    position, segment, found, ground = ca.SX.zeros(3), -1.0, 0.0, ca.SX.zeros(3)
    for other in nodes:
        if other is node or (other.owner is not None and not other.first):
            continue
        if other.bounds[1] <= low or other.bounds[0] > cap:
            continue
        take = other.active if other.bounds[0] > high else other.active * (other.key > node.key)
        if not (_static(found) and found == 0):
            take = take * (other.key < best_key)
        if _static(take) and take == 0:
            continue
        if _static(take):          # surely there and first so far
            best_key, position, segment, found = other.key, other.position, other.segment, take
            ground = _ground(other)
            continue
        best_key = ca.if_else(take, other.key, best_key)
        position = ca.if_else(take, other.position, position)
        ground = ca.if_else(take, _ground(other), ground)
        segment = ca.if_else(take, other.segment, segment)
        found = ca.fmax(found, take)
    return position, best_key, segment, found, ground


def _length(nodes: list[_Node], stale: bool = False) -> ca.SX:
    """Length of the current path; ``stale``: as OpenSim sums it, from cached ground locations."""
    total = ca.DM(0)
    for node in nodes:
        if node.first:
            total = total + ca.if_else(node.active, node.arc, 0.0)   # unused points may be NaN
            continue
        position, _, _, found, ground = _successor(node, nodes)
        if _static(found) and found == 0:
            continue
        ends = (ground, _ground(node)) if stale else (position, node.position)
        total = total + ca.if_else(node.active * found, _distance(*ends), 0.0)
    return total


def _distance(a, b) -> ca.SX:
    """|a - b| (m), with a zero (not NaN) derivative where the points coincide (a model may put
    two active points at the same place)."""
    return ca.sqrt(ca.fmax(ca.sumsqr(a - b), COINCIDENT ** 2))


def _range(path: GeometryPath, wrap: PathWrap) -> tuple[int, int]:
    first, last = wrap.range
    n = len(path.points)
    return (first - 1 if first >= 1 else 0), (last - 1 if last >= 1 else n - 1)


def _within(value: Scalar, low: int, high: int) -> Scalar:
    """0/1: low <= value <= high (folded when value is a number)."""
    if _static(value):
        return float(low <= value <= high)
    return (value >= low) * (value <= high)


def _one_of(value: Scalar, options: list[int]) -> Scalar:
    if _static(value):
        return float(value in options)
    total = ca.DM(0)
    for option in options:
        total = total + (value == option)
    return total


def _slots(path, nodes, wrap, allowed) -> list[_Slot]:
    """Every segment this wrap may take: from a node in its range to the next active node, the
    end's original point in range and allowed (not the arc between a wrap's tangent points).
    A segment of zero length (two points at one place) is not wrapped; it is replaced by a
    dummy 1 m segment so that no NaN enters the derivatives through the unused branch."""
    first, last = _range(path, wrap)
    ends = {e for e in range(first + 1, last + 1) if allowed(e)}
    slots = []
    for node in nodes:
        starts = {p for p in node.segments if first <= p <= last}
        reachable = ends & set().union(*[_following(path, p, node.owner is None) for p in starts])
        if node.first or not starts or not reachable:
            continue
        position, key, segment, found, ground = _successor(node, nodes)
        apart = ca.sumsqr(position - node.position) > COINCIDENT ** 2
        position = ca.if_else(apart, position, node.position + ca.DM([1.0, 0.0, 0.0]))
        ground = ca.if_else(apart, ground, _ground(node) + ca.DM([1.0, 0.0, 0.0]))
        valid = (node.active * found * apart * _within(node.segment, first, last)
                 * _one_of(segment, sorted(reachable)))
        if _static(valid) and valid == 0:
            continue
        slots.append(_Slot(node, position, key, segment, _end_bounds(node, nodes),
                           frozenset(reachable), valid, ground))
    return slots


def _end_bounds(node: _Node, nodes: list[_Node]) -> tuple[float, float]:
    """Bounds of the key of the node that can follow ``node``."""
    later = [o.key for o in nodes if o.owner is None and o.key > node.bounds[1]]
    return node.bounds[0], max(later, default=node.bounds[1])


def _following(path, point: int, is_point: bool) -> set[int]:
    """Original points that can end a segment starting at original point ``point``
    (``is_point``) or at a tangent point preceding it: up to the next one that is not
    conditional."""
    end = point + 1 if is_point else point
    found = {end}
    while end < len(path.points) - 1 and isinstance(path.points[end], ConditionalPathPoint):
        end += 1
        found.add(end)
    return found


def _wrap_frame(wrap: WrapObject, poses) -> Transform:
    X_BW = Transform(body_fixed_xyz(wrap.xyz_body_rotation), ca.DM(wrap.translation))
    return poses[wrap.body] @ X_BW


def _segment_wrap(obj: WrapObject, assignment: PathWrap, p1, p2, single: bool) -> SegmentWrap:
    """The wrap of segment p1-p2 (wrap frame): the surface's expression is built once per shape
    as a CasADi function and inlined at each call (much faster to build than in Python). A
    torus's closest-point searches may stand in as placeholders (:mod:`.implicit`)."""
    wrap = _wrap_function(obj, assignment.method.lower(), single)
    if not isinstance(obj, WrapTorus):
        code, r1, r2, arc = wrap(p1, p2)
        return SegmentWrap(code=code, r1=r1, r2=r2, arc_length=arc)
    values = _torus_searches(obj)(p1, p2)
    along = implicit.unknowns(values)
    code, r1, r2, arc, conditions, slopes = wrap(p1, p2, along)
    implicit.record(along, values, conditions, slopes)
    return SegmentWrap(code=code, r1=r1, r2=r2, arc_length=arc)


@functools.lru_cache(maxsize=1024)
def _torus_searches(obj: WrapTorus) -> ca.Function:
    p1, p2 = ca.SX.sym("p1", 3), ca.SX.sym("p2", 3)
    return ca.Function("searches", [p1, p2], [searches(p1, p2, outer_radius=obj.outer_radius)])


@functools.lru_cache(maxsize=1024)
def _wrap_function(obj: WrapObject, method: str, single: bool) -> ca.Function:
    p1, p2 = ca.SX.sym("p1", 3), ca.SX.sym("p2", 3)
    if isinstance(obj, WrapCylinder):
        result = wrap_cylinder(p1, p2, radius=obj.radius, length=obj.length,
                               quadrant=obj.quadrant, single_wrap=single)
    elif isinstance(obj, WrapSphere):
        result = wrap_sphere(p1, p2, radius=obj.radius, quadrant=obj.quadrant)
    elif isinstance(obj, WrapTorus):
        along = ca.SX.sym("along", 2)
        result = wrap_torus(p1, p2, inner_radius=obj.inner_radius,
                            outer_radius=obj.outer_radius, quadrant=obj.quadrant,
                            single_wrap=single, along=along)
        return ca.Function("wrap", [p1, p2, along], [
            result.code, result.r1, result.r2, result.arc_length,
            *search_conditions(p1, p2, along, outer_radius=obj.outer_radius)])
    else:
        result = wrap_ellipsoid(p1, p2, dimensions=obj.dimensions, quadrant=obj.quadrant,
                                method=method)
    return ca.Function("wrap", [p1, p2], [result.code, result.r1, result.r2, result.arc_length])


def _place(model, wrap, slots, poses, index, single):
    """The wrap's tangent-point pair on the segment OpenSim's rule chooses (inactive if none),
    and per slot 0/1 whether OpenSim computed its length change (see ``_query``)."""
    if not slots:
        return None
    obj = model.wrap_object(wrap.wrap_object)
    X_GW = _wrap_frame(obj, poses)
    X_WG = X_GW.inverse()
    if isinstance(obj, WrapEllipsoid):
        codes = [ellipsoid_code(X_WG.apply(s.start.position), X_WG.apply(s.end),
                                dimensions=obj.dimensions) for s in slots]
        weights, _ = _selection(slots, codes, [ca.DM(0)] * len(slots))
        queried = [0.0] * len(slots)       # an ellipsoid never computes a length change
        start, end = _choose(weights, [s.start.position for s in slots], [s.end for s in slots])
        result = _segment_wrap(obj, wrap, X_WG.apply(start), X_WG.apply(end), False)
        r1, r2, arc = X_GW.apply(result.r1), X_GW.apply(result.r2), result.arc_length
    else:
        results, codes, changes = [], [], []
        for slot in slots:
            result = _segment_wrap(obj, wrap, X_WG.apply(slot.start.position),
                                   X_WG.apply(slot.end), single)
            r1, r2 = X_GW.apply(result.r1), X_GW.apply(result.r2)
            start, end = _ground(slot.start), slot.end_ground     # OpenSim's cached locations
            changes.append(ca.norm_2(start - r1) + result.arc_length + ca.norm_2(r2 - end)
                           - ca.norm_2(start - end))
            codes.append(result.code)
            results.append((r1, r2, result.arc_length))
        weights, queried = _selection(slots, codes, changes)
        r1, r2, arc = _choose(weights, *zip(*results, strict=True))
    key_start, key_end, segment = _choose(
        weights, [s.start.key for s in slots], [s.end_key for s in slots],
        [s.end_segment for s in slots])
    active = ca.DM(0)
    for weight in weights:
        active = active + weight
    first_key = key_start + (key_end - key_start) / 3
    second_key = key_start + 2 * (key_end - key_start) / 3
    bounds = (min(s.start.bounds[0] for s in slots), max(s.end_bounds[1] for s in slots))
    segments = frozenset().union(*[s.end_segments for s in slots])
    if len(segments) == 1:
        segment = next(iter(segments))
    return (_Node(r1, active, first_key, segment, bounds, segments, index, True, arc),
            _Node(r2, active, second_key, segment, bounds, segments, index)), queried


def _choose(weights, *options):
    """For each option list, the entry whose 0/1 weight is set (the last entry if none)."""
    chosen = []
    for values in options:
        out = values[-1]
        for weight, value in zip(weights[:-1], values[:-1], strict=True):
            out = ca.if_else(weight, value, out)
        chosen.append(out)
    return chosen


def _selection(slots, codes, changes) -> tuple[list[ca.SX], list[ca.SX]]:
    """OpenSim's rule as 0/1 weights: the first (smallest key) mandatory wrap, else the wrapped
    segment with the least length change; and per slot whether it was 'wrapped' and looked at
    before the first mandatory one (OpenSim stops there)."""
    mandatory_key, mandatory_at = ca.DM(ca.inf), ca.DM(-1)
    best_change, best_at = ca.DM(ca.inf), ca.DM(-1)
    for k, (slot, code, change) in enumerate(zip(slots, codes, changes, strict=True)):
        mandatory = slot.valid * (code == MANDATORY) * (slot.start.key < mandatory_key)
        mandatory_key = ca.if_else(mandatory, slot.start.key, mandatory_key)
        mandatory_at = ca.if_else(mandatory, k, mandatory_at)
        better = slot.valid * (code == WRAPPED) * (change < best_change)
        best_change = ca.if_else(better, change, best_change)
        best_at = ca.if_else(better, k, best_at)
    chosen = ca.if_else(mandatory_at >= 0, mandatory_at, best_at)
    queried = [slot.valid * (code == WRAPPED) * (slot.start.key < mandatory_key)
               for slot, code in zip(slots, codes, strict=True)]
    return [chosen == k for k in range(len(slots))], queried
