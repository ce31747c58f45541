"""Isometric strength protocols: a sweep of one coordinate with the others fixed, and the
maximum moment in one direction about one coordinate (seed 000: 8 protocols on the EJC)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..model import Model
from .geometry import as_postures
from .strength import max_isometric_moment


@dataclass(frozen=True)
class Protocol:
    """Maximum isometric moment about ``coordinate`` in ``direction`` (+1 or -1) while
    ``sweep`` runs over ``angles_deg`` with the coordinates in ``fixed_deg`` held (degrees)."""

    name: str
    coordinate: str
    direction: int
    sweep: str
    angles_deg: tuple[float, ...]
    fixed_deg: dict[str, float] = field(default_factory=dict)

    def postures(self, model: Model, angles_deg=None) -> np.ndarray:
        """(N, C) postures in rad: defaults, then the fixed values, then the sweep."""
        angles = np.asarray(self.angles_deg if angles_deg is None else angles_deg, float)
        q = np.tile([c.default_value for c in model.coordinates], (len(angles), 1))
        for name, value in self.fixed_deg.items():
            q[:, model.coordinate_index(name)] = np.radians(value)
        q[:, model.coordinate_index(self.sweep)] = np.radians(angles)
        return as_postures(model, q, f"protocol '{self.name}'")      # refuses out-of-range


@dataclass(frozen=True)
class ProtocolResult:
    """Per-posture moments (N·m, signed as the coordinate) of the muscles acting in the
    protocol's direction, their sum, and every muscle's normalised fibre length."""

    protocol: Protocol
    angles_deg: np.ndarray
    muscle_names: list[str]
    muscle_moment: np.ndarray          # (N, M), zero for muscles acting the other way
    moment: np.ndarray                 # (N,)
    normalized_fiber_length: np.ndarray
    converged: bool

    def to_dataframe(self) -> pd.DataFrame:
        columns = {"protocol": self.protocol.name, f"{self.protocol.sweep}_deg": self.angles_deg,
                   "moment_Nm": self.moment}
        for j, name in enumerate(self.muscle_names):
            columns[f"{name}_moment_Nm"] = self.muscle_moment[:, j]
            columns[f"{name}_normalized_fiber_length"] = self.normalized_fiber_length[:, j]
        return pd.DataFrame(columns)


def run_protocol(model: Model, protocol: Protocol, angles_deg=None, *,
                 jit: bool = False) -> ProtocolResult:
    """Every muscle at full activation; the moment sums the muscles whose moment arm points
    in the protocol's direction (antagonists are taken as inactive)."""
    q = protocol.postures(model, angles_deg)
    strength = max_isometric_moment(model, q, protocol.coordinate, jit=jit)
    acting = protocol.direction * strength.moment_arm > 0
    muscle_moment = np.where(acting, strength.moment, 0.0)
    return ProtocolResult(protocol, np.degrees(q[:, model.coordinate_index(protocol.sweep)]),
                          model.muscle_names, muscle_moment, muscle_moment.sum(axis=1),
                          strength.state.normalized_fiber_length, strength.success)
