"""Smoothing and differentiation of sampled coordinates, as OpenSim's tools do it.

OpenSim (InverseDynamicsTool, and the other tools that take ``lowpass_cutoff_frequency``) pads
each column by half its length with a reflected, negated copy (value and slope kept at the ends),
runs its 3rd-order Butterworth low-pass forward and backward (``Signal::LowpassIIR``: bilinear
transform with prewarping; the first samples of each pass copied), and differentiates an
interpolating natural quintic spline of the padded result (``GCVSpline`` of degree 5 with error
variance 0: third and fourth derivatives zero at the ends). Like OpenSim, times that are not
uniform (dropped frames) are resampled onto a uniform grid first and the result is evaluated at
the given times. Departure: OpenSim resamples wherever steps differ by more than machine
precision (the 8-digit times of its own files do, which moves its output times by up to
~2e-7 s); we resample only where they differ by more than ``validation.sampling.UNIFORM_RTOL``.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..errors import BrachiumWarning, InputError
from ..validation.filters import check_cutoff
from ..validation.sampling import check_times, is_uniform


def pad_reflected(values: np.ndarray, size: int) -> np.ndarray:
    """OpenSim's ``Signal::Pad`` along axis 0: ``size`` samples before and after, the signal
    reflected about its end points and negated (2 x_end - x_mirror)."""
    if size <= 0:
        return values
    if size >= len(values):
        raise InputError(f"padding of {size} samples needs more than {len(values)} frames")
    before = 2 * values[0] - values[size:0:-1]
    after = 2 * values[-1] - values[-2:-size - 2:-1]
    return np.concatenate([before, values, after])


def butterworth3(values: np.ndarray, dt: float, cutoff: float) -> np.ndarray:
    """OpenSim's ``Signal::LowpassIIR`` along axis 0: 3rd-order Butterworth (Hz ``cutoff``),
    forward then backward; each pass starts from the input's first four samples."""
    wa = np.tan(np.pi * cutoff * dt)
    denom = (wa + 1) * (wa * wa + wa + 1)
    a = np.array([1, 3, 3, 1]) * wa**3 / denom
    b = np.array([1, (3 * wa**3 + 2 * wa**2 - 2 * wa - 3) / denom,
                  (3 * wa**3 - 2 * wa**2 - 2 * wa + 3) / denom,
                  (wa - 1) * (wa**2 - wa + 1) / denom])

    def one_pass(x):
        """y = x for the first 3 samples, then the recursion (numerator a, denominator b)."""
        x = np.asarray(x, float).reshape(len(x), -1)
        if len(x) <= LOOP_SAMPLES:
            return _recursion(x, a, b)
        from scipy.signal import lfilter  # on first use: importing scipy costs ~0.5 s
        past = x[2::-1]                          # the first 3 samples, latest first
        # lfilter's state after inputs = outputs = past (scipy.signal.lfiltic, all columns)
        state = np.stack([sum((a[i] - b[i]) * past[i - m - 1] for i in range(m + 1, 4))
                          for m in range(3)])
        rest = lfilter(a, b, x[3:], axis=0, zi=state)[0]
        return np.concatenate([x[:3], rest])

    shape = np.shape(values)
    return one_pass(one_pass(values)[::-1])[::-1].reshape(shape)


LOOP_SAMPLES = 4096
"""Samples up to which a filter pass runs as a loop here: importing SciPy's filters (~0.6 s)
costs more than the loop on a motion's few thousand samples."""


def _recursion(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """OpenSim's loop: y = x for the first 3 samples (rows), then
    y[n] = sum a[i] x[n - i] - sum b[i] y[n - i]."""
    y = x.copy()
    for n in range(3, len(x)):
        y[n] = (a[0] * x[n] + a[1] * x[n - 1] + a[2] * x[n - 2] + a[3] * x[n - 3]
                - b[1] * y[n - 1] - b[2] * y[n - 2] - b[3] * y[n - 3])
    return y


def differentiate(times: np.ndarray, values: np.ndarray, *, lowpass_hz: float | None = 6.0,
                  what: str = "motion") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(value, first, second derivative) at ``times`` of each column of ``values`` (N, K):
    OpenSim's padding and low-pass (``lowpass_hz``; None: no filter) and quintic spline.
    Times that are not uniform are first resampled onto a uniform grid (:func:`uniform_grid`)
    by an interpolating quintic spline, as OpenSim resamples them, with a warning: the filter
    assumes equal steps."""
    times = check_times(times, what, minimum=MIN_FRAMES)
    values = np.asarray(values, float).reshape(len(times), -1)
    t, x = times, values
    if lowpass_hz is not None:
        if not is_uniform(times):
            t = uniform_grid(times)
            x = _quintic(times, values)(t)
            steps = np.diff(times)
            warnings.warn(f"{what}: time steps vary from {steps.min():.6g} to {steps.max():.6g} s "
                          f"(frames missing?); resampled onto a uniform {t[1] - t[0]:.6g} s grid "
                          "by a quintic spline before the low-pass filter", BrachiumWarning,
                          stacklevel=3)
        step = t[1] - t[0]
        cutoff = check_cutoff(lowpass_hz, 1 / step, f"{what}: low-pass")
        pad = len(t) // 2
        x = butterworth3(pad_reflected(x, pad), step, cutoff)
        t = pad_reflected(t, pad)
    spline = _quintic(t, x)
    return spline(times), spline(times, 1), spline(times, 2)


MIN_FRAMES = 6
"""Frames the quintic spline needs."""


def uniform_grid(times: np.ndarray) -> np.ndarray:
    """A uniform grid over ``times`` (s) at their smallest step (OpenSim's choice), or at a
    quarter of the median step where the smallest is shorter (two nearly equal times would
    otherwise make a huge grid)."""
    steps = np.diff(times)
    step = max(float(steps.min()), float(np.median(steps)) / 4)
    count = int(np.floor((times[-1] - times[0]) / step + 1e-9)) + 1
    return times[0] + step * np.arange(count)


def _quintic(t: np.ndarray, x: np.ndarray):
    """The interpolating natural quintic spline (third and fourth derivatives zero at the
    ends) through the samples ``x`` (N, K) at ``t``."""
    from scipy.interpolate import make_interp_spline  # on first use: importing scipy costs ~0.5 s
    ends = [(3, np.zeros(x.shape[1])), (4, np.zeros(x.shape[1]))]
    return make_interp_spline(t, x, k=5, bc_type=(ends, ends), axis=0)
