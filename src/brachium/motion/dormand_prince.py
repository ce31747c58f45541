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
from importlib.resources import files
from pathlib import Path

import numpy as np

from ..native import c_library

MAX_STEPS = 2000
"""Steps allowed between two output times."""
FAILURES = {1: f"more than {MAX_STEPS} steps between two output times",
            2: "step size too small (a step is shortened where the right-hand side fails)",
            3: "the right-hand side failed or was not finite at the initial state",
            4: "out of memory"}
_DOUBLES = np.ctypeslib.ndpointer(np.float64, flags="C_CONTIGUOUS")


def integrate(library: Path, grid: np.ndarray, pieces: np.ndarray, x0: np.ndarray,
              times: np.ndarray, rtol: float, atol: float) -> tuple[np.ndarray, bool, str]:
    """States at ``times`` (from ``x0`` at ``times[0]``) of the compiled ``rhs(x, u)`` in
    ``library``, u = c0 + c1 t on each ``grid`` interval (``pieces``: (2 U, intervals)).
    (states (K', S) up to the last output time reached, success, message)."""
    _, rhs, sizes = _right_hand_side(str(library))
    n_arg, n_res, n_iw, n_w = sizes
    starts = np.flatnonzero(np.r_[True, np.any(pieces[:, 1:] != pieces[:, :-1], axis=0)])
    seg_t = np.ascontiguousarray(np.r_[grid[starts], grid[-1]], float)
    seg_pieces = np.ascontiguousarray(pieces[:, starts].T, float)
    t_out = np.ascontiguousarray(times[1:], float)
    x_out = np.zeros((len(t_out), len(x0)))
    stats = np.zeros(4)
    arg, res = (ctypes.c_void_p * n_arg)(), (ctypes.c_void_p * n_res)()
    iw, w = np.zeros(max(n_iw, 1), np.int64), np.zeros(max(n_w, 1))
    status = _stepper()(rhs, n_res, arg, res, iw.ctypes.data, w, len(x0), pieces.shape[0] // 2,
                        len(starts), seg_t, seg_pieces, len(t_out), t_out,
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
    source = files("brachium.motion").joinpath("dormand_prince.c").read_text()
    function = ctypes.CDLL(str(c_library("dormand_prince", source))).brachium_dormand_prince
    function.restype = ctypes.c_int
    function.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p,
                         ctypes.c_void_p, _DOUBLES, ctypes.c_int, ctypes.c_int, ctypes.c_int,
                         _DOUBLES, _DOUBLES, ctypes.c_int, _DOUBLES, _DOUBLES, ctypes.c_double,
                         ctypes.c_double, ctypes.c_long, _DOUBLES, _DOUBLES]
    return function


@functools.lru_cache(maxsize=16)
def _right_hand_side(library: str) -> tuple[ctypes.CDLL, int, tuple[int, int, int, int]]:
    """The loaded library, the address of its ``rhs`` and ``rhs``'s work sizes (arg, res, iw,
    w)."""
    loaded = ctypes.CDLL(library)
    sizes = [ctypes.c_longlong() for _ in range(4)]
    if loaded.rhs_work(*[ctypes.byref(s) for s in sizes]):
        raise RuntimeError(f"{library}: rhs_work failed")
    return loaded, ctypes.cast(loaded.rhs, ctypes.c_void_p).value, tuple(s.value for s in sizes)
