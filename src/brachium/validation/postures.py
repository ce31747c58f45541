"""Postures for the geometry and strength analyses: (N, C) radians and metres, frames first.

A posture outside a coordinate's range is refused, naming the frame and coordinate (never
clamped); columns of coupled (dependent) and locked coordinates are not used and not checked.
A DataFrame is read by column name (radians unless ``attrs["in_degrees"]``); coordinates it
lacks take their default values.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..errors import InputError
from ..model import Model
from .units import coordinate_range, coordinate_value

RANGE_TOLERANCE = 1e-6      # rad or m beyond a coordinate's range still accepted


def as_postures(model: Model, q, what: str = "q", *, check_range: bool = True) -> np.ndarray:
    """Check and shape postures: (N, C) radians/metres, frames first; a single posture is (C,);
    a DataFrame by its column names."""
    if isinstance(q, pd.DataFrame):
        q = _from_frame(model, q, what)
    try:
        array = np.atleast_2d(np.asarray(q, dtype=float))
    except (TypeError, ValueError):
        raise InputError(f"{what}: expected numbers, shape (N, {len(model.coordinates)}) for "
                         f"coordinates {model.coordinate_names}; got {type(q).__name__}") from None
    n_coords = len(model.coordinates)
    if array.ndim != 2 or array.shape[1] != n_coords:
        raise InputError(f"{what} must have shape (N, {n_coords}) for coordinates "
                         f"{model.coordinate_names}, got {np.shape(q)}")
    if array.shape[0] == 0:
        raise InputError(f"{what}: no postures (0 frames)")
    bad = ~np.isfinite(array)
    if bad.any():
        frame, col = np.argwhere(bad)[0]
        raise InputError(f"{what}: frame {frame}, coordinate '{model.coordinate_names[col]}' is "
                         f"{array[frame, col]} (every value must be finite)")
    if check_range:
        check_ranges(model, array, what)
    return array


def check_ranges(model: Model, q: np.ndarray, what: str,
                 margin: float | dict[str, float] = RANGE_TOLERANCE, hint: str = "",
                 times: np.ndarray | None = None) -> None:
    """Every used coordinate of ``q`` (N, C) within its range widened by ``margin`` (rad or m;
    or per motion type, ``{"rotational": ..., "translational": ...}``); else an error naming
    the first frame (and its time) outside."""
    used = set(model.independent_coordinate_names)
    for i, c in enumerate(model.coordinates):
        if c.name not in used or c.locked:
            continue
        wide = margin[c.motion_type] if isinstance(margin, dict) else margin
        outside = np.flatnonzero((q[:, i] < c.range[0] - wide) | (q[:, i] > c.range[1] + wide))
        if outside.size:
            k = int(outside[0])
            at = f"frame {k}" + (f" (t = {times[k]:.6g} s)" if times is not None else "")
            raise InputError(f"{what}: {at}, coordinate '{c.name}' = "
                             f"{coordinate_value(c, q[k, i])} is outside its range "
                             f"{coordinate_range(c)}{hint}")


def _from_frame(model: Model, table: pd.DataFrame, what: str) -> np.ndarray:
    """(N, C) from a DataFrame whose columns name coordinates (defaults for the others)."""
    unknown = [str(c) for c in table.columns if c not in model.coordinate_names]
    if unknown:
        raise InputError(f"{what}: column(s) {unknown} are not coordinates of model "
                         f"'{model.name}' ({model.coordinate_names})")
    q = np.tile([c.default_value for c in model.coordinates], (len(table), 1))
    degrees = bool(table.attrs.get("in_degrees", False))
    for name in table.columns:
        i = model.coordinate_index(name)
        try:
            column = table[name].to_numpy(float)
        except (TypeError, ValueError):
            raise InputError(f"{what}: column '{name}' is not numbers") from None
        rotational = model.coordinates[i].motion_type == "rotational"
        q[:, i] = np.radians(column) if degrees and rotational else column
    return q
