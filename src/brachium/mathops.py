"""Elementary functions that work on floats, NumPy arrays and CasADi symbols alike.

Curves and geometry are written once with these, then evaluated numerically (vectorised NumPy)
or symbolically (CasADi SX/MX, for exact derivatives and optimal control).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

_CASADI_TYPES = (ca.SX, ca.MX, ca.DM)


def is_symbolic(*values) -> bool:
    """True if any value is a CasADi SX, MX or DM."""
    return any(isinstance(v, _CASADI_TYPES) for v in values)


def _pick(name):
    np_fn, ca_fn = getattr(np, name), getattr(ca, name)

    def fn(*args):
        return ca_fn(*args) if is_symbolic(*args) else np_fn(*args)

    fn.__name__ = name
    return fn


exp = _pick("exp")
log = _pick("log")
sqrt = _pick("sqrt")
cos = _pick("cos")
arcsin = _pick("arcsin")
sinh = _pick("sinh")
tanh = _pick("tanh")
arcsinh = _pick("arcsinh")
fmin = _pick("fmin")
fmax = _pick("fmax")


def where(condition, if_true, if_false):
    """Elementwise choice; CasADi ``if_else`` for symbols, ``numpy.where`` otherwise."""
    if is_symbolic(condition, if_true, if_false):
        return ca.if_else(condition, if_true, if_false)
    return np.where(condition, if_true, if_false)


def clip(x, lo, hi):
    return fmin(fmax(x, lo), hi)
