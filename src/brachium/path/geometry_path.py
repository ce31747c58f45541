"""Muscle-tendon length of a path as a CasADi expression of the coordinates.

Reproduces OpenSim's ``GeometryPath``: the active path points (conditional points switch on
inside their coordinate range), then each ``PathWrap`` in turn wraps one segment of the current
path (the first segment that must wrap, else the wrapped segment that lengthens the path least),
inserting its two tangent points; with several wraps the wrap set is applied in PASSES passes, so
that each wrap sees the tangent points of the others. The length is the sum of straight segments
plus the surface arcs.

Discrete choices (which points are active, which segment a wrap takes) are ``if_else`` branches,
so one expression covers every posture. To keep it small, a wrap is only offered segments whose
straight line comes near its surface somewhere in the coordinate ranges (checked on sampled
postures when the model is compiled); ``prune=False`` offers every segment in range.

Departures from OpenSim: OpenSim repeats the wrap set (up to 8 passes) until its length value
changes by less than 0.5 mm, but that value is not always the length of the path it built (see
the README); we run 3 passes, which reproduce OpenSim's built TRIlong path to 0.024 mm at 300
random arm26 postures (2 passes leave 0.57 mm, 4 passes 0.46 mm). OpenSim's swap of the first
two wraps after a failed first pass is not reproduced.
"""

from __future__ import annotations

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
from .segment_wrap import SegmentWrap
from .wrap_cylinder import wrap_cylinder
from .wrap_ellipsoid import ellipsoid_code, wrap_ellipsoid
from .wrap_sphere import wrap_sphere
from .wrap_torus import wrap_torus

MANDATORY, WRAPPED = 3, 2
PASSES = 3   # passes over the wrap set for paths with several wraps (see the module docstring)


@dataclass(frozen=True)
class _Node:
    """A point of the current path: ground position, 0/1 activity, and bookkeeping.

    ``point`` is the index of the original path point it is, or (for wrap tangent points) of the
    original point it precedes; ``second`` marks the second tangent point of a wrap, whose segment
    from the first is the surface arc ``arc``."""

    position: ca.SX
    active: ca.SX
    point: int
    owner: int | None = None
    second: bool = False
    arc: ca.SX | float = 0.0


SegmentFilter = Callable[[int, int], bool]   # (wrap index, original end point) -> may wrap there


def path_length(model: Model, path: GeometryPath, poses: dict[str, Transform], q: ca.SX,
                may_wrap: SegmentFilter | None = None) -> ca.SX:
    """Length (m) of ``path`` at the posture whose body poses are ``poses``."""
    nodes = _point_nodes(model, path, poses, q)
    wraps = [w for w in path.wraps if model.wrap_object(w.wrap_object).active]
    passes = PASSES if len(wraps) > 1 else 1
    for _ in range(passes):
        for index, wrap in enumerate(wraps):
            nodes = _apply_wrap(model, path, nodes, index, wrap, poses, len(wraps) == 1, may_wrap)
    return _length(nodes)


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
        active = ca.DM(1)
        if isinstance(point, ConditionalPathPoint):
            value = values[point.coordinate]
            active = (value >= point.range[0]) * (value <= point.range[1])
        nodes.append(_Node(point_position(point, poses, values), active, i))
    return nodes


def _length(nodes: list[_Node]) -> ca.SX:
    total = ca.DM(0)
    previous = nodes[0].position
    for node in nodes[1:]:
        piece = node.arc if node.second else ca.norm_2(node.position - previous)
        total = total + ca.if_else(node.active, piece, 0.0)   # an unused wrap point may be NaN
        previous = ca.if_else(node.active, node.position, previous)
    return total


def _wrap_frame(model: Model, wrap: WrapObject, poses) -> Transform:
    X_BW = Transform(body_fixed_xyz(wrap.xyz_body_rotation), ca.DM(wrap.translation))
    return poses[wrap.body] @ X_BW


def _segment_wrap(obj: WrapObject, assignment: PathWrap, p1, p2, single: bool) -> SegmentWrap:
    if isinstance(obj, WrapCylinder):
        return wrap_cylinder(p1, p2, radius=obj.radius, length=obj.length, quadrant=obj.quadrant,
                             single_wrap=single)
    if isinstance(obj, WrapSphere):
        return wrap_sphere(p1, p2, radius=obj.radius, quadrant=obj.quadrant)
    if isinstance(obj, WrapTorus):
        return wrap_torus(p1, p2, inner_radius=obj.inner_radius, outer_radius=obj.outer_radius,
                          quadrant=obj.quadrant, single_wrap=single)
    return wrap_ellipsoid(p1, p2, dimensions=obj.dimensions, quadrant=obj.quadrant,
                          method=assignment.method)


def _range(path: GeometryPath, wrap: PathWrap) -> tuple[int, int]:
    first, last = wrap.range
    n = len(path.points)
    return (first - 1 if first >= 1 else 0), (last - 1 if last >= 1 else n - 1)


def _apply_wrap(model, path, nodes, index, wrap, poses, single, may_wrap) -> list[_Node]:
    """Remove this wrap's tangent points, find the segment it wraps, insert new tangent points."""
    nodes = [n for n in nodes if n.owner != index]
    obj = model.wrap_object(wrap.wrap_object)
    X_GW = _wrap_frame(model, obj, poses)
    X_WG = X_GW.inverse()
    segments = _candidate_segments(path, nodes, wrap, index, may_wrap)
    if isinstance(obj, WrapEllipsoid):
        placed = _place_ellipsoid(obj, wrap, segments, X_GW, X_WG)
    else:
        placed = _place_each(obj, wrap, segments, X_GW, X_WG, single)
    return _insert(nodes, placed, index)


def _candidate_segments(path, nodes, wrap, index, may_wrap):
    """(list position of the segment's end node, start point, end point, 0/1 validity) for every
    segment between consecutive active points within the wrap's range."""
    first, last = _range(path, wrap)
    segments = []
    previous, has_previous = None, ca.DM(0)
    for k, node in enumerate(nodes):
        if node.point < first or node.point > last:
            continue
        offered = previous is not None and not node.second and node.point > first and (
            may_wrap is None or may_wrap(index, node.point))
        if offered:
            segments.append((k, previous, node.position, node.active * has_previous))
        previous = node.position if previous is None else ca.if_else(node.active, node.position,
                                                                     previous)
        has_previous = ca.fmax(has_previous, node.active)
    return segments


def _place_each(obj, wrap, segments, X_GW, X_WG, single):
    """Wrap every candidate segment and choose by OpenSim's rule (cylinders: cheap, and a
    constrained cylinder's choice needs each candidate's length change)."""
    results, codes, changes = [], [], []
    for _, start, end, _ in segments:
        result = _segment_wrap(obj, wrap, X_WG.apply(start), X_WG.apply(end), single)
        r1, r2 = X_GW.apply(result.r1), X_GW.apply(result.r2)
        changes.append(ca.norm_2(start - r1) + result.arc_length + ca.norm_2(r2 - end)
                       - ca.norm_2(start - end))
        codes.append(result.code)
        results.append((r1, r2, result.arc_length))
    weights = _selection([s[3] for s in segments], codes, changes)
    return [(s[0], w, *r) for s, w, r in zip(segments, weights, results, strict=True)]


def _place_ellipsoid(obj, wrap, segments, X_GW, X_WG):
    """An ellipsoid wraps the first candidate segment that crosses it: choose by the cheap
    crossing test, then wrap only the chosen segment."""
    if not segments:
        return []
    codes = [ellipsoid_code(X_WG.apply(start), X_WG.apply(end), dimensions=obj.dimensions)
             for _, start, end, _ in segments]
    weights = _selection([s[3] for s in segments], codes, [ca.DM(0)] * len(segments))
    start, end = segments[-1][1], segments[-1][2]
    for (_, s_start, s_end, _), weight in zip(segments[:-1], weights[:-1], strict=True):
        start = ca.if_else(weight, s_start, start)
        end = ca.if_else(weight, s_end, end)
    result = _segment_wrap(obj, wrap, X_WG.apply(start), X_WG.apply(end), False)
    r1, r2 = X_GW.apply(result.r1), X_GW.apply(result.r2)
    return [(s[0], w, r1, r2, result.arc_length) for s, w in zip(segments, weights, strict=True)]


def _selection(valid, codes, changes) -> list[ca.SX]:
    """OpenSim's rule as 0/1 weights: the first mandatory wrap, else the least length change."""
    takes, found_mandatory, best = [], ca.DM(0), ca.DM(ca.inf)
    for ok, code, change in zip(valid, codes, changes, strict=True):
        mandatory = ok * (code == MANDATORY) * (1 - found_mandatory)
        better = ok * (code == WRAPPED) * (1 - found_mandatory) * (change < best)
        take = ca.fmax(mandatory, better)
        takes.append(take)
        found_mandatory = ca.fmax(found_mandatory, mandatory)
        best = ca.if_else(take, change, best)
    weights, later = [], ca.DM(0)
    for take in reversed(takes):
        weights.append(take * (1 - later))
        later = ca.fmax(later, take)
    return weights[::-1]


def _insert(nodes, placed, index) -> list[_Node]:
    """Insert each candidate's tangent points before its end node, active with its weight."""
    out = list(nodes)
    for k, weight, r1, r2, arc in sorted(placed, key=lambda c: -c[0]):
        point = nodes[k].point
        out[k:k] = [_Node(r1, weight, point, owner=index),
                    _Node(r2, weight, point, owner=index, second=True, arc=arc)]
    return out
