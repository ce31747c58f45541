"""Moment arms of every muscle about chosen coordinates at named postures, as a table (mm)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from ..errors import ModelError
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
