"""Joint reaction loads: the force and moment that a joint's parent applies to its child, at the
origin of the joint's frame on the child, with OpenSim's JointReaction column names.

Method: the joint is split by a massless frame and six virtual coordinates (three rotations, three
translations) that are zero along the motion. The load carried by the joint is then the
generalized force those coordinates need, τ_v = ID_v(q, q̇, q̈) − Σ_i r_{i,v} f_i: inverse
dynamics of the extended model less the muscles' generalized forces (their moment arms about the
virtual coordinates times their forces). At zero the virtual rotations are about the axes of the
child's joint frame through its origin and the translations along them, so τ_v is the moment and
force there, in that frame; they are rotated into ground, child or parent on request.
"""

from __future__ import annotations

import functools
from dataclasses import replace

import casadi as ca
import numpy as np
import pandas as pd

from ..analysis.geometry import evaluate_geometry
from ..compile import compile_model, path_bodies
from ..dynamics import compile_dynamics
from ..errors import InputError
from ..functions import LinearFunction
from ..kinematics.skeleton import body_transforms
from ..kinematics.transforms import offset_transform
from ..model import Body, Coordinate, Joint, Model, OffsetFrame, TransformAxis
from ..motion.inverse_dynamics import MotionStates, motion_states
from ..validation.tables import as_table

VIRTUAL = ("rx", "ry", "rz", "tx", "ty", "tz")
FRAMES = ("ground", "child", "parent")


def joint_reaction_forces(model: Model, motion, forces: pd.DataFrame,
                          joints: list[str] | None = None, *, expressed_in: str = "ground",
                          lowpass_hz: float | None = 6.0) -> pd.DataFrame:
    """Reaction loads per frame of ``motion`` (coordinates table or ``.mot``, smoothed as for
    inverse dynamics) for muscle ``forces`` (N; a column per muscle on the motion's frames, as
    ``StaticOptimizationResult.forces``). Accelerations are the motion's, so the loads are
    those of forces that reproduce it (OpenSim's JointReaction integrates forward instead)."""
    states = motion_states(model, motion, lowpass_hz=lowpass_hz)
    forces = as_table(forces, "forces")
    missing = [m for m in model.muscle_names if m not in forces.columns]
    if missing:
        raise InputError(f"forces: no column for muscle(s) {missing}")
    if len(forces) != len(states.times):
        raise InputError(f"forces: {len(forces)} rows for {len(states.times)} motion frames")
    if not np.allclose(forces.index.to_numpy(float), states.times, rtol=0, atol=1e-9):
        raise InputError("forces: their times are not the motion's frames (a frame NaN where "
                         "a solve failed is kept, a frame left out is not)")
    return joint_reactions(model, states, forces[model.muscle_names].to_numpy(), joints,
                           expressed_in=expressed_in)


def joint_reactions(model: Model, states: MotionStates, muscle_forces: np.ndarray,
                    joints: list[str] | None = None, *, expressed_in: str = "ground",
                    jit: bool | None = None, terms: dict | None = None) -> pd.DataFrame:
    """Reaction loads per frame of ``states`` for ``muscle_forces`` (N, M) in N. Columns
    ``<joint>_on_<child>_in_<frame>_{fx,fy,fz,mx,my,mz,px,py,pz}`` (N, N·m, m; p: the point,
    in ground). ``terms``: a cache joint → :func:`reaction_terms` (for these states and
    ``expressed_in``), filled as joints are computed, so repeated calls with other forces
    cost one product each."""
    if expressed_in not in FRAMES:
        raise InputError(f"expressed_in '{expressed_in}': expected one of {FRAMES}")
    names = [j.name for j in model.joints]
    joints = joints or names
    unknown = [j for j in joints if j not in names]
    if unknown:
        raise InputError(f"joint(s) {unknown} are not in model '{model.name}' ({names})")
    forces = np.nan_to_num(np.asarray(muscle_forces, float))
    terms = {} if terms is None else terms
    columns = {}
    for name in joints:
        joint = model.joints[names.index(name)]
        if name not in terms:
            terms[name] = reaction_terms(model, name, states, expressed_in, jit)
        base, per_force, point = terms[name]
        load = base + np.einsum("nkm,nm->nk", per_force, forces)
        prefix = f"{name}_on_{joint.child.body}_in_{expressed_in}"
        for k, label in enumerate(("fx", "fy", "fz", "mx", "my", "mz")):
            columns[f"{prefix}_{label}"] = load[:, (k + 3) % 6]
        for k, axis in enumerate("xyz"):
            columns[f"{prefix}_p{axis}"] = point[:, k]
    return pd.DataFrame(columns, index=pd.Index(states.times, name="time"))


def reaction_terms(model: Model, joint_name: str, states: MotionStates,
                   expressed_in: str = "ground", jit: bool | None = None):
    """The reaction load is affine in the muscle forces f: load = base + per_force @ f. Returns
    base (N, 6: moment then force, N·m and N), per_force (N, 6, M) and the point (N, 3, in
    ground), with the load in the axes of ``expressed_in``."""
    joint = next(j for j in model.joints if j.name == joint_name)
    split = split_joint(model, joint.name)
    dynamics = compile_dynamics(split)
    virtual = [f"{joint.name}_{v}" for v in VIRTUAL]
    q = _extend(model, split, states.q)
    free = list(dynamics.coordinates)
    q_free = q[:, [split.coordinate_index(c) for c in free]]
    speed, accel = (np.zeros((len(q), len(free))) for _ in range(2))
    for k, c in enumerate(states.coordinates):
        speed[:, free.index(c)], accel[:, free.index(c)] = states.qdot[:, k], states.qddot[:, k]
    n = len(q)
    tau = np.array(dynamics.inverse.map(n)(q_free.T, speed.T, accel.T)).T.reshape(n, -1)
    crossing = [model.muscle_names.index(m) for m in split.muscle_names]
    per_force = np.zeros((n, len(model.muscles), 6))
    if crossing:
        _, arms = evaluate_geometry(compile_model(split, jit=jit), q)
        per_force[:, crossing] = -arms[:, :, [split.coordinate_index(v) for v in virtual]]
    base = tau[:, [free.index(v) for v in virtual]]
    frames = [np.array(a).T for a in frame_rotations(split, joint).map(n)(q.T)]
    R_GM, point = frames[0].reshape(n, 3, 3), frames[1]
    R = R_GM
    if expressed_in != "ground":
        R_GB = frames[2 if expressed_in == "child" else 3].reshape(n, 3, 3)
        R = np.einsum("nji,njk->nik", R_GB, R_GM)               # R_BM = R_GBᵀ R_GM
    rotate = lambda v: np.einsum("nij,n...j->n...i", R, v)      # noqa: E731
    base = np.hstack([rotate(base[:, :3]), rotate(base[:, 3:])])
    per_force = np.concatenate([rotate(per_force[:, :, :3]), rotate(per_force[:, :, 3:])],
                               axis=2).transpose(0, 2, 1)
    return base, per_force, point


def _extend(model: Model, split: Model, q: np.ndarray) -> np.ndarray:
    """(N, C') coordinates of the split model: the model's values, virtual ones zero."""
    out = np.zeros((len(q), len(split.coordinates)))
    for i, name in enumerate(model.coordinate_names):
        out[:, split.coordinate_index(name)] = q[:, i]
    return out


@functools.lru_cache(maxsize=32)
def frame_rotations(split: Model, joint: Joint) -> ca.Function:
    """q -> (R_GM (column-major 9), origin of M in ground, R_G,child, R_G,parent)."""
    q = ca.SX.sym("q", len(split.coordinates))
    poses = body_transforms(split, q)
    X_M = poses[joint.child.body] @ offset_transform(joint.child.translation,
                                                      joint.child.orientation)
    parent = poses[joint.parent.body]
    return ca.Function("reaction_frames", [q], [ca.vec(X_M.R.T), X_M.p,
                                                ca.vec(poses[joint.child.body].R.T),
                                                ca.vec(parent.R.T)])


@functools.lru_cache(maxsize=32)
def split_joint(model: Model, name: str) -> Model:
    """``model`` with joint ``name`` split: parent → (the joint) → massless frame → (three
    rotations and three translations, all zero) → child; only the muscles that cross the joint
    (path bodies on both sides) are kept."""
    joints = list(model.joints)
    k = [j.name for j in joints].index(name)
    joint = joints[k]
    frame = f"{name}_reaction_frame"
    first = replace(joint, child=OffsetFrame(frame))
    coords = tuple(Coordinate(f"{name}_{v}", "rotational" if v[0] == "r" else "translational",
                              0.0, (-0.01, 0.01)) for v in VIRTUAL)
    axes = tuple(TransformAxis("rotation" if v[0] == "r" else "translation",
                               tuple(float(i == "xyz".index(v[1])) for i in range(3)),
                               (c.name,), LinearFunction(1.0, 0.0))
                 for v, c in zip(VIRTUAL, coords, strict=True))
    second = Joint(f"{name}_reaction", OffsetFrame(frame), joint.child, coords, axes)
    distal = _subtree(model, joint.child.body)
    crossing = tuple(m for m in model.muscles
                     if 0 < len(path_bodies(model, m) & distal) < len(path_bodies(model, m)))
    return replace(model, bodies=model.bodies + (Body(frame),), muscles=crossing,
                   joints=tuple(joints[:k] + [first, second] + joints[k + 1:]))


def _subtree(model: Model, body: str) -> set[str]:
    """``body`` and every body distal to it."""
    found, grew = {body}, True
    while grew:
        more = {j.child.body for j in model.joints if j.parent.body in found} - found
        found |= more
        grew = bool(more)
    return found
