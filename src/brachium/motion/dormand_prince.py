"""Dormand–Prince 5(4) in machine code, for ``simulate(..., method="RK45", jit=True)``.

SciPy's ``RK45`` (same steps, error norm, step-size rule, first step and continuous extension)
written in C (``dormand_prince.c``, built once into the ``jit`` cache), stepping the compiled
right-hand side through its function pointer: no step or right-hand side goes through Python or
CasADi's integrator interface. Excitations are piecewise linear, as for CVODES; steps end where
they bend.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from . import compiled_rhs

FAILURES = {1: "more than {} steps between two output times",
            2: "step size too small (a step is shortened where the right-hand side fails)",
            3: "the right-hand side failed or was not finite at the initial state",
            4: "out of memory"}


def integrate(library: Path, grid: np.ndarray, pieces: np.ndarray, x0: np.ndarray,
              times: np.ndarray, rtol: float, atol: float, max_steps: int
              ) -> tuple[np.ndarray, bool, str]:
    """States at ``times`` (from ``x0`` at ``times[0]``) of the compiled ``rhs(x, u)`` in
    ``library``, u = c0 + c1 t on each ``grid`` interval (``pieces``: (2 U, intervals)), at most
    ``max_steps`` steps between two output times. (states (K', S) up to the last output time
    reached, success, message)."""
    status, reached_states, stats = compiled_rhs.integrate(
        _stepper(), library, grid, pieces, x0, times[1:], rtol, atol, max_steps)
    states = np.vstack([x0, reached_states])
    work = f"{int(stats[1])} steps, {int(stats[0])} right-hand sides"
    if status:
        reason = FAILURES.get(status, f"code {status}").format(max_steps)
        return states, False, (f"RK45 (compiled) stopped at t = {stats[3]:g} s: {reason} "
                               f"({work}); results up to there")
    return states, True, f"RK45 (compiled): reached t = {times[-1]:g} s ({work})"


@functools.lru_cache(maxsize=1)
def _stepper():
    return compiled_rhs.c_function("dormand_prince.c", "brachium_dormand_prince",
                                   compiled_rhs.ARGUMENTS)
