"""The path checks' functions (straight paths, repair candidates, built paths) evaluated at many
postures: as four-lane machine code where the model's geometry runs on compiled code, else on
CasADi's virtual machine. The numbers are the same.

Which one is set per call by :func:`checks_code` (:func:`~brachium.analysis.geometry.checked_geometry`
sets it from the compiled model): ``True`` compiles a function the first time it is evaluated
(``jit=True``: the user asked for compiled code), ``None`` takes machine code only where the
cache already holds it (the default, which starts no compile), ``False`` (no compiled geometry)
the virtual machine. On MoBL-ARMS a repair candidate compiles in about 14 s; it then loads in
milliseconds, where its serialized function takes 35 ms to load and 0.3 ms a posture to run.
"""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Callable, Iterator

import casadi as ca
import numpy as np

from .batch import map_frames
from .simd import recalled_machine_code, remembered_machine_code

_MODE: contextvars.ContextVar[bool | None] = contextvars.ContextVar("brachium_checks_code",
                                                                    default=False)


@contextlib.contextmanager
def checks_code(mode: bool | None) -> Iterator[None]:
    """Within the block, :func:`at_frames` compiles (True), takes compiled code from the cache
    where it is there (None), or runs the virtual machine (False)."""
    token = _MODE.set(mode)
    try:
        yield
    finally:
        _MODE.reset(token)


def at_frames(name: str, key: str, function: Callable[[], ca.Function], q: np.ndarray
              ) -> list[np.ndarray]:
    """The outputs of ``function()`` (one input, q) at the postures ``q`` (F, C), each (F, n):
    its entries at each posture in column-major order. ``name`` and ``key`` find its machine
    code in the cache; ``key`` must cover what the function depends on."""
    mode = _MODE.get()
    code = None
    if mode is True:
        code = remembered_machine_code(f"{name}_code", key, lambda: _columns(function()))
    elif mode is None:
        code = recalled_machine_code(f"{name}_code", key)
    if code is not None:
        return code(q)
    return [out.transpose(0, 2, 1).reshape(len(q), -1)     # column-major per frame
            for out in map_frames(function(), q)]


def _columns(fn: ca.Function) -> ca.Function:
    """``fn`` with each output as one dense column (what machine code packs)."""
    inputs = fn.sx_in()
    return ca.Function(fn.name(), inputs, [ca.densify(ca.vec(out)) for out in fn.call(inputs)])
