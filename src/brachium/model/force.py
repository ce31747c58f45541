"""Passive forces on coordinates as data (OpenSim ``CoordinateLimitForce``)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ModelError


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
