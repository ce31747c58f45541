"""Whether a call runs compiled code: the ``jit`` argument of the functions that evaluate a
model, and its default.

``jit=True`` compiles (once; cached), ``jit=False`` runs CasADi's virtual machine, and the
default ``jit=None`` runs compiled code where the cache already holds it for this model (built by
an earlier ``jit=True`` call or ``brachium cache warm MODEL``) and the virtual machine otherwise,
so no call starts a compile that was not asked for. The environment variable ``BRACHIUM_JIT``
changes what the default means: ``always`` (compile where needed), ``never`` (the virtual
machine), ``auto`` (the default).
"""

from __future__ import annotations

import os

from ..errors import InputError

JIT = "BRACHIUM_JIT"
"""Environment variable: what ``jit=None`` means (``auto``, ``always`` or ``never``)."""
MODES = {"auto": None, "always": True, "never": False}


def jit_choice(jit: bool | None) -> bool | None:
    """``jit`` where given; for the default (None) what ``BRACHIUM_JIT`` says: True (compile),
    False (virtual machine) or None (compiled code only where the cache holds it)."""
    if jit is not None:
        return bool(jit)
    mode = os.environ.get(JIT, "auto").strip().lower() or "auto"
    if mode not in MODES:
        raise InputError(f"{JIT}={os.environ[JIT]!r}: use one of {', '.join(MODES)}")
    return MODES[mode]
