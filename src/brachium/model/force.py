"""Passive force elements as data: OpenSim's ``CoordinateLimitForce`` and ``Ligament``."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ModelError
from ..functions import CoordinateFunction
from .path import GeometryPath


@dataclass(frozen=True)
class CoordinateLimitForce:
    """A generalized force that resists a coordinate beyond its limits (OpenSim 4.6 semantics).

    SI units, converted from OpenSim's degrees by the reader: stiffnesses in N·m/rad (N/m),
    limits and transition width in rad (m), damping in N·m·s/rad (N·s/m). Beyond the upper
    limit the stiffness rises smoothly from 0 to ``upper_stiffness`` over ``transition``
    (likewise below the lower limit); damping is scaled by the same transition."""

    name: str
    coordinate: str
    upper_stiffness: float
    upper_limit: float
    lower_stiffness: float
    lower_limit: float
    damping: float = 0.0
    transition: float = math.radians(5.0)

    def __post_init__(self):
        for key in ("upper_stiffness", "lower_stiffness", "damping"):
            value = getattr(self, key)
            if not (math.isfinite(value) and value >= 0):
                raise ModelError(f"coordinate limit force '{self.name}': {key} must be >= 0, "
                                 f"got {value}")
        if not self.transition > 0:
            raise ModelError(f"coordinate limit force '{self.name}': transition must be > 0, "
                             f"got {self.transition}")
        if not self.lower_limit <= self.upper_limit:
            raise ModelError(f"coordinate limit force '{self.name}': lower_limit "
                             f"{self.lower_limit} is above upper_limit {self.upper_limit}")


@dataclass(frozen=True)
class Ligament:
    """A passive path actuator (OpenSim ``Ligament``): tension (N) = pcsa_force ·
    force_length_curve(l / resting_length) when its path length l exceeds resting_length (m),
    else 0."""

    name: str
    path: GeometryPath
    resting_length: float
    pcsa_force: float
    force_length_curve: CoordinateFunction

    def __post_init__(self):
        if not (math.isfinite(self.resting_length) and self.resting_length > 0):
            raise ModelError(f"ligament '{self.name}': resting_length must be > 0, got "
                             f"{self.resting_length}")
        if not (math.isfinite(self.pcsa_force) and self.pcsa_force >= 0):
            raise ModelError(f"ligament '{self.name}': pcsa_force must be >= 0, got "
                             f"{self.pcsa_force}")
