"""EMG tables: raw EMG for processing, and normalised EMG (0..1) for load sharing.

Raw EMG is filtered, so it must be uniformly sampled and finite: a gap is an error naming the
channel and time, never filtered through. Normalised EMG may have NaN gaps (load sharing
interpolates or releases them), but its values lie in 0..1 and its span covers the motion: EMG is
never held or extrapolated beyond its last sample.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..errors import InputError
from ..model import Model
from .sampling import check_covers, check_uniform
from .tables import as_table, row_place, source_of

MIN_RAW_SAMPLES = 16
VALUE_TOLERANCE = 1e-9      # normalised EMG may exceed 0..1 by rounding only


def check_raw_emg(raw, what: str = "raw EMG") -> float:
    """Samples per second of raw EMG ``raw`` (DataFrame indexed by time, a column per
    channel): at least :data:`MIN_RAW_SAMPLES`, uniform, every value finite."""
    raw = as_table(raw, what)
    where = source_of(raw, what)
    if len(raw) < MIN_RAW_SAMPLES:
        raise InputError(f"{where}: {len(raw)} EMG samples; filtering needs at least "
                         f"{MIN_RAW_SAMPLES}")
    step = check_uniform(raw.index.to_numpy(float), where)
    values = raw.to_numpy(float)
    bad = np.argwhere(~np.isfinite(values))
    if bad.size:
        k, j = bad[0]
        count = int((~np.isfinite(values[:, j])).sum())
        raise InputError(f"{where}: channel '{raw.columns[j]}' is {values[k, j]} at "
                         f"{row_place(raw, int(k))} ({count} such samples); raw EMG cannot be "
                         "filtered across a gap: fill it or cut the trial")
    return 1.0 / step


def check_normalised_emg(model: Model, emg, times: np.ndarray, what: str = "EMG",
                         *, upper: float | None = 1.0) -> pd.DataFrame:
    """Normalised EMG ``emg`` for load sharing on a motion's ``times`` (s): columns name enabled
    muscles of ``model``, values within 0..``upper`` (None: only >= 0, e.g. standard
    deviations) where not NaN, at least two finite samples per channel, and a span covering
    ``times``."""
    emg = as_table(emg, what)
    where = source_of(emg, what)
    disabled = [c for c in emg.columns if c in model.disabled_forces]
    if disabled:
        raise InputError(f"{where}: channel(s) {disabled} name muscle(s) the model disables "
                         "(appliesForce=false); drop those columns or enable the muscles")
    unknown = [str(c) for c in emg.columns if c not in model.muscle_names]
    if unknown:
        raise InputError(f"{where}: channel(s) {unknown} name no muscle of model "
                         f"'{model.name}' (muscles: {model.muscle_names})")
    values = emg.to_numpy(float)
    for j, name in enumerate(emg.columns):
        column = values[:, j]
        if np.isfinite(column).sum() < 2:
            raise InputError(f"{where}: channel '{name}' has fewer than two finite samples")
        _check_bounds(emg, where, name, column, upper)
    t = emg.index.to_numpy(float)
    check_covers((t[0], t[-1]), (times[0], times[-1]), where, "the motion",
                 "give EMG over the whole motion, or cut the motion to the EMG")
    return emg


def _check_bounds(emg: pd.DataFrame, where: str, name: str, column: np.ndarray,
                  upper: float | None) -> None:
    outside = column < -VALUE_TOLERANCE
    if upper is not None:
        outside |= column > upper + VALUE_TOLERANCE
    if not outside.any():
        return
    k = int(np.argmax(outside))
    reason = ("below 0 (rectified EMG is never negative)" if column[k] < 0 else
              f"above {upper:g} (a contraction stronger than the MVC trial: renormalise it, or "
              "clip it knowingly)")
    raise InputError(f"{where}: channel '{name}' is {column[k]:.6g} at {row_place(emg, k)}, "
                     f"{reason}")
