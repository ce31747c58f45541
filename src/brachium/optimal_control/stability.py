"""The glenohumeral stability cone as a path constraint of optimal control: seed 001's ψ ≤ 0,
held at every node of a movement instead of frame by frame.

The reaction on the joint's child side, in the parent's frame (the scapula's for the glenoid):

    F(x, u) = F_inertia(q, q̇, q̈) + Σ_m f_m d_m(q)

F_inertia is the force rows of the split joint's inverse dynamics
(:mod:`brachium.load_sharing.joint_reaction`), exact and symbolic, at the accelerations q̈ of the
muscle-driven ODE; f_m the tendon forces; d_m the force one newton of tension in muscle m applies
to the child side. A wrapping path's d_m has the same corners as its length, so each muscle's d_m
is fitted, like its path (:func:`brachium.fit_paths`), by polynomials of the coordinates it
crosses: one per component, least squares on the model's own d_m at sampled postures.

The constraint rows are the cone's normals (:meth:`Glenoid.cone_rows`, unit length) dotted with
F in units of 100 N: each ≤ 0 (less a margin of 1e-6 for the solvers' tolerance) keeps the
reaction inside the inscribed pyramid, so the stability ratio is ≥ 0 at every node.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import casadi as ca
import numpy as np
import pandas as pd

from ..compile import crossed_coordinates
from ..dynamics import compile_dynamics, free_coordinates, full_coordinate_vector
from ..load_sharing.joint_reaction import frame_rotations, reaction_terms, split_joint
from ..load_sharing.stability import Glenoid
from ..model import Model
from ..motion.inverse_dynamics import MotionStates
from ..motion.muscle_ode import muscle_driven_ode
from ..path.function_path import (
    polynomial_basis,
    polynomial_exponents,
    polynomial_expression,
    scaled_least_squares,
)
from .problem import PathConstraint

FORCE_UNIT = 100.0
"""N: the reaction's unit in the constraint rows (keeps them of order one for IPOPT)."""
CONE_MARGIN = 1e-6
"""Each cone row is held at or below −CONE_MARGIN (units of :data:`FORCE_UNIT`): IPOPT and
the rest state's QP meet constraints to about 1e-8 and 1e-15, which on the cone's edge leaves
the stability ratio at −1e-8."""


@dataclass(frozen=True)
class LineOfAction:
    """Muscle ``muscle``'s force on the child side of ``joint`` per newton of tension, in the
    parent's frame: three polynomials (``coefficients`` (3, T), OpenSim's term order) of order
    ``order`` in ``coordinates``; ``rms``: their fitting error (N per N of tension) at postures
    not fitted."""

    muscle: str
    joint: str
    coordinates: tuple[str, ...]
    order: int
    coefficients: tuple[tuple[float, ...], ...]
    rms: float

    def expression(self, values: dict[str, ca.SX]) -> ca.SX:
        """The force per newton (3,) at the coordinate ``values`` (by name)."""
        x = [values[name] for name in self.coordinates]
        return ca.vertcat(*(polynomial_expression(c, self.order, x) for c in self.coefficients))


def fit_lines_of_action(model: Model, joint: str, postures: np.ndarray, order: int = 4,
                        check: np.ndarray | None = None) -> tuple[LineOfAction, ...]:
    """Every muscle of ``model`` that crosses ``joint``: its line of action fitted at
    ``postures`` (N, C), the errors measured at ``check`` (default: every other fitted posture
    is held out and the rest fitted)."""
    if check is None:
        check, postures = postures[1::2], postures[0::2]
    per_force = _per_force(model, joint, np.vstack([postures, check]))
    fitted, held = per_force[:len(postures)], per_force[len(postures):]
    free = [model.coordinate_index(c) for c in free_coordinates(model)]
    crossing = split_joint(model, joint).muscle_names
    lines = []
    for m, muscle in enumerate(model.muscles):
        if muscle.name not in crossing:
            continue
        crosses = crossed_coordinates(model, muscle)
        columns = [i for i in free if model.coordinates[i].name in crosses]
        exponents = polynomial_exponents(len(columns), order)
        coefficients = scaled_least_squares(
            polynomial_basis(postures[:, columns], exponents)[0], fitted[:, :, m])
        gap = polynomial_basis(check[:, columns], exponents)[0] @ coefficients - held[:, :, m]
        lines.append(LineOfAction(muscle.name, joint,
                                  tuple(model.coordinates[i].name for i in columns), order,
                                  tuple(tuple(row) for row in coefficients.T.tolist()),
                                  float(np.sqrt(np.mean(np.sum(gap**2, axis=1))))))
    return tuple(lines)


def _per_force(model: Model, joint: str, q: np.ndarray) -> np.ndarray:
    """(N, 3, M) each muscle's force on the child side per newton of tension, parent frame."""
    names = free_coordinates(model)
    still = np.zeros((len(q), len(names)))
    states = MotionStates(np.arange(len(q), dtype=float), tuple(names), q, still, still,
                          still)
    return reaction_terms(model, joint, states, "parent")[1][:, 3:, :]


@functools.lru_cache(maxsize=8)
def reaction_terms_function(model: Model, joint: str, lines: tuple[LineOfAction, ...]
                            ) -> ca.Function:
    """(q, q̇, q̈) of ``model``'s free coordinates -> (F_inertia (3,), D (3, M)): the reaction
    force on the child side of ``joint`` in the parent frame is F_inertia + D f for tendon
    forces f (N; the columns of muscles that do not cross the joint are zero), built once per
    model, joint and ``lines`` (the crossing muscles' fitted lines of action,
    :func:`fit_lines_of_action`)."""
    names = free_coordinates(model)
    q, qdot, qddot = (ca.SX.sym(s, len(names)) for s in ("q", "qdot", "qddot"))
    split = split_joint(replace(model, muscles=()), joint)      # its bodies and joints only
    dynamics = compile_dynamics(split)

    def on_split(values):
        return ca.vertcat(*(values[names.index(c)] if c in names else 0
                            for c in dynamics.coordinates))

    tau = dynamics.inverse(on_split(q), on_split(qdot), on_split(qddot))
    virtual = [dynamics.coordinates.index(f"{joint}_t{a}") for a in "xyz"]
    R_GM, _, _, R_GP = frame_rotations(split, next(j for j in model.joints
                                                    if j.name == joint))(
        full_coordinate_vector(split, names, q))
    R_PM = ca.mtimes(ca.reshape(R_GP, 3, 3), ca.reshape(R_GM, 3, 3).T)  # reshape gives Rᵀ
    values = dict(zip(model.coordinate_names,
                      ca.vertsplit(full_coordinate_vector(model, names, q)), strict=True))
    columns = [ca.SX.zeros(3, 1) for _ in model.muscles]
    for line in lines:
        columns[model.muscle_names.index(line.muscle)] = line.expression(values)
    return ca.Function(f"{joint}_reaction_terms", [q, qdot, qddot],
                       [ca.mtimes(R_PM, tau[virtual]), ca.horzcat(*columns)], {"cse": True})


@functools.lru_cache(maxsize=8)
def reaction_function(model: Model, joint: str, lines: tuple[LineOfAction, ...]
                      ) -> ca.Function:
    """(x, u) -> the reaction force on the child side of ``joint``, parent frame (N), for the
    states and controls of ``model``'s muscle-driven ODE (implicit form, as optimal control's),
    at the ODE's accelerations and tendon forces."""
    system = muscle_driven_ode(model, implicit=True)
    x, u = ca.SX.sym("x", system.rhs.nnz_in(0)), ca.SX.sym("u", system.rhs.nnz_in(1))
    n = len(system.coordinates)
    base, per_force = reaction_terms_function(model, joint, lines)(
        x[:n], x[n:2 * n], system.rhs(x, u)[n:2 * n])
    return ca.Function(f"{joint}_reaction", [x, u],
                       [base + ca.mtimes(per_force, system.tendon(x))], {"cse": True})


def static_cone_rows(model: Model, glenoid: Glenoid, lines: tuple[LineOfAction, ...],
                     q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """G (K, M), h (K,) with G f <= h for the tendon forces f (N) that keep the reaction at
    rest at the free coordinates ``q`` (rad) inside the cone (unit normals, F in units of
    :data:`FORCE_UNIT`, rows held at −:data:`CONE_MARGIN`)."""
    still = np.zeros(len(q))
    base, per_force = (np.array(v) for v in reaction_terms_function(
        model, glenoid.joint, lines)(q, still, still))
    rows = _unit_rows(glenoid)
    return rows @ per_force / FORCE_UNIT, -(rows @ base.ravel()) / FORCE_UNIT - CONE_MARGIN


def _unit_rows(glenoid: Glenoid) -> np.ndarray:
    rows = glenoid.cone_rows()
    return rows / np.linalg.norm(rows, axis=1, keepdims=True)


def stability_constraint(model: Model, glenoid: Glenoid, lines: tuple[LineOfAction, ...]
                         ) -> PathConstraint:
    """The cone of ``glenoid`` as a path constraint: every normal g_k · F ≤ 0 (unit g_k, F in
    units of :data:`FORCE_UNIT`)."""
    reaction = reaction_function(model, glenoid.joint, lines)
    x, u = ca.SX.sym("x", reaction.nnz_in(0)), ca.SX.sym("u", reaction.nnz_in(1))
    rows = _unit_rows(glenoid)
    cone = ca.mtimes(ca.DM(rows), reaction(x, u) / FORCE_UNIT)
    labels = tuple(f"normal {k} at {math.degrees(2 * math.pi * k / len(rows)):.0f} deg"
                   for k in range(len(rows)))
    return PathConstraint(f"glenohumeral stability of '{glenoid.joint}'",
                          ca.Function("stability_cone", [x, u], [cone]), labels,
                          upper=-CONE_MARGIN)


def stability_along(model: Model, glenoid: Glenoid, lines: tuple[LineOfAction, ...],
                    states: pd.DataFrame, controls: pd.DataFrame) -> pd.DataFrame:
    """Per node: the reaction on the child side of the glenoid's joint in the parent frame
    (``fx, fy, fz``, N; ``compression`` along the glenoid's normal, N) and the stability ratio
    (:meth:`Glenoid.stability_ratio`)."""
    reaction = reaction_function(model, glenoid.joint, lines)
    force = np.array(reaction.map(len(states))(states.to_numpy().T, controls.to_numpy().T)).T
    normal = glenoid.axes()[2]
    return pd.DataFrame({"fx": force[:, 0], "fy": force[:, 1], "fz": force[:, 2],
                         "compression": force @ normal,
                         "stability_ratio": glenoid.stability_ratio(force)},
                        index=states.index)
