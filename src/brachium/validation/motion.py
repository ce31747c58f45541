"""Motion tables (coordinates over time) → the model's coordinates, rad and m.

Rules, in the order they are checked:

* a DataFrame indexed by increasing time (s), numeric columns named after coordinates;
* every free coordinate (independent, not locked) has a column: a missing one is an error, never
  taken as 0 or its default (coupled and locked coordinates may be left out);
* values are finite;
* units follow OpenSim's header rule (``io.read_storage`` sets ``attrs["in_degrees"]``); a table
  in radians whose rotational values reach beyond 2π cannot be radians, and is refused with the
  likely cause (a file in degrees without ``inDegrees=yes``);
* each frame lies within the coordinates' ranges widened by :data:`RANGE_MARGIN` (measured
  motions stray a little beyond them); ``check_range=False`` takes it as it is.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from ..io.storage import read_storage
from ..model import Model
from .paths import input_file
from .postures import check_ranges
from .tables import as_table, check_finite, row_place, source_of

RANGE_MARGIN = {"rotational": math.radians(1.0), "translational": 1e-3}
"""How far (rad, m) a motion may go beyond a coordinate's range before it is refused."""
RADIAN_LIMIT = 2 * math.pi + 1e-6   # rad: a rotational value beyond it cannot be radians


def motion_coordinates(model: Model, table: pd.DataFrame, *, source: str = "motion",
                       check_range: bool = True) -> np.ndarray:
    """(N, C) model coordinates (rad, m) from a table of coordinate columns (degrees where the
    table says ``attrs["in_degrees"]``); see the module docstring for the checks."""
    table = as_table(table, source)
    source = source_of(table, source)
    _check_columns(model, table, source)
    check_finite(table, source, kind="coordinate")
    values = table.to_numpy(float)
    degrees = bool(table.attrs.get("in_degrees", False))
    q = np.tile([c.default_value for c in model.coordinates], (len(table), 1))
    for j, name in enumerate(table.columns):
        i = model.coordinate_index(name)
        rotational = model.coordinates[i].motion_type == "rotational"
        if rotational and not degrees:
            _check_radians(table, source, j, values[:, j])
        q[:, i] = np.radians(values[:, j]) if degrees and rotational else values[:, j]
    if check_range:
        _check_motion_ranges(model, q, source, table.index.to_numpy(float))
    return q


def as_motion(motion, what: str = "motion") -> pd.DataFrame:
    """A motion table from a DataFrame or the path of a ``.mot``/``.sto`` file."""
    if isinstance(motion, str | Path):
        return read_storage(input_file(motion, what))
    return as_table(motion, what)


def free_coordinate_names(model: Model) -> list[str]:
    """The coordinates that move independently: not set by a coupler, not locked."""
    independent = set(model.independent_coordinate_names)
    return [c.name for c in model.coordinates if c.name in independent and not c.locked]


def _check_columns(model: Model, table: pd.DataFrame, source: str) -> None:
    unknown = [str(c) for c in table.columns if c not in model.coordinate_names]
    if unknown:
        raise InputError(f"{source}: column(s) {unknown} are not coordinates of model "
                         f"'{model.name}' ({model.coordinate_names})")
    missing = [n for n in free_coordinate_names(model) if n not in table.columns]
    if missing:
        raise InputError(f"{source}: no column for coordinate(s) {missing} of model "
                         f"'{model.name}'; a missing coordinate is not taken as 0 (add the "
                         "column, or lock the coordinate in the model)")


def _check_radians(table: pd.DataFrame, source: str, j: int, column: np.ndarray) -> None:
    beyond = np.flatnonzero(np.abs(column) > RADIAN_LIMIT)
    if beyond.size:
        k = int(beyond[0])
        cause = ("its header has no 'inDegrees=yes', so it is read as radians as OpenSim reads "
                 "it; if the file is in degrees, add that line" if table.attrs.get("source")
                 else "if the table is in degrees, set table.attrs['in_degrees'] = True")
        raise InputError(f"{source}: rotational coordinate '{table.columns[j]}' is "
                         f"{column[k]:.6g} at {row_place(table, k)}, which cannot be radians: "
                         f"{cause}")


def _check_motion_ranges(model: Model, q: np.ndarray, source: str, times: np.ndarray) -> None:
    check_ranges(model, q, source, RANGE_MARGIN,
                 f" by more than {math.degrees(RANGE_MARGIN['rotational']):g}° or "
                 f"{RANGE_MARGIN['translational'] * 1e3:g} mm (check_range=False, or "
                 "--allow-outside-range, takes it as it is)", times)
