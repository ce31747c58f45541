"""Filter settings: a cut-off is a positive number of hertz below the Nyquist frequency."""

from __future__ import annotations

import math

from ..errors import InputError

NYQUIST_MARGIN = 1e-3
"""A cut-off must stay this fraction below the Nyquist frequency: the rounded times of a file
(0.00833333 s for 120 Hz) put the Nyquist frequency a hair above its nominal value, where the
filter's prewarped frequency tan(π f Δt) is already near infinite."""


def check_cutoff(cutoff: float | None, rate: float, what: str, *, optional: bool = True
                 ) -> float | None:
    """``cutoff`` (Hz) as a float, or None (no filter) where ``optional``; it must lie strictly
    between 0 and the Nyquist frequency ``rate / 2`` of samples at ``rate`` Hz."""
    if cutoff is None:
        if optional:
            return None
        raise InputError(f"{what}: a cut-off frequency (Hz) is needed")
    try:
        value = float(cutoff)
    except (TypeError, ValueError):
        raise InputError(f"{what}: cut-off must be a number of hertz, got {cutoff!r}") from None
    nyquist = rate / 2
    if not (math.isfinite(value) and 0 < value < nyquist * (1 - NYQUIST_MARGIN)):
        none = " (no filter: None, or 'none' on the command line)" if optional else ""
        raise InputError(f"{what} cut-off {value:g} Hz must be between 0 and the Nyquist "
                         f"frequency {nyquist:.6g} Hz of samples at {rate:.6g} Hz{none}")
    return value
