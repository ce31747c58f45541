"""Marker trajectories in OpenSim's ``.trc`` format (tab separated; a missing marker is blank).

Read into a DataFrame indexed by time (s) with columns (marker, "x"/"y"/"z") in metres; written
atomically in mm or m."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from .atomic import write_atomic
from .storage import read_text_lines

UNITS = {"mm": 1e-3, "m": 1.0, "cm": 1e-2}
AXES = ("x", "y", "z")


def read_trc(path: str | Path) -> pd.DataFrame:
    """Markers (m) from a ``.trc``; blanks become NaN. ``attrs``: ``data_rate`` (Hz),
    ``file_units``, ``frames`` (the file's frame numbers), ``source`` (the path) and ``lines``
    ((time, line number) of each row, for messages)."""
    path = Path(path)
    lines = read_text_lines(path, ".trc")
    if len(lines) < 5 or not lines[0].startswith("PathFileType"):
        raise InputError(f"{path}: not a .trc file (first line should start 'PathFileType')")
    settings = dict(zip(lines[1].split("\t"), lines[2].split("\t"), strict=False))
    units = settings.get("Units", "mm").strip()
    if units not in UNITS:
        raise InputError(f"{path}, line 3: unknown Units '{units}' (expected {list(UNITS)})")
    markers = [m.strip() for m in lines[3].split("\t")[2::3] if m.strip()]
    width = 2 + 3 * len(markers)                   # frame, time, coordinates
    table = _numbers(path, lines, width)
    frame = pd.DataFrame(table[:, 2:] * UNITS[units], index=pd.Index(table[:, 1], name="time"),
                         columns=_marker_columns(tuple(markers)))
    frames = [int(f) for f in table[:, 0]]
    numbers = [n for n, line in enumerate(lines[5:], start=6) if line.strip()]
    frame.attrs.update(data_rate=float(settings.get("DataRate", "nan") or "nan"),
                       file_units=units, frames=frames, source=str(path),
                       lines=tuple(zip(table[:, 1].tolist(), numbers, strict=True)))
    return frame


def _numbers(path: Path, lines: list[str], width: int) -> np.ndarray:
    """(rows, width) numbers of the data lines (from line 6), blanks as NaN. A file without
    blanks is parsed at once by NumPy; otherwise line by line, and the first line whose frame
    or time is missing or not a number, or whose coordinate is not a number, is an error
    naming it."""
    data = [line for line in lines[5:] if line.strip()]
    try:
        if data:
            table = np.loadtxt(data, delimiter="\t", usecols=range(width), ndmin=2,
                               comments=None)
            if np.isfinite(table[:, :2]).all():
                return table
    except ValueError:
        pass
    rows = [(number, (line.split("\t") + [""] * width)[:width])
            for number, line in enumerate(lines[5:], start=6) if line.strip()]
    return _numbers_with_blanks(path, rows, width)


def _numbers_with_blanks(path: Path, rows: list[tuple[int, list[str]]], width: int
                         ) -> np.ndarray:
    """The rows (line number, ``width`` fields) as numbers, blank fields as NaN."""
    try:
        table = np.array([c if c.strip() else "nan" for _, row in rows for c in row],
                         float).reshape(len(rows), width)
        if np.isfinite(table[:, :2]).all():
            return table
    except ValueError:
        pass
    for number, row in rows:
        try:
            [float(c) for c in row[:2]] + [float(c) for c in row[2:] if c.strip()]
            good = all(np.isfinite(float(c)) for c in row[:2])
        except ValueError:
            good = False
        if not good:
            raise InputError(f"{path}, line {number}: expected frame, time and "
                             f"{width - 2} coordinates")
    raise AssertionError("unreachable: every row parsed")


@functools.lru_cache(maxsize=64)
def _marker_columns(markers: tuple[str, ...]) -> pd.MultiIndex:
    """(marker, axis) for each marker in file order; built from codes (from_product takes
    ~0.5 ms, a third of reading a short trial), once per marker set (an index is immutable, so
    the trials of one marker set share it)."""
    levels = sorted(set(markers))
    code = {name: k for k, name in enumerate(levels)}
    return pd.MultiIndex(levels=[levels, list(AXES)],
                         codes=[np.repeat([code[m] for m in markers], len(AXES)),
                                np.tile(np.arange(len(AXES)), len(markers))],
                         names=["marker", "axis"], verify_integrity=False)


def write_trc(frame: pd.DataFrame, path: str | Path, *, units: str = "mm") -> Path:
    """Write markers (``frame`` as ``read_trc`` returns it, m) to a ``.trc`` in ``units``."""
    if units not in UNITS:
        raise InputError(f"{path}: unknown units '{units}' (expected {list(UNITS)})")
    markers = list(dict.fromkeys(frame.columns.get_level_values(0)))
    times = frame.index.to_numpy(float)
    rate = frame.attrs.get("data_rate") or (1 / np.median(np.diff(times)) if len(times) > 1 else 1)
    data = frame.to_numpy(float) / UNITS[units]

    def write(handle):
        n = len(times)
        handle.write(f"PathFileType\t4\t(X/Y/Z)\t{Path(path).name}\n")
        handle.write("DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
                     "OrigDataStartFrame\tOrigNumFrames\n")
        handle.write(f"{rate:g}\t{rate:g}\t{n}\t{len(markers)}\t{units}\t{rate:g}\t1\t{n}\n")
        handle.write("Frame#\tTime\t" + "".join(f"{m}\t\t\t" for m in markers).rstrip("\t") + "\n")
        handle.write("\t\t" + "\t".join(f"{a}{k + 1}" for k in range(len(markers))
                                        for a in "XYZ") + "\n\n")
        for k, (t, row) in enumerate(zip(times, data, strict=True)):
            cells = ["" if np.isnan(v) else f"{v:.10g}" for v in row]
            handle.write(f"{k + 1}\t{t:.8g}\t" + "\t".join(cells) + "\n")

    return write_atomic(path, write)
