"""Time columns: finite, strictly increasing, uniform or not, and spans that cover each other."""

from __future__ import annotations

import numpy as np

from ..errors import InputError

UNIFORM_RTOL = 1e-4
"""Steps within this fraction of each other count as uniform (OpenSim's 8-digit times of a
120 Hz trial differ by ~1e-6 of a step)."""
SPAN_TOLERANCE = 1e-9   # s: a span may fall short of another by this much (rounded times)


def check_times(times, what: str, *, minimum: int = 1) -> np.ndarray:
    """``times`` (s) as a float array: at least ``minimum`` of them, finite and strictly
    increasing; else an error naming the first sample at fault."""
    try:
        t = np.asarray(times, dtype=float).ravel()
    except (TypeError, ValueError):
        raise InputError(f"{what}: times must be numbers (seconds)") from None
    if len(t) < minimum:
        raise InputError(f"{what}: {len(t)} frame(s); at least {minimum} needed")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise InputError(f"{what}: frame {bad[0]} has time {t[bad[0]]} (times must be finite)")
    steps = np.diff(t)
    back = np.flatnonzero(steps <= 0)
    if back.size:
        k = int(back[0]) + 1
        raise InputError(f"{what}: frame {k} (t = {t[k]:.6g} s) does not come after frame "
                         f"{k - 1} (t = {t[k - 1]:.6g} s); times must increase")
    return t


def is_uniform(times: np.ndarray) -> bool:
    """Whether the steps of increasing ``times`` are equal to within :data:`UNIFORM_RTOL`."""
    steps = np.diff(times)
    return len(steps) < 2 or float(steps.max() - steps.min()) <= UNIFORM_RTOL * float(steps.min())


def check_uniform(times: np.ndarray, what: str) -> float:
    """The step (s) of uniformly sampled ``times``; else an error naming the first odd sample."""
    steps = np.diff(times)
    odd = np.flatnonzero(np.abs(steps - steps[0]) > UNIFORM_RTOL * steps[0])
    if odd.size:
        k = int(odd[0]) + 1
        raise InputError(f"{what}: sample {k} (t = {times[k]:.6g} s) is {steps[k - 1]:.6g} s "
                         f"after the one before, not {steps[0]:.6g} s; samples must be "
                         "uniformly spaced")
    return float(np.mean(steps))


def check_covers(span: tuple[float, float], needed: tuple[float, float], what: str,
                 needed_what: str, hint: str = "") -> None:
    """``span`` (start, end) s of ``what`` must contain ``needed``: an error that says whether
    the two overlap at all (a different clock?) or where ``what`` falls short."""
    start, end = span
    first, last = needed
    if start <= first + SPAN_TOLERANCE and end >= last - SPAN_TOLERANCE:
        return
    hint = f"; {hint}" if hint else ""
    if end < first or start > last:
        raise InputError(f"{what} ({start:g} to {end:g} s) and {needed_what} ({first:g} to "
                         f"{last:g} s) do not overlap: are their times on the same clock?{hint}")
    raise InputError(f"{what} covers {start:g} to {end:g} s, {needed_what} {first:g} to "
                     f"{last:g} s: it is not extrapolated{hint}")
