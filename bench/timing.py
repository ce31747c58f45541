"""Wall-clock timing shared by the benchmark scripts (imported as ``timing`` when a script runs
from bench/)."""

from __future__ import annotations

import time

import numpy as np


def run_times(fn, repeat: int = 1) -> tuple[list[float], object]:
    """Wall times (s) of ``repeat`` calls of ``fn`` and the last call's result."""
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return times, result


def timed(fn, repeat: int = 1) -> tuple[float, object]:
    """(best wall time over ``repeat`` calls (s), the last call's result)."""
    times, result = run_times(fn, repeat)
    return min(times), result


def median_time(fn, repeat: int = 30) -> float:
    """Median wall time (s) over ``repeat`` calls."""
    return float(np.median(run_times(fn, repeat)[0]))
