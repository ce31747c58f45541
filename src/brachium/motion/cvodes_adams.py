"""CVODES Adams driven from C, for ``simulate(..., method="adams", jit=True)``.

The same solver, calls and options as CasADi's ``cvodes`` integrator (Adams, fixed-point
iteration, stop times where the controls bend), so the same steps; but the compiled right-hand
side is called through its function pointer, not through CasADi's function interface, which
cost about a third of an arm26 run (``cvodes_adams.c``). SUNDIALS is CasADi's own copy, in its
CVODES plugin's shared libraries; where they are not found, :func:`available` is False and
``simulate`` uses CasADi's integrator.
"""

from __future__ import annotations

import ctypes
import functools
from pathlib import Path

import casadi as ca
import numpy as np

from . import compiled_rhs

PLUGIN = ("libcasadi_integrator_cvodes.so", "libcasadi_sundials_common.so")
"""CasADi's CVODES plugin and the SUNDIALS vectors it uses (Linux wheels)."""
MESSAGE_SIZE = 512


def available() -> bool:
    """Whether CasADi's CVODES libraries are there to link with."""
    return _plugin() is not None


def integrate(library: Path, grid: np.ndarray, pieces: np.ndarray, x0: np.ndarray,
              rtol: float, atol: float, max_steps: int) -> tuple[np.ndarray, str | None]:
    """States at ``grid[1:]`` (from ``x0`` at ``grid[0]``) of the compiled ``rhs(x, u)`` in
    ``library``, u = c0 + c1 t on each ``grid`` interval (``pieces``: (2 U, intervals)), at most
    ``max_steps`` steps per interval: (states (K', S) up to the last time reached, None, or
    CVODES's error where it stopped early)."""
    message = ctypes.create_string_buffer(MESSAGE_SIZE)
    scratch = np.zeros(len(x0) + pieces.shape[0] // 2)
    flag, states, stats = compiled_rhs.integrate(_driver(), library, grid, pieces, x0, grid[1:],
                                                 rtol, atol, max_steps, message, MESSAGE_SIZE,
                                                 scratch)
    if flag:
        return states, (f"CVODES Adams (compiled loop) stopped at t = {stats[3]:g} s, flag "
                        f"{flag}: {message.value.decode(errors='replace').strip()}")
    return states, None


SUNDIALS_2 = ("CVodeSetIterType", "CVSpgmr")
"""Functions only SUNDIALS 2.x has (CVodeCreate takes the iteration type there): the interface
``cvodes_adams.c`` declares. A CasADi with a later SUNDIALS goes through its integrator."""


@functools.lru_cache(maxsize=1)
def _plugin() -> tuple[Path, ...] | None:
    """CasADi's CVODES libraries, where they are there with the SUNDIALS 2.x interface."""
    folder = Path(ca.__file__).parent
    paths = tuple(folder / name for name in PLUGIN)
    if not all(path.exists() for path in paths):
        return None
    try:
        plugin = ctypes.CDLL(str(paths[0]))
    except OSError:
        return None
    return paths if all(hasattr(plugin, name) for name in SUNDIALS_2) else None


@functools.lru_cache(maxsize=1)
def _driver():
    return compiled_rhs.c_function(
        "cvodes_adams.c", "brachium_cvodes_adams",
        compiled_rhs.ARGUMENTS + [ctypes.c_char_p, ctypes.c_int, compiled_rhs.DOUBLES],
        link=_plugin(), salt=ca.__version__)
