"""Marker tables for inverse kinematics: DataFrame indexed by time (s), columns (marker, axis)
in metres, as ``io.read_trc`` and ``io.read_c3d`` give them. A blank (NaN) is a marker not seen
in that frame; an infinite value is an error."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..errors import InputError
from ..model import Model
from .tables import as_table, row_place, source_of

AXES = ("x", "y", "z")


def check_marker_table(model: Model, markers, weights: dict[str, float] | None = None
                       ) -> list[str]:
    """The model's markers found in ``markers`` (in model order); errors for a table of the
    wrong shape, no marker in common, infinite values, or weights that are unknown or not
    positive."""
    markers = as_table(markers, "markers")
    where = source_of(markers, "markers")
    columns = markers.columns
    if not isinstance(columns, pd.MultiIndex) or columns.nlevels != 2:
        raise InputError(f"{where}: columns must be (marker, axis) pairs, as io.read_trc gives "
                         "them")
    axes = set(columns.get_level_values(1))
    if not axes <= set(AXES):
        raise InputError(f"{where}: axes {sorted(map(str, axes - set(AXES)))} are not x, y, z")
    in_table = set(columns.get_level_values(0))
    used = [m.name for m in model.markers if m.name in in_table]
    if not used:
        raise InputError(f"{where}: no marker of model '{model.name}' "
                         f"({[m.name for m in model.markers]}) is in the table "
                         f"({sorted(map(str, in_table))})")
    incomplete = [m for m in used if any((m, a) not in columns for a in AXES)]
    if incomplete:
        raise InputError(f"{where}: marker(s) {incomplete} lack an x, y or z column")
    values = markers[[(m, a) for m in used for a in AXES]].to_numpy(float)
    bad = np.argwhere(np.isinf(values))
    if bad.size:
        k, j = bad[0]
        raise InputError(f"{where}: marker '{used[j // 3]}' is infinite at "
                         f"{row_place(markers, int(k))}")
    _check_weights(model, weights or {})
    return used


def _check_weights(model: Model, weights: dict[str, float]) -> None:
    names = {m.name for m in model.markers}
    unknown = sorted(set(weights) - names)
    if unknown:
        raise InputError(f"weights for unknown marker(s) {unknown}; model '{model.name}' has "
                         f"{sorted(names)}")
    for name, weight in weights.items():
        if not (np.isfinite(weight) and weight >= 0):
            raise InputError(f"weight of marker '{name}' must be a finite number >= 0, got "
                             f"{weight}")
