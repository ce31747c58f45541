"""Isometric strength protocols: a sweep of one coordinate with the others held, and the maximum
(or passive) moment in one direction about one coordinate (seed 000: 8 protocols on the EJC;
seed 002: shoulder to finger, :mod:`brachium.analysis.holzbaur`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import ModelError
from ..model import Model
from ..path_checks import PathChecks, path_tables, with_path_message
from ..results import Result
from .geometry import as_postures
from .strength import max_isometric_moment


@dataclass(frozen=True)
class Protocol:
    """Isometric moment about ``coordinate`` in ``direction`` (+1 or -1) while ``sweep`` runs
    over ``angles_deg`` (degrees).

    fixed_deg: coordinates held at these values; the model must have them.
    neutral_deg: coordinates held at these values where the model has them (a paper's "all
    other degrees of freedom neutral"); the rest stay at the model's defaults.
    activation: of every muscle (1: maximum isometric moment; 0: passive moment).
    net: False sums the muscles whose moment arm points in ``direction`` at each posture (the
    antagonists taken as inactive); True sums every muscle's moment (a passive joint moment).
    """

    name: str
    coordinate: str
    direction: int
    sweep: str
    angles_deg: tuple[float, ...]
    fixed_deg: dict[str, float] = field(default_factory=dict)
    neutral_deg: dict[str, float] = field(default_factory=dict)
    activation: float = 1.0
    net: bool = False
    description: str = field(default="", compare=False)

    @property
    def required_coordinates(self) -> list[str]:
        """Coordinates a model must have to run this protocol."""
        return list(dict.fromkeys([self.coordinate, self.sweep, *self.fixed_deg]))

    def unavailable_reason(self, model: Model) -> str | None:
        """Why the protocol cannot run on ``model`` (a missing or coupled coordinate, a held or
        swept angle outside its range), or None if it can."""
        names = set(model.coordinate_names)
        independent = set(model.independent_coordinate_names)
        for name in self.required_coordinates:
            if name not in names:
                return f"model '{model.name}' has no coordinate '{name}'"
            if name not in independent or model.coordinate(name).locked:
                return f"coordinate '{name}' of model '{model.name}' is coupled or locked"
        values = {**{k: v for k, v in self.neutral_deg.items() if k in names}, **self.fixed_deg}
        checks = [(k, [v]) for k, v in values.items()] + [(self.sweep, list(self.angles_deg))]
        for name, angles in checks:
            coordinate = model.coordinate(name)
            if name not in independent or coordinate.motion_type != "rotational":
                continue
            lo, hi = np.degrees(coordinate.range)
            outside = [a for a in angles if not lo - 1e-4 <= a <= hi + 1e-4]
            if outside:
                return (f"{name} = {outside[0]:g} deg is outside its range {lo:g} .. {hi:g} deg "
                        f"in model '{model.name}'")
        return None

    def postures(self, model: Model, angles_deg=None) -> np.ndarray:
        """(N, C) postures in rad: defaults, then neutral values the model has, then the fixed
        values, then the sweep."""
        for name in self.required_coordinates:
            if name not in model.coordinate_names:
                raise ModelError(f"protocol '{self.name}' needs coordinate '{name}', which model "
                                 f"'{model.name}' does not have (it has {model.coordinate_names})")
        angles = np.asarray(self.angles_deg if angles_deg is None else angles_deg, float)
        q = np.tile([c.default_value for c in model.coordinates], (len(angles), 1))
        names = model.coordinate_names
        held = {**{k: v for k, v in self.neutral_deg.items() if k in names}, **self.fixed_deg}
        for name, value in held.items():
            q[:, model.coordinate_index(name)] = np.radians(value)
        q[:, model.coordinate_index(self.sweep)] = np.radians(angles)
        return as_postures(model, q, f"protocol '{self.name}'")      # refuses out-of-range


@dataclass(frozen=True)
class ProtocolResult(Result):
    """Per-posture moments (N·m, signed as the coordinate) of the muscles summed by the
    protocol, their sum, and every muscle's normalised fibre length."""

    protocol: Protocol
    angles_deg: np.ndarray
    muscle_names: list[str]
    muscle_moment: np.ndarray          # (N, M), zero for muscles not summed
    moment: np.ndarray                 # (N,)
    normalized_fiber_length: np.ndarray
    converged: bool
    path_checks: PathChecks | None = None
    """Muscle paths repaired or flagged at the protocol's postures."""

    @property
    def success(self) -> bool:
        return bool(self.converged)

    @property
    def message(self) -> str:
        return with_path_message("all fibres equilibrated" if self.converged
                           else f"{self.protocol.name}: not every fibre equilibrated",
                           self.path_checks)

    def tables(self) -> dict[str, pd.DataFrame]:
        return {self.protocol.name: self.to_dataframe(), **path_tables(self.path_checks)}

    def figures(self, folder: Path) -> list[Path]:
        from ..plots import plot_curves

        curves = {n: self.muscle_moment[:, j] for j, n in enumerate(self.muscle_names)
                  if np.any(self.muscle_moment[:, j] != 0)}
        curves["total"] = self.moment
        return [plot_curves(self.angles_deg, curves, xlabel=f"{self.protocol.sweep} (deg)",
                            ylabel=f"moment about {self.protocol.coordinate} (N m)",
                            title=self.protocol.name, path=folder / f"{self.protocol.name}.png",
                            emphasis=("total",))]

    def to_dataframe(self) -> pd.DataFrame:
        columns = {"protocol": self.protocol.name, f"{self.protocol.sweep}_deg": self.angles_deg,
                   "moment_Nm": self.moment}
        for j, name in enumerate(self.muscle_names):
            columns[f"{name}_moment_Nm"] = self.muscle_moment[:, j]
            columns[f"{name}_normalized_fiber_length"] = self.normalized_fiber_length[:, j]
        return pd.DataFrame(columns)

    def curve(self) -> pd.DataFrame:
        """Long layout shared by all protocols: protocol, sweep, angle_deg, moment_Nm."""
        return pd.DataFrame({"protocol": self.protocol.name, "sweep": self.protocol.sweep,
                             "angle_deg": self.angles_deg, "moment_Nm": self.moment})


def run_protocol(model: Model, protocol: Protocol, angles_deg=None, *,
                 jit: bool | None = None) -> ProtocolResult:
    """Every muscle at the protocol's activation, fibres equilibrated at zero velocity; the
    moment sums the muscles whose moment arm points in the protocol's direction (antagonists
    taken as inactive), or every muscle for a ``net`` protocol."""
    q = protocol.postures(model, angles_deg)
    strength = max_isometric_moment(model, q, protocol.coordinate,
                                    activations=protocol.activation, jit=jit)
    if protocol.net:
        muscle_moment = strength.moment
    else:
        acting = protocol.direction * strength.moment_arm > 0
        muscle_moment = np.where(acting, strength.moment, 0.0)
    return ProtocolResult(protocol, np.degrees(q[:, model.coordinate_index(protocol.sweep)]),
                          model.muscle_names, muscle_moment, muscle_moment.sum(axis=1),
                          strength.state.normalized_fiber_length, strength.success,
                          strength.path_checks)
