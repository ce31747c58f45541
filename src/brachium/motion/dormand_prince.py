"""Dormand–Prince 5(4) in machine code, for ``simulate(..., method="RK45", jit=True)``.

SciPy's ``RK45`` (same steps, error norm, step-size rule, first step and continuous extension)
written in C (``dormand_prince.c``, built once into the ``jit`` cache), stepping the compiled
right-hand side through its function pointer: no step or right-hand side goes through Python or
CasADi's integrator interface. Excitations are piecewise linear, as for CVODES; steps end where
they bend.
"""

from __future__ import annotations

import ctypes
import functools
from pathlib import Path

import numpy as np

from .compiled_rhs import DOUBLES, RHS_ARGUMENTS, c_function, rhs_arguments

MAX_STEPS = 2000
"""Steps allowed between two output times."""
FAILURES = {1: f"more than {MAX_STEPS} steps between two output times",
            2: "step size too small (a step is shortened where the right-hand side fails)",
            3: "the right-hand side failed or was not finite at the initial state",
            4: "out of memory"}


def integrate(library: Path, grid: np.ndarray, pieces: np.ndarray, x0: np.ndarray,
              times: np.ndarray, rtol: float, atol: float) -> tuple[np.ndarray, bool, str]:
    """States at ``times`` (from ``x0`` at ``times[0]``) of the compiled ``rhs(x, u)`` in
    ``library``, u = c0 + c1 t on each ``grid`` interval (``pieces``: (2 U, intervals)).
    (states (K', S) up to the last output time reached, success, message)."""
    t_out = np.ascontiguousarray(times[1:], float)
    x_out = np.zeros((len(t_out), len(x0)))
    stats = np.zeros(4)
    status = _stepper()(*rhs_arguments(library, grid, pieces, len(x0)), len(t_out), t_out,
                        np.ascontiguousarray(x0, float), rtol, atol, MAX_STEPS, x_out, stats)
    evaluations, steps, written, reached = int(stats[0]), int(stats[1]), int(stats[2]), stats[3]
    states = np.vstack([x0, x_out[:written]])
    work = f"{steps} steps, {evaluations} right-hand sides"
    if status:
        return states, False, (f"RK45 (compiled) stopped at t = {reached:g} s: "
                               f"{FAILURES.get(status, f'code {status}')} ({work}); results up "
                               "to there")
    return states, True, f"RK45 (compiled): reached t = {times[-1]:g} s ({work})"


@functools.lru_cache(maxsize=1)
def _stepper():
    return c_function("dormand_prince.c", "brachium_dormand_prince", RHS_ARGUMENTS + [
        ctypes.c_int, DOUBLES, DOUBLES, ctypes.c_double, ctypes.c_double, ctypes.c_long,
        DOUBLES, DOUBLES])
