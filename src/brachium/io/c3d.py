"""C3D motion-capture files: marker trajectories and analog channels, through ``ezc3d``
(optional: ``pip install 'brachium[c3d]'``).

Markers come back like ``read_trc`` gives them (index time in s, columns (marker, x/y/z), m;
a marker missing in a frame is NaN), analogs as a DataFrame indexed by time at the analog rate
with one column per channel, in the file's units (``attrs['units']``)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from .trc import AXES, UNITS


@dataclass(frozen=True)
class C3DData:
    """``markers`` (m) and ``analogs`` of one C3D file."""

    markers: pd.DataFrame
    analogs: pd.DataFrame


def read_c3d(path: str | Path) -> C3DData:
    """Markers and analog channels of a ``.c3d`` file."""
    try:
        import ezc3d
    except ImportError:
        raise InputError("reading C3D needs ezc3d: pip install 'brachium[c3d]'") from None
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    try:
        data = ezc3d.c3d(str(path))
    except (OSError, RuntimeError, ValueError) as err:
        raise InputError(f"{path}: not a readable C3D file ({err})") from None
    parameters = data["parameters"]
    return C3DData(_markers(path, parameters, data["data"]["points"]),
                   _analogs(parameters, data["data"]["analogs"]))


def _markers(path, parameters, points) -> pd.DataFrame:
    point = parameters["POINT"]
    labels = [label.strip() for label in point["LABELS"]["value"]]
    units = (point.get("UNITS", {}).get("value") or ["mm"])[0].strip() or "mm"
    if units not in UNITS:
        raise InputError(f"{path}: POINT:UNITS '{units}' not one of {list(UNITS)}")
    rate = float(point["RATE"]["value"][0])
    first = int(parameters.get("TRIAL", {}).get("ACTUAL_START_FIELD", {}).get("value", [1])[0])
    n = points.shape[2]
    values = np.transpose(points[:3], (2, 1, 0)).reshape(n, -1) * UNITS[units]
    columns = pd.MultiIndex.from_product([labels, AXES], names=["marker", "axis"])
    times = (np.arange(n) + first - 1) / rate
    frame = pd.DataFrame(values, index=pd.Index(times, name="time"), columns=columns)
    frame.attrs.update(data_rate=rate, file_units=units)
    return frame


def _analogs(parameters, analogs) -> pd.DataFrame:
    analog = parameters.get("ANALOG", {})
    labels = [label.strip() for label in analog.get("LABELS", {}).get("value", [])]
    rate = float((analog.get("RATE", {}).get("value") or [0.0])[0])
    values = analogs[0].T if analogs.size else np.zeros((0, len(labels)))
    times = np.arange(len(values)) / rate if rate > 0 else np.arange(len(values), dtype=float)
    frame = pd.DataFrame(values, index=pd.Index(times, name="time"), columns=labels)
    frame.attrs.update(rate=rate, units=[u.strip() for u in analog.get("UNITS", {}).get(
        "value", [])])
    return frame
