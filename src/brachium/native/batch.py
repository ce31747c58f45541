"""Evaluation at many frames (frames first): a CasADi function through its mapped form
(:func:`map_frames`), or a compiled four-lane library (:class:`BatchFunction`, from
:func:`.simd.simd_batch`) on threads.

:func:`map_frames` hands NumPy memory to CasADi directly (``Function.buffer``): converting
arrays to and from ``DM`` costs ~45 µs per 700 numbers, more than many small functions take.

A BatchFunction splits the frames evenly between the calling thread and kept worker threads.
Small batches run on the calling thread alone: handing work to a thread costs tens of
microseconds (waking an idle one can take a millisecond on a virtual machine). Splitting into
more, smaller pieces taken from a shared counter was measured and is slower (arm26 geometry,
121 frames: median 1.6 ms for two halves, 2.1 ms for eight pieces, 1.8 ms on one thread).
"""

from __future__ import annotations

import ctypes
import functools
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

LANES = 4              # frames per instruction of the generated code
PARALLEL_WORK = 1_000_000
"""Instructions × groups of four frames below which a call stays on one thread (~0.3 ms)."""

_POOL = ThreadPoolExecutor(max_workers=max(1, (os.cpu_count() or 1) - 1))
"""Threads kept for batch evaluation (ctypes releases the GIL), so a call starts none."""


@dataclass(frozen=True)
class BatchFunction:
    """Evaluates an SX function of one input at many frames: x (N, n_in) -> one dense array
    (N, rows, cols) per output. ``instructions``: the function's SX instruction count."""

    library: ctypes.CDLL
    symbol: str
    n_in: int
    n_out: tuple[int, ...]
    patterns: tuple[tuple[int, int, np.ndarray, np.ndarray], ...]   # rows, cols, nz rows, nz cols
    instructions: int
    threads: int = 2
    path: Path | None = None      # the library's file

    def __call__(self, x: np.ndarray) -> list[np.ndarray]:
        x = np.ascontiguousarray(x, dtype=float)
        n = len(x)
        padded = -(-n // LANES) * LANES
        if padded != n:
            x = np.vstack([x, np.repeat(x[-1:], padded - n, axis=0)])
        outs = [np.empty((padded, size)) for size in self.n_out]
        groups = padded // LANES
        if groups * self.instructions < PARALLEL_WORK or self.threads == 1:
            self._run(x, outs, 0, padded)
        else:
            parts = [p for p in np.array_split(np.arange(groups), self.threads) if len(p)]
            jobs = [_POOL.submit(self._run, x, outs, p[0] * LANES, len(p) * LANES)
                    for p in parts[1:]]
            self._run(x, outs, parts[0][0] * LANES, len(parts[0]) * LANES)   # this thread too
            for job in jobs:
                job.result()
        return [self._dense(o[:n], pattern) for o, pattern in zip(outs, self.patterns, strict=True)]

    @staticmethod
    def _dense(values, pattern):
        rows, cols, nz_rows, nz_cols = pattern
        if cols == 1 and values.shape[1] == rows and (nz_rows == np.arange(rows)).all():
            return values.reshape(len(values), rows, 1)        # a dense column: no copy
        dense = np.zeros((len(values), rows, cols))
        dense[:, nz_rows, nz_cols] = values
        return dense

    def _run(self, x, outs, start, count):
        pointers = (ctypes.POINTER(ctypes.c_double) * len(outs))(
            *[o[start:].ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for o in outs])
        getattr(self.library, self.symbol)(
            x[start:].ctypes.data_as(ctypes.POINTER(ctypes.c_double)), pointers,
            ctypes.c_long(count))


@dataclass(frozen=True)
class StagedBatch:
    """A batch in two stages: ``first`` gives rows (N, R, K) and 0/1 flags (N, S, 1), flag k
    saying whether the row ``rest[k][0]`` is final; where it is not, ``rest[k][1]`` (a batch
    giving that one row, (N, 1, K)) is evaluated at those frames only and replaces it. Returns
    [rows]."""

    first: BatchFunction
    rest: tuple[tuple[int, BatchFunction], ...]

    def __call__(self, x: np.ndarray) -> list[np.ndarray]:
        x = np.ascontiguousarray(x, dtype=float)
        rows, flags = self.first(x)
        for k, (row, final) in enumerate(self.rest):
            going = np.flatnonzero(flags[:, k, 0] == 0)
            if going.size:
                rows[going, row] = final(x[going])[0][:, 0]
        return [rows]


def map_frames(fn: ca.Function, *inputs: np.ndarray, threads: int = 1) -> list[np.ndarray]:
    """``fn`` (dense inputs) at N frames: each input (N,) for a scalar, (N, rows) or
    (N, rows, cols), the same for all frames if it has no frame axis; returns one dense array
    (N, rows, cols) per output. One call of ``fn.map(N)`` (on ``threads`` threads)."""
    shapes_in, patterns = _layout(fn)
    n = next(len(x) for x, (_, _, own) in zip(inputs, shapes_in, strict=True)
             if np.ndim(x) > own)
    args = [_column_major(x, shape, n, fn.name_in(k))
            for k, (x, shape) in enumerate(zip(inputs, shapes_in, strict=True))]
    results = [np.empty((n, len(pattern[2]))) for pattern in patterns]
    buffer, evaluate = _mapped(fn, n, threads).buffer()
    for k, x in enumerate(args):
        buffer.set_arg(k, memoryview(x))
    for k, y in enumerate(results):
        buffer.set_res(k, memoryview(y))
    evaluate()
    return [BatchFunction._dense(y, pattern) for y, pattern in zip(results, patterns, strict=True)]


@functools.lru_cache(maxsize=1024)
def _mapped(fn: ca.Function, frames: int, threads: int = 1) -> ca.Function:
    return fn.map(frames, "thread", threads) if threads > 1 and frames > 1 else fn.map(frames)


@functools.lru_cache(maxsize=128)
def _layout(fn: ca.Function):
    """Per input (rows, cols, axes of one frame's value: 0 scalar, 1 vector, 2 matrix); per
    output (rows, cols, nonzero rows, nonzero cols)."""
    shapes = tuple((fn.size1_in(k), fn.size2_in(k),
                    0 if fn.numel_in(k) == 1 else 1 if fn.size2_in(k) == 1 else 2)
                   for k in range(fn.n_in()))
    patterns = tuple((sp.size1(), sp.size2(), np.array(sp.row(), int), np.array(sp.get_col(), int))
                     for sp in (fn.sparsity_out(k) for k in range(fn.n_out())))
    return shapes, patterns


def _column_major(x, shape, n: int, name: str) -> np.ndarray:
    """(n, rows * cols) C-ordered: each frame's matrix column by column, as CasADi stores it."""
    rows, cols, own = shape
    x = np.asarray(x, float)
    if x.ndim == own:
        x = np.broadcast_to(x, (n, *x.shape))
    if x.size != n * rows * cols:
        raise ValueError(f"input '{name}': shape {x.shape}, expected ({n}, {rows}, {cols})")
    if cols == 1:
        return np.ascontiguousarray(x.reshape(n, rows))
    return np.ascontiguousarray(x.reshape(n, rows, cols).transpose(0, 2, 1)).reshape(n, rows * cols)
