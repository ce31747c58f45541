"""Tables where tables are expected: a DataFrame indexed by time, numeric, not empty, finite.

A table read from a file (``io.read_storage``, ``io.read_trc``) carries ``attrs["source"]`` (the
path) and ``attrs["lines"]`` (each row's time and its line in the file), so a message can name
the line at fault; a row whose time is not the file's (a table changed since) names none.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..errors import InputError
from .sampling import check_times


def source_of(table: pd.DataFrame, default: str) -> str:
    """What to call ``table`` in messages: its file, else its name, else ``default``."""
    return str(table.attrs.get("source") or table.attrs.get("name") or default)


def row_place(table: pd.DataFrame, k: int) -> str:
    """Frame ``k`` of ``table`` for messages: time, frame number and, for a file, its line."""
    time = float(table.index[k])
    place = f"t = {time:.6g} s (frame {k}"
    line = dict(table.attrs.get("lines") or ()).get(time)
    return place + (f", line {line})" if line is not None else ")")


def as_table(table, what: str, *, minimum_frames: int = 1) -> pd.DataFrame:
    """``table`` itself when it is a DataFrame indexed by increasing times (s) with numeric
    columns and at least ``minimum_frames`` rows; else an error saying what was given."""
    if not isinstance(table, pd.DataFrame):
        kind = type(table).__name__
        raise InputError(f"{what}: expected a pandas DataFrame indexed by time (s) with a column "
                         f"per channel (or the path of a file), got {kind}")
    where = source_of(table, what)
    if len(table) < minimum_frames:
        raise InputError(f"{where}: {len(table)} frame(s); at least {minimum_frames} needed")
    if table.shape[1] == 0:
        raise InputError(f"{where}: no data columns")
    text = [c for c in table.columns if not pd.api.types.is_numeric_dtype(table[c])]
    if text:
        raise InputError(f"{where}: column(s) {[str(c) for c in text]} are not numbers")
    check_times(table.index.to_numpy(), where, minimum=minimum_frames)
    return table


def check_finite(table: pd.DataFrame, what: str, columns=None, kind: str = "column") -> None:
    """Every value of ``columns`` (default all) finite; else an error naming the first
    non-finite value's ``kind`` (e.g. "coordinate") and row."""
    part = table if columns is None else table[list(columns)]
    values = part.to_numpy(float)
    bad = np.argwhere(~np.isfinite(values))
    if bad.size:
        k, j = bad[0]
        raise InputError(f"{source_of(table, what)}: {kind} '{part.columns[j]}' is "
                         f"{values[k, j]} at {row_place(table, int(k))}; every value must be "
                         "finite")
