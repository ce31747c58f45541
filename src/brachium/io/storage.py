"""OpenSim's tabular files ``.sto`` and ``.mot``: header (OpenSim 4 ``key=value`` lines or the
older SIMM ``key value`` style) up to ``endheader``, a line of column labels, then rows of
numbers separated by tabs or spaces. Read into a DataFrame indexed by time; written atomically
in the form OpenSim 4.6 reads."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from .atomic import write_atomic

SIMM_KEYS = ("datacolumns", "datarows", "range", "name")


def read_storage(path: str | Path) -> pd.DataFrame:
    """A ``.sto``/``.mot`` file as a DataFrame: index ``time`` (s), one column per label, values
    as in the file. ``attrs``: ``name``, ``in_degrees`` (bool, OpenSim's rule: the header's
    ``inDegrees``; where it has none, degrees for a file of the old format without a
    ``version`` line, else radians), ``header`` (the key/value lines), ``comments`` (other header
    lines), ``source`` (the path) and ``lines`` ((time, line number) of each row, for
    messages)."""
    path = Path(path)
    lines = read_text_lines(path, "OpenSim .sto/.mot")
    end = next((i for i, line in enumerate(lines) if line.strip().lower() == "endheader"), None)
    if end is None:
        raise InputError(f"{path}: no 'endheader' line; not an OpenSim .sto/.mot file")
    name, header, comments = _header(lines[:end])
    body = [(i, line) for i, line in enumerate(lines[end + 1:], start=end + 2) if line.strip()]
    if not body:
        raise InputError(f"{path}: no column labels after 'endheader'")
    labels = _split_labels(body[0][1])
    values = _numbers(path, body[1:], labels)
    time = next((j for j, c in enumerate(labels) if c.lower() == "time"), None)
    if time is None:
        raise InputError(f"{path}: no 'time' column in {labels}")
    repeated = sorted({c for c in labels if labels.count(c) > 1})
    if repeated:
        raise InputError(f"{path}, line {body[0][0]}: column label(s) {repeated} used twice")
    frame = pd.DataFrame(np.delete(values, time, axis=1),
                         index=pd.Index(values[:, time], name="time"),
                         columns=labels[:time] + labels[time + 1:])
    frame.attrs.update(name=name, header=header, comments=comments,
                       in_degrees=_in_degrees(header), source=str(path),
                       lines=tuple(zip(values[:, time].tolist(),
                                       [number for number, _ in body[1:]], strict=True)))
    return frame


def read_text_lines(path: Path, kind: str) -> list[str]:
    """The lines of a text file; errors that say a file is missing, a folder or not text."""
    if path.is_dir():
        raise InputError(f"{path}: is a folder, not an {kind} file")
    try:
        return path.read_text().splitlines()
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text file (an {kind} file is text)") from None
    except OSError as err:
        raise InputError(f"{path}: cannot read ({err.strerror or err})") from None


def _in_degrees(header: dict[str, str]) -> bool:
    """OpenSim 4.6's rule (``Storage``): ``inDegrees=yes``/``no`` where the header says; a file
    without ``version=`` is of the old SIMM format, whose rotations are in degrees. Departure:
    OpenSim assumes degrees for an old-format file even where it says ``inDegrees=no``."""
    stated = header.get("inDegrees")
    if stated is not None:
        return stated.strip().lower() == "yes"
    return "version" not in header


def _numbers(path: Path, rows: list[tuple[int, str]], labels: list[str]) -> np.ndarray:
    """The data rows as an array (rows, labels), parsed at once by NumPy; a row with the wrong
    count or a field that is not a number is an error naming its line."""
    try:
        table = np.loadtxt([line for _, line in rows], ndmin=2, comments=None) if rows else None
        if table is not None and table.shape == (len(rows), len(labels)):
            return table
    except ValueError:
        pass
    cells = [line.split() for _, line in rows]
    for (number, _), row in zip(rows, cells, strict=True):
        if len(row) != len(labels):
            raise InputError(f"{path}, line {number}: {len(row)} values for {len(labels)} "
                             f"columns {labels}")
    try:
        return np.array(cells, float).reshape(len(rows), len(labels))
    except ValueError:
        pass
    for (number, _), row in zip(rows, cells, strict=True):      # find the line at fault
        try:
            [float(c) for c in row]
        except ValueError:
            raise InputError(f"{path}, line {number}: not a number in {row}") from None
    raise AssertionError("unreachable: every row parsed")


def _header(lines: list[str]) -> tuple[str, dict[str, str], list[str]]:
    name, header, comments = "", {}, []
    for k, raw in enumerate(lines):
        line = raw.strip()
        key, _, value = line.partition("=")
        first, _, rest = line.partition(" ")
        if "=" in line:
            header[key.strip()] = value.strip()
        elif first.lower() in SIMM_KEYS:
            if first.lower() == "name":
                name = rest.strip()
            else:
                header[first.lower()] = rest.strip()
        elif k == 0 and line:
            name = line
        elif line:
            comments.append(line)
    return name, header, comments


def _split_labels(line: str) -> list[str]:
    return [label.strip() for label in line.split("\t")] if "\t" in line else line.split()


def write_storage(frame: pd.DataFrame, path: str | Path, *, name: str | None = None,
                  in_degrees: bool | None = None) -> Path:
    """Write ``frame`` (index: time in s) as an OpenSim 4 ``.sto``/``.mot`` (tab separated,
    ``inDegrees`` from the argument or ``frame.attrs``), atomically."""
    in_degrees = bool(frame.attrs.get("in_degrees", False)) if in_degrees is None else in_degrees
    name = name or frame.attrs.get("name") or Path(path).stem
    labels = ["time", *map(str, frame.columns)]
    data = np.column_stack([frame.index.to_numpy(float), frame.to_numpy(float)])

    def write(handle):
        handle.write(f"{name}\nversion=1\nnRows={len(data)}\nnColumns={len(labels)}\n"
                     f"inDegrees={'yes' if in_degrees else 'no'}\nendheader\n")
        handle.write("\t".join(labels) + "\n")
        for row in data:
            handle.write("\t".join(f"{v:.10g}" for v in row) + "\n")

    return write_atomic(path, write)
