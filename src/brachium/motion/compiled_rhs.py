"""A compiled right-hand side as the C integrators (:mod:`.dormand_prince`,
:mod:`.cvodes_adams`) call it: its address and work arrays, the controls' segments, the call
they share (:func:`integrate`), and their C sources built into the ``jit`` cache (with
``compiled_rhs.h``)."""

from __future__ import annotations

import ctypes
import functools
from importlib.resources import files
from pathlib import Path

import numpy as np

from ..native import c_library

DOUBLES = np.ctypeslib.ndpointer(np.float64, flags="C_CONTIGUOUS")
INTEGERS = np.ctypeslib.ndpointer(np.int64, flags="C_CONTIGUOUS")
HEADER = "compiled_rhs.h"


def c_function(source: str, symbol: str, argtypes: list, link: tuple[Path, ...] = (),
               salt: str = ""):
    """``symbol`` (returning int) of this package's C file ``source``, built once (linked with
    the shared libraries ``link``; ``salt``: what else the build depends on)."""
    folder = files("brachium.motion")
    library = c_library(source.removesuffix(".c"), folder.joinpath(source).read_text(), salt,
                        headers={HEADER: folder.joinpath(HEADER).read_text()}, link=link)
    function = getattr(ctypes.CDLL(str(library)), symbol)
    function.restype, function.argtypes = ctypes.c_int, argtypes
    return function


ARGUMENTS = [ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, INTEGERS, DOUBLES,
             ctypes.c_int, ctypes.c_int, ctypes.c_int, DOUBLES, DOUBLES, ctypes.c_int, DOUBLES,
             DOUBLES, ctypes.c_double, ctypes.c_double, ctypes.c_long, DOUBLES, DOUBLES]
"""The C integrators' common arguments: the function, its outputs' count, arg, res, iw, w, the
state and control sizes, the segment count, segment times and pieces, the output count and
times, x0, rtol, atol, steps allowed between outputs, the states out and the stats out (their
own arguments follow)."""


def integrate(function, library: Path, grid: np.ndarray, pieces: np.ndarray, x0: np.ndarray,
              t_out: np.ndarray, rtol: float, atol: float, max_steps: int, *extra
              ) -> tuple[int, np.ndarray, np.ndarray]:
    """Call C integrator ``function`` (:data:`ARGUMENTS`, then ``extra``) on the compiled
    ``rhs(x, u)`` in ``library``, u = c0 + c1 t on each ``grid`` interval (``pieces``: (2 U,
    intervals); intervals with the same pieces are merged into segments), from ``x0`` at
    ``grid[0]`` to the output times ``t_out``: (its status, the states at the output times it
    reached, its stats: right-hand sides, steps, outputs written, the time reached)."""
    _, rhs, (n_arg, n_res, n_iw, n_w) = _right_hand_side(str(library))
    starts = np.flatnonzero(np.r_[True, np.any(pieces[:, 1:] != pieces[:, :-1], axis=0)])
    seg_t = np.ascontiguousarray(np.r_[grid[starts], grid[-1]], float)
    seg_pieces = np.ascontiguousarray(pieces[:, starts].T, float)
    arg, res = (ctypes.c_void_p * n_arg)(), (ctypes.c_void_p * n_res)()
    iw, w = np.zeros(max(n_iw, 1), np.int64), np.zeros(max(n_w, 1))
    t_out = np.ascontiguousarray(t_out, float)
    x_out, stats = np.zeros((len(t_out), len(x0))), np.zeros(4)
    status = function(rhs, n_res, arg, res, iw, w, len(x0), pieces.shape[0] // 2, len(starts),
                      seg_t, seg_pieces, len(t_out), t_out, np.ascontiguousarray(x0, float),
                      rtol, atol, max_steps, x_out, stats, *extra)
    return status, x_out[:int(stats[2])], stats


@functools.lru_cache(maxsize=16)
def _right_hand_side(library: str) -> tuple[ctypes.CDLL, int, tuple[int, int, int, int]]:
    """The loaded library, the address of its ``rhs`` and ``rhs``'s work sizes (arg, res, iw,
    w)."""
    loaded = ctypes.CDLL(library)
    sizes = [ctypes.c_longlong() for _ in range(4)]
    if loaded.rhs_work(*[ctypes.byref(s) for s in sizes]):
        raise RuntimeError(f"{library}: rhs_work failed")
    return loaded, ctypes.cast(loaded.rhs, ctypes.c_void_p).value, tuple(s.value for s in sizes)
