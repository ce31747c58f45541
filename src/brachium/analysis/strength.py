"""Maximum isometric moment about a coordinate: fibres equilibrated at zero velocity,
moment = Σ r_i F_i^T per muscle and per muscle group."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..compile import compile_model
from ..errors import InputError
from ..model import Model
from ..muscle.equilibrium import MuscleState, solve_isometric_equilibrium
from ..path_checks import PathChecks, path_tables, with_path_message
from ..results import Result
from .geometry import as_postures, checked_geometry


@dataclass(frozen=True)
class IsometricStrength(Result):
    """Per-muscle and per-group isometric moments about ``coordinate`` at N postures.

    q: (N, C) rad; moment_arm, tendon_force (N), moment (N·m): (N, M); groups: name -> muscle
    names; group_moment: name -> (N,) N·m; state: fibre state from the equilibrium solve."""

    coordinate: str
    muscle_names: list[str]
    coordinate_names: list[str]
    q: np.ndarray
    activation: np.ndarray
    moment_arm: np.ndarray
    tendon_force: np.ndarray
    moment: np.ndarray
    groups: dict[str, list[str]]
    group_moment: dict[str, np.ndarray]
    state: MuscleState
    path_checks: PathChecks | None = None
    """Muscle paths repaired or flagged at these postures (:mod:`brachium.path_checks`)."""

    @property
    def success(self) -> bool:
        """Whether every fibre was equilibrated at every posture."""
        return bool(self.state.converged.all())

    @property
    def message(self) -> str:
        """The frames and muscles that did not equilibrate, and any repaired paths."""
        failures = self.state.failures(self.muscle_names)
        text = "all fibres equilibrated" if not failures else "; ".join(failures[:10])
        return with_path_message(text, self.path_checks)

    def to_dataframe(self) -> pd.DataFrame:
        """Wide table: one row per posture; angles in degrees, forces in N, moments in N·m."""
        columns = {f"{c}_deg": np.degrees(self.q[:, i]) for i, c in enumerate(self.coordinate_names)}
        for j, name in enumerate(self.muscle_names):
            columns[f"{name}_activation"] = self.activation[:, j]
            columns[f"{name}_tendon_force"] = self.tendon_force[:, j]
            columns[f"{name}_normalized_fiber_length"] = self.state.normalized_fiber_length[:, j]
            columns[f"{name}_moment_arm"] = self.moment_arm[:, j]
            columns[f"{name}_moment"] = self.moment[:, j]
        for group, values in self.group_moment.items():
            columns[f"{group}_moment"] = values
        return pd.DataFrame(columns)

    def tables(self) -> dict[str, pd.DataFrame]:
        return {"strength": self.to_dataframe(), **path_tables(self.path_checks)}

    def summary(self) -> dict:
        return {"coordinate": self.coordinate, "postures": len(self.q),
                "peak_group_moment_Nm": {g: float(np.max(np.abs(v)))
                                         for g, v in self.group_moment.items()}}


def _activations(model: Model, activations, n: int) -> np.ndarray:
    names = model.muscle_names
    if activations is None:
        return np.ones((n, len(names)))
    if isinstance(activations, Mapping):
        unknown = set(activations) - set(names)
        if unknown:
            raise InputError(f"activations: unknown muscle(s) {sorted(unknown)}; model has {names}")
        activations = [activations.get(name, 1.0) for name in names]
    try:
        array = np.broadcast_to(np.asarray(activations, float), (n, len(names))).copy()
    except (TypeError, ValueError):
        raise InputError(f"activations: expected one number, a mapping muscle -> a or an array "
                         f"broadcastable to ({n}, {len(names)}), got shape "
                         f"{np.shape(activations)}") from None
    if not np.isfinite(array).all() or (array < 0).any() or (array > 1).any():
        raise InputError("activations must be finite and within [0, 1]")
    return array


def _default_groups(model: Model, arms: np.ndarray, coordinate: str) -> dict[str, list[str]]:
    """Muscles whose mean moment arm is positive / negative about the coordinate: named
    "flexors" / "extensors" for a flexion coordinate, else "positive" / "negative"."""
    mean = arms.mean(axis=0)
    names = ("flexors", "extensors") if "flex" in coordinate.lower() else ("positive", "negative")
    return {names[0]: [n for n, r in zip(model.muscle_names, mean, strict=True) if r > 0],
            names[1]: [n for n, r in zip(model.muscle_names, mean, strict=True) if r < 0]}


def max_isometric_moment(model: Model, q, coordinate: str, *, activations=None,
                         groups: Mapping[str, list[str]] | None = None,
                         jit: bool | None = None) -> IsometricStrength:
    """Isometric moment of every muscle about ``coordinate`` at postures q (N, C), rad.

    activations: None (all 1), a mapping muscle -> a, or an array broadcastable to (N, M).
    groups: name -> muscle names; default groups muscles by the sign of their mean moment arm
    ("flexors"/"extensors" for a coordinate whose name contains "flex", else
    "positive"/"negative"). ``jit``: native geometry code (see ``compile_model``)."""
    q = as_postures(model, q)
    column = model.coordinate_index(coordinate)
    geometry = checked_geometry(compile_model(model, jit=jit), q)
    geometry.checks.warn()
    lengths, arms = geometry
    arm = arms[:, :, column]
    a = _activations(model, activations, len(q))
    state = solve_isometric_equilibrium(list(model.muscles), lengths, a)
    moment = state.tendon_force * arm
    groups = dict(groups) if groups is not None else _default_groups(model, arm, coordinate)
    index = {n: i for i, n in enumerate(model.muscle_names)}
    for group, members in groups.items():
        missing = [m for m in members if m not in index]
        if missing:
            raise InputError(f"group '{group}': unknown muscle(s) {missing}")
    group_moment = {g: moment[:, [index[m] for m in members]].sum(axis=1)
                    for g, members in groups.items()}
    return IsometricStrength(coordinate, model.muscle_names, model.coordinate_names, q, a, arm,
                             state.tendon_force, moment, groups, group_moment, state,
                             geometry.checks)
