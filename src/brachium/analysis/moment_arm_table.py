"""Moment arms of every muscle about chosen coordinates at named postures, as a table (mm)."""

from __future__ import annotations

import dataclasses
from collections.abc import Collection, Mapping, Sequence

import casadi as ca
import numpy as np
import pandas as pd

from ..errors import ModelError
from ..kinematics import coordinate_values
from ..model import Model
from .geometry import as_postures, moment_arms


def posture_from_degrees(model: Model, posture_deg: Mapping[str, float], *,
                         optional: Mapping[str, float] | None = None,
                         what: str = "posture") -> np.ndarray:
    """One posture (C,) in rad: the model's defaults, then ``optional`` values for the
    coordinates the model has, then ``posture_deg`` (every name must be a coordinate)."""
    names = model.coordinate_names
    q = np.array([c.default_value for c in model.coordinates])
    for name, value in (optional or {}).items():
        if name in names:
            q[names.index(name)] = np.radians(value)
    for name, value in posture_deg.items():
        if name not in names:
            raise ModelError(f"{what}: model '{model.name}' has no coordinate '{name}' "
                             f"(it has {names})")
        q[names.index(name)] = np.radians(value)
    return as_postures(model, q, what)[0]


def moment_arm_table(model: Model, posture_deg: Mapping[str, float], *,
                     coordinates: Sequence[str] | None = None,
                     muscles: Sequence[str] | None = None) -> pd.DataFrame:
    """Moment arms (mm, r = -dl/dq, positive drives the coordinate positive) at one posture.

    posture_deg: coordinate -> degrees; the others stay at the model's defaults.
    Returns one row per muscle (index ``muscle``) and one column per coordinate (default:
    the independent, unlocked coordinates); a muscle that does not cross a coordinate has 0."""
    q = posture_from_degrees(model, posture_deg)
    coordinates = list(coordinates) if coordinates is not None else [
        c.name for c in model.coordinates
        if c.name in model.independent_coordinate_names and not c.locked]
    columns = [model.coordinate_index(c) for c in coordinates]
    muscles = list(muscles) if muscles is not None else model.muscle_names
    rows = [model.muscle_names.index(model.muscle(m).name) for m in muscles]
    arms = 1000.0 * moment_arms(model, q[None, :])[0]
    table = pd.DataFrame(arms[np.ix_(rows, columns)], index=pd.Index(muscles, name="muscle"),
                         columns=coordinates)
    return table


def hold_couplers(model: Model, q, driven_by: Collection[str]) -> tuple[Model, np.ndarray]:
    """The model without the couplers driven by any coordinate in ``driven_by`` (their
    dependent coordinates become free), and the postures q (N, C) with those dependents at the
    values the couplers give there. Moment arms of the result about a driving coordinate are
    partial derivatives with the dependents held: for MoBL-ARMS and ``{"shoulder_elv"}``, the
    shoulder girdle (clavicle, scapula) fixed while the humerus moves, the glenohumeral moment
    arms that cadaver studies measure and Holzbaur et al. (2005) report."""
    q = as_postures(model, q)
    held = [c for c in model.couplers if set(c.independents) & set(driven_by)]
    symbols = ca.SX.sym("q", len(model.coordinates))
    values = coordinate_values(model, symbols)
    evaluate = ca.Function("coordinate_values", [symbols],
                           [ca.vertcat(*[values[n] for n in model.coordinate_names])])
    full = np.array(evaluate.map(len(q))(q.T)).T
    free = dataclasses.replace(model, couplers=tuple(c for c in model.couplers if c not in held))
    out = q.copy()
    for c in held:
        i = model.coordinate_index(c.dependent)
        out[:, i] = full[:, i]
    return free, out
