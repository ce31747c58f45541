"""EMG processing: raw EMG → normalised excitations on the motion's frames.

The two pipelines of the seeds, as one function with named presets (:data:`PIPELINES`):

* seed 000: band-pass 20–200 Hz, full-wave rectification, normalisation to the trial's maximum;
* seed 001: high-pass, full-wave rectification, low-pass (the linear envelope), normalisation to
  the maximum of the same envelope over maximum voluntary contraction (MVC) trials; means and
  standard deviations over trials.

Filters are Butterworth, run forward and backward (zero lag; the effective order doubles and the
-3 dB points move to -6 dB, as with every zero-lag filter). The signal's mean is removed first.
An electromechanical delay shifts the result later in time. Inputs are DataFrames indexed by time
(s) at a uniform rate, one column per channel (``io.read_c3d(...).analogs``, ``io.read_storage``).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .errors import BrachiumWarning, InputError
from .validation.emg import check_raw_emg
from .validation.filters import check_cutoff
from .validation.sampling import check_covers, check_times


@dataclass(frozen=True)
class EmgPipeline:
    """Filter settings (Hz): band (low, high; high None = high-pass only; low None = no
    high-pass), the envelope low-pass (None = none), the Butterworth order of each filter."""

    band_hz: tuple[float | None, float | None] = (20.0, 200.0)
    envelope_hz: float | None = 6.0
    order: int = 4


PIPELINES = {
    "seed000": EmgPipeline(band_hz=(20.0, 200.0), envelope_hz=None),
    "seed001": EmgPipeline(band_hz=(20.0, None), envelope_hz=6.0),
}
"""The seeds' pipelines by name (seed 001 does not state its cut-offs: 20 Hz and 6 Hz are the
common choices of Winter 2009, whom it follows)."""


def envelope(raw: pd.DataFrame, pipeline: EmgPipeline | str = "seed001") -> pd.DataFrame:
    """Filtered, rectified (and, with ``envelope_hz``, low-passed) EMG, same units and times."""
    pipeline = _pipeline(pipeline)
    rate = check_raw_emg(raw)
    values = raw.to_numpy(float)
    values = values - values.mean(axis=0)
    low, high = pipeline.band_hz
    for kind, cutoff in (("highpass", low), ("lowpass", high)):
        if cutoff is not None:
            values = _zero_lag(values, kind, cutoff, rate, pipeline.order)
    values = np.abs(values)
    if pipeline.envelope_hz is not None:
        values = _zero_lag(values, "lowpass", pipeline.envelope_hz, rate, pipeline.order)
    return pd.DataFrame(values, index=raw.index, columns=raw.columns)


def mvc_values(trials: Sequence[pd.DataFrame], pipeline: EmgPipeline | str = "seed001"
               ) -> pd.Series:
    """Per channel, the largest processed value over the MVC ``trials`` (units of the raw EMG)."""
    if not trials:
        raise InputError("no MVC trials given")
    envelopes = [envelope(trial, pipeline) for trial in trials]
    return pd.concat([e.max() for e in envelopes], axis=1).max(axis=1)


def process_emg(raw: pd.DataFrame, *, pipeline: EmgPipeline | str = "seed001",
                mvc: Mapping[str, float] | pd.Series | None = None, delay: float = 0.0,
                times: np.ndarray | None = None) -> pd.DataFrame:
    """Normalised EMG (1 = MVC, or the trial's maximum without ``mvc``) per channel, shifted
    ``delay`` s later (electromechanical delay) and, with ``times`` (s), interpolated linearly
    onto them (e.g. the motion's frames)."""
    if not (np.isfinite(delay) and delay >= 0):
        raise InputError(f"electromechanical delay must be a finite number of seconds >= 0, "
                         f"got {delay}")
    processed = envelope(raw, pipeline)
    scale = processed.max() if mvc is None else _mvc_scale(mvc, processed.columns)
    zero = [name for name, value in scale.items() if not value > 0]
    if zero:
        raise InputError(f"EMG channel(s) {zero}: normalising value is "
                         f"{'not positive' if mvc is None else 'zero in the MVC trials'} (a "
                         "flat channel: is the electrode connected?)")
    processed = processed / scale
    above = processed.max()
    for name, peak in above[above > 1].items():
        warnings.warn(f"EMG channel '{name}' reaches {peak:.3g} × MVC at t = "
                      f"{processed[name].idxmax():.6g} s (a contraction stronger than the MVC "
                      "trials): load sharing needs values within 0..1", BrachiumWarning,
                      stacklevel=2)
    processed.index = processed.index + delay
    return processed if times is None else resample(processed, times)


def resample(table: pd.DataFrame, times: np.ndarray) -> pd.DataFrame:
    """``table`` interpolated linearly onto ``times`` (s), which must lie within its span."""
    times = check_times(times, "frames to resample onto")
    start, end = float(table.index[0]), float(table.index[-1])
    check_covers((start, end), (times[0], times[-1]), "the EMG", "the frames",
                 "record EMG over the whole motion, or cut the motion")
    values = np.column_stack([np.interp(times, table.index.to_numpy(float), table[c].to_numpy())
                              for c in table.columns])
    return pd.DataFrame(values, index=pd.Index(times, name="time"), columns=table.columns)


def trial_statistics(trials: Sequence[pd.DataFrame], times: np.ndarray
                     ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Mean and standard deviation (ddof 1) over processed ``trials``, each interpolated onto
    ``times`` (s; e.g. normalised time of the movement cycle)."""
    if len(trials) < 2:
        raise InputError(f"{len(trials)} trial(s): a standard deviation needs at least 2")
    columns = trials[0].columns
    for k, trial in enumerate(trials):
        if list(trial.columns) != list(columns):
            raise InputError(f"trial {k}: channels {list(trial.columns)} differ from trial 0's "
                             f"{list(columns)}")
    stack = np.stack([resample(trial, times).to_numpy() for trial in trials])
    index = pd.Index(np.asarray(times, float), name="time")
    return (pd.DataFrame(stack.mean(axis=0), index=index, columns=columns),
            pd.DataFrame(stack.std(axis=0, ddof=1), index=index, columns=columns))


def sampling_rate(table: pd.DataFrame) -> float:
    """Samples per second of a uniformly sampled table (error naming the first bad sample)."""
    return check_raw_emg(table)


def _pipeline(pipeline: EmgPipeline | str) -> EmgPipeline:
    if isinstance(pipeline, EmgPipeline):
        return pipeline
    if pipeline not in PIPELINES:
        raise InputError(f"pipeline '{pipeline}': expected one of {list(PIPELINES)}")
    return PIPELINES[pipeline]


def _zero_lag(values, kind: str, cutoff: float, rate: float, order: int) -> np.ndarray:
    from scipy.signal import butter, sosfiltfilt  # on first use: importing scipy costs ~0.5 s
    cutoff = check_cutoff(cutoff, rate, kind, optional=False)
    return sosfiltfilt(butter(order, cutoff, btype=kind, fs=rate, output="sos"), values, axis=0)


def _mvc_scale(mvc, channels) -> pd.Series:
    mvc = pd.Series(mvc, dtype=float)
    missing = [c for c in channels if c not in mvc.index]
    if missing:
        raise InputError(f"no MVC value for EMG channel(s) {missing} (MVC has "
                         f"{list(mvc.index)})")
    return mvc[list(channels)]
