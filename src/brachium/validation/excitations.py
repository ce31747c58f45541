"""Excitations for forward simulation: a table or a function of time; muscles' values in 0..1,
reserve actuators' controls any finite number, and a table covering the simulated span (it is
interpolated linearly between its samples, never extrapolated)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..errors import InputError
from .sampling import check_covers
from .tables import as_table, row_place, source_of

TOLERANCE = 1e-6
"""Excitations may leave 0..1 by this much (an optimizer's bounds are met to ~1e-8); such values
are clipped into 0..1."""


def check_excitation_table(table, muscles: list[str], reserves: list[str],
                           span: tuple[float, float] | None) -> pd.DataFrame:
    """``table`` with a column per muscle (0..1, values within :data:`TOLERANCE` of it clipped)
    and reserve (finite), covering ``span`` (s; None: any)."""
    table = as_table(table, "excitations")
    where = source_of(table, "excitations")
    names = muscles + reserves
    missing = [n for n in names if n not in table.columns]
    if missing:
        raise InputError(f"{where}: no column for muscle(s) or reserve(s) {missing} (columns "
                         f"{[str(c) for c in table.columns]})")
    values = table[names].to_numpy(float)
    for j, name in enumerate(names):
        k = _first_bad(values[:, j], name in muscles)
        if k is not None:
            raise InputError(f"{where}: {_what(name, muscles)} '{name}' is {values[k, j]:.6g} at "
                             f"{row_place(table, k)}; {_rule(name, muscles)}")
    t = table.index.to_numpy(float)
    if span is not None:
        check_covers((t[0], t[-1]), span, where, "the simulation",
                     "give excitations up to t_end (--t-end), or end the simulation earlier")
    clipped = table.copy()
    clipped[muscles] = np.clip(values[:, :len(muscles)], 0.0, 1.0)
    return clipped


def check_excitation_values(t: float, values: np.ndarray, muscles: list[str],
                            reserves: list[str]) -> np.ndarray:
    """One sample of an excitation function at time ``t`` (s): the right count, muscles in
    0..1, reserve controls finite."""
    names = muscles + reserves
    if values.shape != (len(names),):
        raise InputError(f"excitations({t:g}) gave {values.size} values for {len(names)} "
                         f"muscles and reserves {names}")
    for j, name in enumerate(names):
        if _first_bad(values[j:j + 1], name in muscles) is not None:
            raise InputError(f"excitations({t:g}): {_what(name, muscles)} '{name}' is "
                             f"{values[j]:.6g}; {_rule(name, muscles)}")
    values = values.copy()
    values[:len(muscles)] = np.clip(values[:len(muscles)], 0.0, 1.0)
    return values


def _first_bad(column: np.ndarray, muscle: bool) -> int | None:
    bad = ~np.isfinite(column)
    if muscle:
        bad |= (column < -TOLERANCE) | (column > 1 + TOLERANCE)
    return int(np.argmax(bad)) if bad.any() else None


def _what(name: str, muscles: list[str]) -> str:
    return "excitation of muscle" if name in muscles else "control of reserve"


def _rule(name: str, muscles: list[str]) -> str:
    return ("excitations lie in 0..1" if name in muscles
            else "a reserve's control must be a finite number")
