"""Muscle-tendon length of a path as a CasADi expression of the coordinates.

Reproduces OpenSim's ``GeometryPath``: the active path points (conditional points switch on
inside their coordinate range), then each ``PathWrap`` in turn wraps one segment of the current
path (the first segment that must wrap, else the wrapped segment that lengthens the path least),
inserting its two tangent points; with several wraps the wrap set is applied in two passes so that
each wrap sees the tangent points of the others. The length is the sum of straight segments plus
the surface arcs.

Discrete choices (which points are active, which segment a wrap takes) are ``if_else`` branches,
so one expression covers every posture. To keep it small, a wrap is only offered segments whose
straight line comes near its surface somewhere in the coordinate ranges (checked on sampled
postures when the model is compiled); ``prune=False`` offers every segment in range.

Departures from OpenSim: two passes always (OpenSim repeats until the length changes by less
than 0.5 mm, up to 8 passes); OpenSim's swap of the first two wraps after a failed first pass is
not reproduced.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import casadi as ca

from ..kinematics import Transform
from ..kinematics.transforms import body_fixed_xyz
from ..model import ConditionalPathPoint, GeometryPath, Model, PathWrap, WrapCylinder, WrapObject
from .segment_wrap import SegmentWrap
from .wrap_cylinder import wrap_cylinder
from .wrap_ellipsoid import wrap_ellipsoid

MANDATORY, WRAPPED = 3, 2
PASSES_WITH_SEVERAL_WRAPS = 2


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
    passes = PASSES_WITH_SEVERAL_WRAPS if len(wraps) > 1 else 1
    for _ in range(passes):
        for index, wrap in enumerate(wraps):
            nodes = _apply_wrap(model, path, nodes, index, wrap, poses, len(wraps) == 1, may_wrap)
    return _length(nodes)


def _point_nodes(model, path, poses, q) -> list[_Node]:
    nodes = []
    names = model.coordinate_names
    for i, point in enumerate(path.points):
        position = poses[point.body].apply(ca.DM(point.location))
        active = ca.SX(1)
        if isinstance(point, ConditionalPathPoint):
            value = q[names.index(point.coordinate)]
            active = (value >= point.range[0]) * (value <= point.range[1])
        nodes.append(_Node(position, active, i))
    return nodes


def _length(nodes: list[_Node]) -> ca.SX:
    total = ca.SX(0)
    previous = nodes[0].position
    for node in nodes[1:]:
        piece = node.arc if node.second else ca.norm_2(node.position - previous)
        total = total + ca.if_else(node.active, piece, 0.0)   # an unused wrap point may be NaN
        previous = ca.if_else(node.active, node.position, previous)
    return total


def _wrap_frame(model: Model, wrap: WrapObject, poses) -> Transform:
    X_BW = Transform(ca.SX(body_fixed_xyz(wrap.xyz_body_rotation)), ca.SX(ca.DM(wrap.translation)))
    return poses[wrap.body] @ X_BW


def _segment_wrap(obj: WrapObject, assignment: PathWrap, p1, p2, single: bool) -> SegmentWrap:
    if isinstance(obj, WrapCylinder):
        return wrap_cylinder(p1, p2, radius=obj.radius, length=obj.length, quadrant=obj.quadrant,
                             single_wrap=single)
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
    first, last = _range(path, wrap)
    candidates = []   # (node position in list, SegmentWrap, valid, length change)
    previous, has_previous = None, ca.SX(0)
    for k, node in enumerate(nodes):
        if node.point < first or node.point > last:
            continue
        offered = previous is not None and not node.second and node.point > first and (
            may_wrap is None or may_wrap(index, node.point))
        if offered:
            p1, p2 = X_WG.apply(previous), X_WG.apply(node.position)
            result = _segment_wrap(obj, wrap, p1, p2, single)
            r1, r2 = X_GW.apply(result.r1), X_GW.apply(result.r2)
            change = (ca.norm_2(previous - r1) + result.arc_length + ca.norm_2(r2 - node.position)
                      - ca.norm_2(previous - node.position))
            valid = node.active * has_previous
            candidates.append((k, replace(result, r1=r1, r2=r2), valid, change))
        previous = node.position if previous is None else ca.if_else(node.active, node.position,
                                                                     previous)
        has_previous = ca.fmax(has_previous, node.active)
    return _insert(nodes, candidates, index)


def _selection(candidates) -> list[ca.SX]:
    """OpenSim's rule as 0/1 weights: the first mandatory wrap, else the least length change."""
    takes, found_mandatory, best = [], ca.SX(0), ca.SX(ca.inf)
    for _, result, valid, change in candidates:
        mandatory = valid * (result.code == MANDATORY) * (1 - found_mandatory)
        better = valid * (result.code == WRAPPED) * (1 - found_mandatory) * (change < best)
        take = ca.fmax(mandatory, better)
        takes.append(take)
        found_mandatory = ca.fmax(found_mandatory, mandatory)
        best = ca.if_else(take, change, best)
    weights, later = [], ca.SX(0)
    for take in reversed(takes):
        weights.append(take * (1 - later))
        later = ca.fmax(later, take)
    return weights[::-1]


def _insert(nodes, candidates, index) -> list[_Node]:
    weights = _selection(candidates)
    out = list(nodes)
    for (k, result, _, _), weight in sorted(zip(candidates, weights, strict=True),
                                            key=lambda c: -c[0][0]):
        point = nodes[k].point
        first = _Node(result.r1, weight, point, owner=index)
        second = _Node(result.r2, weight, point, owner=index, second=True, arc=result.arc_length)
        out[k:k] = [first, second]
    return out
