"""Musculotendon actuators as data (OpenSim property names)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import ModelError
from .path import GeometryPath


@dataclass(frozen=True)
class Thelen2003Curves:
    """Curve parameters of Thelen (2003) as OpenSim's ``Thelen2003Muscle`` names them.

    FmaxTendonStrain: tendon strain at max isometric force; FmaxMuscleStrain: passive fibre strain
    at max isometric force; KshapeActive: width of the active force-length Gaussian; KshapePassive:
    exponential shape of the passive curve; Af: force-velocity shape; Flen: max normalised
    lengthening force; fv_linear_extrap_threshold: normalised force-velocity value above which the
    curve is extrapolated linearly. Defaults are OpenSim 4.6's."""

    FmaxTendonStrain: float = 0.04
    FmaxMuscleStrain: float = 0.6
    KshapeActive: float = 0.45
    KshapePassive: float = 5.0
    Af: float = 0.25
    Flen: float = 1.4
    fv_linear_extrap_threshold: float = 0.95


@dataclass(frozen=True)
class DeGrooteFregly2016Curves:
    """Curve parameters of De Groote et al. (2016): tendon strain at max isometric force (used to
    set the tendon stiffness), passive fibre strain at max isometric force."""

    tendon_strain_at_one_norm_force: float = 0.049
    passive_fiber_strain_at_one_norm_force: float = 0.6


@dataclass(frozen=True)
class UnsupportedCurves:
    """Stands for a muscle model whose force curves brachium does not evaluate yet (``kind``,
    the OpenSim class name): its path (lengths, moment arms) works; force analyses raise."""

    kind: str


@dataclass(frozen=True)
class Muscle:
    """A Hill-type musculotendon unit.

    Forces in N, lengths in m, max_contraction_velocity in optimal fibre lengths per second,
    angles in rad, time constants in s."""

    name: str
    path: GeometryPath
    max_isometric_force: float
    optimal_fiber_length: float
    tendon_slack_length: float
    pennation_angle_at_optimal: float = 0.0
    max_contraction_velocity: float = 10.0
    activation_time_constant: float = 0.01
    deactivation_time_constant: float = 0.04
    minimum_activation: float = 0.01
    maximum_pennation_angle: float = math.acos(0.1)
    ignore_tendon_compliance: bool = False
    curves: Thelen2003Curves | DeGrooteFregly2016Curves | UnsupportedCurves = field(
        default_factory=Thelen2003Curves)
    default_activation: float = 0.05

    def __post_init__(self):
        positive = ("max_isometric_force", "optimal_fiber_length", "tendon_slack_length",
                    "max_contraction_velocity", "activation_time_constant",
                    "deactivation_time_constant")
        for name in positive:
            value = getattr(self, name)
            if not (isinstance(value, int | float) and value > 0 and math.isfinite(value)):
                raise ModelError(f"muscle '{self.name}': {name} must be > 0, got {value}")
        if not 0 <= self.pennation_angle_at_optimal < math.pi / 2:
            raise ModelError(
                f"muscle '{self.name}': pennation_angle_at_optimal must be in [0, pi/2) rad, "
                f"got {self.pennation_angle_at_optimal}"
            )
        if not 0 <= self.minimum_activation < 1:
            raise ModelError(
                f"muscle '{self.name}': minimum_activation must be in [0, 1), "
                f"got {self.minimum_activation}"
            )

    @property
    def fiber_width(self) -> float:
        """Constant-thickness pennation: l_o^M sin(alpha_o) (m)."""
        return self.optimal_fiber_length * math.sin(self.pennation_angle_at_optimal)
