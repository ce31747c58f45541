"""One result contract for every analysis: ``success``, ``message``, ``to_dataframe()`` and
``write(folder)``.

A result class mixes in :class:`Result` and says what it holds: its main table
(``to_dataframe``), the tables to write (``tables``: file stem → table; time-indexed tables are
written as OpenSim ``.sto`` and as ``.csv``, others as ``.csv``), and any figures
(``figures``). ``write`` puts them, with ``summary.json`` (success, message and the result's own
summary), into a fresh temporary folder that replaces the files of an earlier run only when
everything is written (:func:`~brachium.io.atomic.results_folder`).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from .io.atomic import results_folder, write_atomic
from .io.storage import write_storage
from .io.tables import write_csv_atomic
from .validation.paths import output_folder


class Result:
    """Mixin of the result contract; classes define ``success`` and ``message`` (fields or
    properties) and override :meth:`to_dataframe`, and where they have more to write
    :meth:`tables`, :meth:`figures` and :meth:`summary`."""

    success: bool
    message: str

    def to_dataframe(self) -> pd.DataFrame:
        raise NotImplementedError

    def tables(self) -> dict[str, pd.DataFrame]:
        """File stem → table, written by :meth:`write` (default: the main table as
        ``results``)."""
        return {"results": self.to_dataframe()}

    def figures(self, folder: Path) -> list[Path]:
        """Figures written into ``folder`` (default: none)."""
        return []

    def summary(self) -> dict:
        """What ``summary.json`` holds besides success and message."""
        return {}

    def write(self, folder: str | Path) -> list[Path]:
        """Tables, figures and ``summary.json`` into ``folder``, all or nothing; returns the
        paths written."""
        folder = output_folder(folder, "output folder")
        with results_folder(folder) as staging:
            written = [path for name, table in self.tables().items()
                       for path in write_table(table, staging, name)]
            written += self.figures(staging)
            text = json.dumps({"success": bool(self.success), "message": self.message,
                               **self.summary()}, indent=2, default=_json_value)
            written.append(write_atomic(staging / "summary.json",
                                        lambda handle: handle.write(text + "\n")))
        return [folder / path.relative_to(staging) for path in written]


def write_table(table: pd.DataFrame, folder: Path, name: str) -> list[Path]:
    """``table`` as ``<name>.sto`` and ``<name>.csv`` where it is numbers indexed by time, else
    as ``<name>.csv`` (a time index kept as its first column)."""
    timed = table.index.name == "time"
    numeric = all(pd.api.types.is_numeric_dtype(table[c]) for c in table.columns)
    csv = write_csv_atomic(table.reset_index() if timed else table, folder / f"{name}.csv")
    if timed and numeric:
        return [write_storage(table, folder / f"{name}.sto", name=name), csv]
    return [csv]


def _json_value(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"not JSON: {type(value).__name__}")
