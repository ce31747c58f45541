"""Tabular files: postures in, results out (CSV, written atomically)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from ..model import Model
from ..validation.paths import input_file
from .atomic import write_atomic


def write_csv_atomic(frame: pd.DataFrame, path: str | Path) -> Path:
    """Write ``frame`` to ``path`` through a temporary file, so a crash never leaves half a file."""
    return write_atomic(path, lambda handle: frame.to_csv(handle, index=False,
                                                           float_format="%.10g"))


def read_postures(model: Model, path: str | Path) -> np.ndarray:
    """Postures from a CSV whose columns name coordinates (degrees, optional ``_deg`` suffix;
    translational coordinates in m). Missing coordinates take their default value. Returns
    (N, C) in rad/m."""
    path = input_file(path, "postures")
    try:
        table = pd.read_csv(path)
    except (OSError, UnicodeDecodeError, pd.errors.ParserError,
            pd.errors.EmptyDataError) as err:
        raise InputError(f"{path}: cannot read postures ({err})") from None
    if table.empty:
        raise InputError(f"{path}: no postures (the file has no rows)")
    columns = {c.removesuffix("_deg"): c for c in table.columns}
    unknown = [c for c in columns if c not in model.coordinate_names and c != "time"]
    if unknown:
        raise InputError(f"{path}: unknown coordinate column(s) {unknown}; model has "
                         f"{model.coordinate_names}")
    q = np.tile([c.default_value for c in model.coordinates], (len(table), 1))
    for i, coordinate in enumerate(model.coordinates):
        if coordinate.name in columns:
            values = pd.to_numeric(table[columns[coordinate.name]], errors="coerce").to_numpy()
            bad = np.flatnonzero(~np.isfinite(values))
            if bad.size:
                raise InputError(f"{path}: row {bad[0] + 2}, column "
                                 f"'{columns[coordinate.name]}' is not a number")
            q[:, i] = np.radians(values) if coordinate.motion_type == "rotational" else values
    return q
