"""Seed 000's geometric moment arm (its eq. 5): from the line of action and the joint centre,
as a check on the exact definition r = -dl/dq for muscles with straight-line paths.

For a hinge with unit axis k through the joint centre c, a path segment from A (on the proximal
side of the joint) to B (distal side) with unit direction u = (B - A)/|B - A| has the signed
moment arm  k · ((c - A) × u), which equals -dl/dq exactly for straight segments; eq. 5's
|u × (c - A)| is its magnitude when the line of action is perpendicular to the axis. A path's
moment arm sums the segments that cross the joint.
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from ..errors import ModelError
from ..kinematics import body_transforms, coordinate_values
from ..kinematics.transforms import offset_transform
from ..model import ConditionalPathPoint, Model
from ..path.geometry_path import point_position
from .geometry import as_postures


def _hinge(model: Model, coordinate: str):
    """The joint of a one-rotation coordinate, its axis in the joint's parent frame."""
    for joint in model.joints:
        rotations = [a for a in joint.transform_axes
                     if a.kind == "rotation" and coordinate in a.coordinates]
        if rotations:
            if len(rotations) != 1 or len(rotations[0].coordinates) != 1:
                break
            return joint, rotations[0]
    raise ModelError(f"coordinate '{coordinate}' is not a single-axis hinge; the geometric moment "
                     "arm needs one")


def _distal_bodies(model: Model, joint) -> set[str]:
    distal, grown = {joint.child.body}, True
    while grown:
        grown = False
        for j in model.joints:
            if j.parent.body in distal and j.child.body not in distal:
                distal.add(j.child.body)
                grown = True
    return distal


def geometric_moment_arms(model: Model, q, coordinate: str, *, perpendicular: bool = False):
    """Moment arms (m), shape (N, M), of straight-line paths about the hinge ``coordinate``.

    perpendicular=True gives eq. 5 as printed, |u × (c - A)| with the sign of the axial
    moment. Muscles with wrap objects or conditional points get NaN (use moment_arms)."""
    q = as_postures(model, q)
    f = _geometric_function(model, coordinate, perpendicular)
    return np.array(f.map(len(q))(q.T)).T


@functools.lru_cache(maxsize=32)
def _geometric_function(model: Model, coordinate: str, perpendicular: bool) -> ca.Function:
    """q -> geometric moment arms (M), built once per model, coordinate and variant."""
    joint, axis = _hinge(model, coordinate)
    distal = _distal_bodies(model, joint)
    qs = ca.SX.sym("q", len(model.coordinates))
    poses = body_transforms(model, qs)
    values = coordinate_values(model, qs)
    X_GF = poses[joint.parent.body] @ offset_transform(joint.parent.translation,
                                                       joint.parent.orientation)
    centre = X_GF.p
    k = ca.mtimes(X_GF.R, ca.DM(axis.axis) / float(np.linalg.norm(axis.axis)))
    arms = []
    for muscle in model.muscles:
        points = muscle.path.points
        if muscle.path.wraps or any(isinstance(p, ConditionalPathPoint) for p in points):
            arms.append(ca.DM(np.nan))
            continue
        total = ca.DM(0)
        for a, b in zip(points[:-1], points[1:], strict=True):
            if (a.body in distal) == (b.body in distal):
                continue
            A, B = point_position(a, poses, values), point_position(b, poses, values)
            sign = 1.0 if b.body in distal else -1.0          # u from the proximal point
            u = sign * (B - A) / ca.norm_2(B - A)
            proximal = A if sign > 0 else B
            lever = ca.cross(centre - proximal, u)
            axial = ca.dot(k, lever)
            total += ca.sign(axial) * ca.norm_2(lever) if perpendicular else axial
        arms.append(total)
    return ca.Function("geometric_moment_arms", [qs], [ca.vertcat(*arms)])
