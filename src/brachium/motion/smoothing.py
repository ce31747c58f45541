"""Smoothing and differentiation of sampled coordinates, as OpenSim's tools do it.

OpenSim (InverseDynamicsTool, and the other tools that take ``lowpass_cutoff_frequency``) pads
each column by half its length with a reflected, negated copy (value and slope kept at the ends),
runs its 3rd-order Butterworth low-pass forward and backward (``Signal::LowpassIIR``: bilinear
transform with prewarping; the first samples of each pass copied), and differentiates an
interpolating natural quintic spline of the padded result (``GCVSpline`` of degree 5 with error
variance 0: third and fourth derivatives zero at the ends). Not reproduced: OpenSim resamples a
column whose time steps differ by more than machine precision onto its smallest step first (the
8-digit times of its own files do), which moves its output times by up to ~2e-7 s.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import make_interp_spline
from scipy.signal import lfilter

from ..errors import InputError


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
    fs = 1 / dt
    cutoff = min(cutoff, 0.49 * fs)
    wa = np.tan(np.pi * cutoff * dt)
    denom = (wa + 1) * (wa * wa + wa + 1)
    a = np.array([1, 3, 3, 1]) * wa**3 / denom
    b = np.array([1, (3 * wa**3 + 2 * wa**2 - 2 * wa - 3) / denom,
                  (3 * wa**3 - 2 * wa**2 - 2 * wa + 3) / denom,
                  (wa - 1) * (wa**2 - wa + 1) / denom])

    def one_pass(x):
        """y = x for the first 3 samples, then the recursion (numerator a, denominator b)."""
        x = np.asarray(x, float).reshape(len(x), -1)
        past = x[2::-1]                          # the first 3 samples, latest first
        # lfilter's state after inputs = outputs = past (scipy.signal.lfiltic, all columns)
        state = np.stack([sum((a[i] - b[i]) * past[i - m - 1] for i in range(m + 1, 4))
                          for m in range(3)])
        rest = lfilter(a, b, x[3:], axis=0, zi=state)[0]
        return np.concatenate([x[:3], rest])

    shape = np.shape(values)
    return one_pass(one_pass(values)[::-1])[::-1].reshape(shape)


def differentiate(times: np.ndarray, values: np.ndarray, *, lowpass_hz: float | None = 6.0
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(value, first, second derivative) at ``times`` of each column of ``values`` (N, K):
    OpenSim's padding and low-pass (``lowpass_hz``; None: no filter) and quintic spline."""
    times = np.asarray(times, float)
    values = np.asarray(values, float).reshape(len(times), -1)
    if len(times) < 6:
        raise InputError(f"{len(times)} frames: differentiation needs at least 6")
    steps = np.diff(times)
    if (steps <= 0).any():
        frame = int(np.argmax(steps <= 0)) + 1
        raise InputError(f"frame {frame} (t = {times[frame]:g} s): times must increase")
    t, x = times, values
    if lowpass_hz is not None:
        pad = len(times) // 2
        t = pad_reflected(times, pad)
        x = butterworth3(pad_reflected(values, pad), steps.min(), lowpass_hz)
    ends = [(3, np.zeros(x.shape[1])), (4, np.zeros(x.shape[1]))]
    spline = make_interp_spline(t, x, k=5, bc_type=(ends, ends), axis=0)
    return spline(times), spline(times, 1), spline(times, 2)
