"""Body poses in ground as CasADi expressions of the coordinates."""

from __future__ import annotations

import casadi as ca

from ..errors import ModelError
from ..model import GROUND, Joint, Model
from .transforms import Transform, axis_rotation, offset_transform


def joint_transform(joint: Joint, values: dict[str, ca.SX]) -> Transform:
    """X_FM: the child offset frame M in the parent offset frame F.

    Rotations are applied in order as a body-fixed sequence about their axes; translations are
    along their axes in F."""
    R = ca.DM.eye(3)
    p = ca.DM.zeros(3, 1)
    for axis in joint.transform_axes:
        amount = axis.function(*(values[name] for name in axis.coordinates))
        if axis.kind == "rotation":
            R = ca.mtimes(R, axis_rotation(axis.axis, amount))
        else:
            p = p + amount * ca.DM(axis.axis) / float(ca.norm_2(ca.DM(axis.axis)))
    return Transform(R, p)


def coordinate_values(model: Model, q: ca.SX) -> dict[str, ca.SX]:
    """Every coordinate's value: q for independent coordinates (the default value for a locked
    one), the couplers' functions of them for dependent ones (resolved in dependency order)."""
    values = {c.name: ca.DM(c.default_value) if c.locked else q[i]
              for i, c in enumerate(model.coordinates)}
    pending = list(model.couplers)
    resolved = set(model.independent_coordinate_names)
    while pending:
        ready = [c for c in pending if all(n in resolved for n in c.independents)]
        if not ready:
            raise ModelError(f"model '{model.name}': couplers {[c.name for c in pending]} depend "
                             "on each other in a cycle")
        for c in ready:
            values[c.dependent] = c.scale_factor * c.function(*(values[n] for n in c.independents))
            resolved.add(c.dependent)
            pending.remove(c)
    return values


def body_transforms(model: Model, q: ca.SX, root: str = GROUND) -> dict[str, Transform]:
    """X_GB for every body: ground-from-body transforms, q ordered as model.coordinate_names
    (dependent coordinates are computed from the couplers). With ``root``, only the bodies
    distal to it, in its frame (cheaper where only relative positions matter)."""
    values = coordinate_values(model, q)
    poses = {root: Transform.identity()}
    pending = list(model.joints)
    while pending:
        ready = [j for j in pending if j.parent.body in poses]
        if not ready and root != GROUND:
            break
        if not ready:
            raise ModelError(f"model '{model.name}': joints {[j.name for j in pending]} are not "
                             "connected to ground")
        for joint in ready:
            if joint.child.body in poses:
                raise ModelError(f"model '{model.name}': body '{joint.child.body}' is the child of "
                                 "more than one joint (closed loops are not supported)")
            X_GF = poses[joint.parent.body] @ offset_transform(joint.parent.translation,
                                                                joint.parent.orientation)
            X_BM = offset_transform(joint.child.translation, joint.child.orientation)
            poses[joint.child.body] = X_GF @ joint_transform(joint, values) @ X_BM.inverse()
            pending.remove(joint)
    return poses


def common_root(model: Model, bodies) -> str:
    """The most distal body of which all ``bodies`` are descendants (or themselves)."""
    parent = {j.child.body: j.parent.body for j in model.joints}

    def chain(body):
        out = [body]
        while out[-1] in parent:
            out.append(parent[out[-1]])
        return out

    chains = [chain(b) for b in bodies]
    shared = set.intersection(*(set(c) for c in chains)) if chains else {GROUND}
    return next(b for b in chains[0] if b in shared) if chains else GROUND
