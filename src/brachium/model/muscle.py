"""Musculotendon actuators as data (OpenSim property names)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import ModelError
from ..functions import CoordinateFunction, SimmSpline
from .hashing import cached_hash, state_without_hash
from .path import FunctionBasedPath, GeometryPath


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
    set the tendon stiffness), passive fibre strain at max isometric force, the steepness b of
    the tanh that blends activation and deactivation (OpenSim's
    ``activation_dynamics_smoothing``: default 0.1, 10 recommended), and fibre damping
    (normalised force per normalised velocity)."""

    tendon_strain_at_one_norm_force: float = 0.049
    passive_fiber_strain_at_one_norm_force: float = 0.6
    activation_smoothing: float = 0.1
    fiber_damping: float = 0.0


def _check(curve: str, condition: bool, message: str) -> None:
    if not condition:
        raise ModelError(f"{curve}: {message}")


ROOT_EPS = math.sqrt(2.220446049250313e-16)   # OpenSim's margin between curve abscissae
MILLARD_MIN_DAMPING = 0.001                    # smaller fiber_damping means none (as OpenSim)


@dataclass(frozen=True)
class ActiveForceLengthCurve:
    """OpenSim's ``ActiveForceLengthCurve`` (Millard 2012): normalised fibre lengths where the
    steep ascending limb starts (min_norm_active_fiber_length), turns into the shallow ascending
    limb (transition_norm_fiber_length) and where the descending limb ends
    (max_norm_active_fiber_length); the shallow limb's slope; the curve's floor (minimum_value).
    The plateau is at normalised length 1. Defaults are OpenSim 4.6's."""

    min_norm_active_fiber_length: float = 0.47 - 0.0259
    transition_norm_fiber_length: float = 0.73
    max_norm_active_fiber_length: float = 1.8123
    shallow_ascending_slope: float = 0.8616
    minimum_value: float = 0.1

    def __post_init__(self):
        name = "ActiveForceLengthCurve"
        x0, x1 = self.min_norm_active_fiber_length, self.transition_norm_fiber_length
        x3 = self.max_norm_active_fiber_length
        _check(name, x0 >= 0, f"min_norm_active_fiber_length must be >= 0, got {x0}")
        _check(name, x1 > x0 + ROOT_EPS, f"transition_norm_fiber_length ({x1}) must exceed "
                                         f"min_norm_active_fiber_length ({x0})")
        _check(name, 1.0 > x1 + ROOT_EPS,
               f"transition_norm_fiber_length must be below 1, got {x1}")
        _check(name, x3 > 1.0 + ROOT_EPS,
               f"max_norm_active_fiber_length must exceed 1, got {x3}")
        _check(name, 0 <= self.minimum_value < 1,
               f"minimum_value must be in [0, 1), got {self.minimum_value}")
        bound = (1.0 - self.minimum_value) / (1.0 - x1)
        _check(name, 0 <= self.shallow_ascending_slope < bound,
               f"shallow_ascending_slope must be in [0, {bound:.6g}), got "
               f"{self.shallow_ascending_slope}")


@dataclass(frozen=True)
class ForceVelocityCurve:
    """OpenSim's ``ForceVelocityCurve`` (Millard 2012) in normalised fibre velocity (-1: maximum
    shortening, +1: maximum lengthening): slopes at and near -1, at 0 and near and at +1, the
    force multiplier at +1, and the bend of the concentric and eccentric halves. Defaults are
    OpenSim 4.6's."""

    concentric_slope_at_vmax: float = 0.0
    concentric_slope_near_vmax: float = 0.25
    isometric_slope: float = 5.0
    eccentric_slope_at_vmax: float = 0.0
    eccentric_slope_near_vmax: float = 0.15
    max_eccentric_velocity_force_multiplier: float = 1.4
    concentric_curviness: float = 0.6
    eccentric_curviness: float = 0.9

    def __post_init__(self):
        name, fmax = "ForceVelocityCurve", self.max_eccentric_velocity_force_multiplier
        _check(name, fmax > 1, f"max_eccentric_velocity_force_multiplier must exceed 1, got {fmax}")
        _check(name, 0 <= self.concentric_slope_at_vmax < 1,
               f"concentric_slope_at_vmax must be in [0, 1), got {self.concentric_slope_at_vmax}")
        _check(name, ROOT_EPS <= self.concentric_slope_near_vmax < 1,
               f"concentric_slope_near_vmax must be in (0, 1), got "
               f"{self.concentric_slope_near_vmax}")
        _check(name, self.isometric_slope > 1,
               f"isometric_slope must exceed 1, got {self.isometric_slope}")
        _check(name, 0 <= self.eccentric_slope_at_vmax < fmax - 1,
               f"eccentric_slope_at_vmax must be in [0, {fmax - 1:.6g}), got "
               f"{self.eccentric_slope_at_vmax}")
        _check(name, ROOT_EPS <= self.eccentric_slope_near_vmax < fmax - 1,
               f"eccentric_slope_near_vmax must be in (0, {fmax - 1:.6g}), got "
               f"{self.eccentric_slope_near_vmax}")
        for prop in ("concentric_curviness", "eccentric_curviness"):
            _check(name, 0 <= getattr(self, prop) <= 1,
                   f"{prop} must be in [0, 1], got {getattr(self, prop)}")


@dataclass(frozen=True)
class FiberForceLengthCurve:
    """OpenSim's ``FiberForceLengthCurve`` (Millard 2012 passive fibre force): fibre strain
    (normalised length - 1) where the force starts and where it reaches 1, and the optional
    stiffness at the end of the low-force region, stiffness at force 1 and curviness. The three
    optional properties are given together or not at all; when absent OpenSim uses
    stiffness_at_one_norm_force = 2 / (strain span), stiffness_at_low_force = 0.2,
    curviness = 0.75 (see :meth:`in_use`). Defaults are OpenSim 4.6's."""

    strain_at_zero_force: float = 0.0
    strain_at_one_norm_force: float = 0.7
    stiffness_at_low_force: float | None = None
    stiffness_at_one_norm_force: float | None = None
    curviness: float | None = None

    def __post_init__(self):
        name = "FiberForceLengthCurve"
        optional = (self.stiffness_at_low_force, self.stiffness_at_one_norm_force, self.curviness)
        _check(name, all(v is None for v in optional) or all(v is not None for v in optional),
               "stiffness_at_low_force, stiffness_at_one_norm_force and curviness must be given "
               "together or not at all")
        span = self.strain_at_one_norm_force - self.strain_at_zero_force
        _check(name, span > 0, f"strain_at_one_norm_force ({self.strain_at_one_norm_force}) "
                               f"must exceed strain_at_zero_force ({self.strain_at_zero_force})")
        k_low, k_iso, curviness = self.in_use()
        _check(name, k_iso > 1 / span, f"stiffness_at_one_norm_force must exceed "
                                       f"1/(strain span) = {1 / span:.6g}, got {k_iso}")
        _check(name, 0 < k_low < 1 / span, f"stiffness_at_low_force must be in (0, "
                                           f"{1 / span:.6g}), got {k_low}")
        _check(name, 0 <= curviness <= 1, f"curviness must be in [0, 1], got {curviness}")

    def in_use(self) -> tuple[float, float, float]:
        """(stiffness_at_low_force, stiffness_at_one_norm_force, curviness) as OpenSim uses them."""
        if self.curviness is None:
            return 0.2, 2.0 / (self.strain_at_one_norm_force - self.strain_at_zero_force), 0.75
        return self.stiffness_at_low_force, self.stiffness_at_one_norm_force, self.curviness


@dataclass(frozen=True)
class TendonForceLengthCurve:
    """OpenSim's ``TendonForceLengthCurve`` (Millard 2012): tendon strain at force 1 and the
    optional stiffness at force 1, force at the end of the toe region and curviness, given
    together or not at all; when absent OpenSim uses stiffness 1.375 / strain, toe-end force 2/3,
    curviness 0.5 (see :meth:`in_use`). Defaults are OpenSim 4.6's."""

    strain_at_one_norm_force: float = 0.049
    stiffness_at_one_norm_force: float | None = None
    norm_force_at_toe_end: float | None = None
    curviness: float | None = None

    def __post_init__(self):
        name = "TendonForceLengthCurve"
        optional = (self.stiffness_at_one_norm_force, self.norm_force_at_toe_end, self.curviness)
        _check(name, all(v is None for v in optional) or all(v is not None for v in optional),
               "stiffness_at_one_norm_force, norm_force_at_toe_end and curviness must be given "
               "together or not at all")
        strain = self.strain_at_one_norm_force
        _check(name, strain > 0, f"strain_at_one_norm_force must be > 0, got {strain}")
        k_iso, f_toe, curviness = self.in_use()
        _check(name, k_iso > 1 / strain, f"stiffness_at_one_norm_force must exceed "
                                         f"1/strain_at_one_norm_force = {1 / strain:.6g}, got "
                                         f"{k_iso}")
        _check(name, 0 < f_toe < 1, f"norm_force_at_toe_end must be in (0, 1), got {f_toe}")
        _check(name, 0 <= curviness <= 1, f"curviness must be in [0, 1], got {curviness}")

    def in_use(self) -> tuple[float, float, float]:
        """(stiffness_at_one_norm_force, norm_force_at_toe_end, curviness) as OpenSim uses them."""
        if self.curviness is None:
            return 1.375 / self.strain_at_one_norm_force, 2.0 / 3.0, 0.5
        return self.stiffness_at_one_norm_force, self.norm_force_at_toe_end, self.curviness


@dataclass(frozen=True)
class Millard2012Curves:
    """The four curves of OpenSim's ``Millard2012EquilibriumMuscle`` and its model parameters
    beyond :class:`Muscle`: fiber_damping (normalised damping; below 0.001 OpenSim uses 0, the
    classic undamped Hill model) and default_fiber_length (m; OpenSim's default is 0.1 m,
    whatever the optimal fibre length). Parameters are stored as the file gives them; the
    adjustments OpenSim makes when it loads the muscle (curve floor and end slopes set by the
    damped/undamped choice) are applied when the curves are built
    (:func:`brachium.muscle.millard2012.curves_in_use`)."""

    active_force_length_curve: ActiveForceLengthCurve = field(
        default_factory=ActiveForceLengthCurve)
    force_velocity_curve: ForceVelocityCurve = field(default_factory=ForceVelocityCurve)
    fiber_force_length_curve: FiberForceLengthCurve = field(default_factory=FiberForceLengthCurve)
    tendon_force_length_curve: TendonForceLengthCurve = field(
        default_factory=TendonForceLengthCurve)
    fiber_damping: float = 0.1
    default_fiber_length: float = 0.1

    def __post_init__(self):
        _check("Millard2012EquilibriumMuscle", self.fiber_damping >= 0,
               f"fiber_damping must be >= 0, got {self.fiber_damping}")

    @property
    def damped(self) -> bool:
        """Whether OpenSim uses the damped model (fiber_damping >= 0.001)."""
        return self.fiber_damping >= MILLARD_MIN_DAMPING


# OpenSim 4.6's default curves of Schutte1993Muscle_Deprecated (normalised fibre length or
# tendon strain -> normalised force), used when a file leaves a curve out
SCHUTTE_ACTIVE_DEFAULT = (
    (-5.307692, -4.307692, -1.923077, -0.884615, -0.269231, 0.230769, 0.461538, 0.52725,
     0.62875, 0.71875, 0.86125, 1.045, 1.2175, 1.43875, 1.5, 1.615385, 2.0, 2.961538, 3.692308,
     5.461538, 9.901902),
    (0.012188, 0.021899, 0.036466, 0.052493, 0.075312, 0.114158, 0.157859, 0.226667, 0.636667,
     0.856667, 0.95, 0.993333, 0.77, 0.246667, 0.193821, 0.133252, 0.072683, 0.044417,
     0.036341, 0.021899, 0.007332))
SCHUTTE_TENDON_DEFAULT = (
    (-10.0, -0.002, -0.001, 0.0, 0.00131, 0.00281, 0.00431, 0.00581, 0.00731, 0.00881, 0.0103,
     0.0118, 0.0123, 9.2, 9.201, 9.202, 20.0),
    (0.0, 0.0, 0.0, 0.0, 0.0108, 0.0257, 0.0435, 0.0652, 0.0915, 0.123, 0.161, 0.208, 0.227,
     345.0, 345.0, 345.0, 345.0))


@dataclass(frozen=True)
class Schutte1993Curves:
    """OpenSim's ``Schutte1993Muscle_Deprecated`` (Schutte 1993, SIMM's muscle): its curves as
    functions (active and passive force against normalised fibre length, tendon force against
    tendon strain) and its parameters: time_scale (s, the unit of its normalised time),
    activation1 and activation2 (activation rate constants), damping (normalised fibre damping
    in its force-velocity relation). passive_force_length_curve None means OpenSim's built-in
    exponential exp(8 (l - 1)) / exp(4), which it uses when the file has no passive curve.
    Defaults are OpenSim 4.6's."""

    active_force_length_curve: CoordinateFunction = field(
        default_factory=lambda: SimmSpline(*SCHUTTE_ACTIVE_DEFAULT))
    passive_force_length_curve: CoordinateFunction | None = None
    tendon_force_length_curve: CoordinateFunction = field(
        default_factory=lambda: SimmSpline(*SCHUTTE_TENDON_DEFAULT))
    time_scale: float = 0.1
    activation1: float = 7.667
    activation2: float = 1.459854
    damping: float = 0.1

    def __post_init__(self):
        for name in ("time_scale", "damping"):
            value = getattr(self, name)
            _check("Schutte1993Muscle_Deprecated", value > 0 and math.isfinite(value),
                   f"{name} must be > 0, got {value}")


@dataclass(frozen=True)
class Thelen2003DeprecatedCurves:
    """Curve parameters of OpenSim 2.x's ``Thelen2003Muscle`` (OpenSim 3.x:
    ``Thelen2003Muscle_Deprecated``), named as there: the Thelen (2003) curves of
    :class:`Thelen2003Curves` with that implementation's constants (rounded toe-region
    constants, a 0.001 tendon force floor, a passive curve not shifted to zero), a normalised
    fibre ``damping`` in its force-velocity inversion, and the maximum contraction velocity
    (optimal fibre lengths per s) interpolated with activation from ``Vmax0`` (a = 0) to
    ``Vmax`` (a = 1). Defaults are OpenSim 3.x's."""

    FmaxTendonStrain: float = 0.033
    FmaxMuscleStrain: float = 0.6
    KshapeActive: float = 0.5
    KshapePassive: float = 4.0
    Af: float = 0.3
    Flen: float = 1.8
    damping: float = 0.05
    Vmax: float = 10.0
    Vmax0: float = 5.0

    def __post_init__(self):
        for name in ("FmaxTendonStrain", "FmaxMuscleStrain", "KshapeActive", "Af", "Vmax",
                     "Vmax0"):
            value = getattr(self, name)
            _check("Thelen2003Muscle_Deprecated", value > 0 and math.isfinite(value),
                   f"{name} must be > 0, got {value}")
        _check("Thelen2003Muscle_Deprecated", self.Flen > 1, f"Flen must be > 1, got {self.Flen}")
        _check("Thelen2003Muscle_Deprecated", self.damping >= 0,
               f"damping must be >= 0, got {self.damping}")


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
    path: GeometryPath | FunctionBasedPath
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
    curves: (Thelen2003Curves | DeGrooteFregly2016Curves | Millard2012Curves | Schutte1993Curves
             | Thelen2003DeprecatedCurves | UnsupportedCurves) = field(default_factory=Thelen2003Curves)
    default_activation: float = 0.05

    __hash__ = cached_hash
    __getstate__ = state_without_hash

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
        if not 0 <= self.maximum_pennation_angle <= math.pi / 2:
            raise ModelError(
                f"muscle '{self.name}': maximum_pennation_angle must be in [0, pi/2] rad, "
                f"got {self.maximum_pennation_angle}"
            )
        classic_hill = (isinstance(self.curves, Millard2012Curves) and not self.curves.damped
                        and not self.ignore_tendon_compliance)
        if classic_hill and self.minimum_activation < 0.01:
            raise ModelError(
                f"muscle '{self.name}': minimum_activation must be >= 0.01 for a Millard2012 "
                f"muscle with an elastic tendon and no fiber_damping (OpenSim's classic Hill "
                f"model is singular at zero activation), got {self.minimum_activation}"
            )

    @property
    def fiber_width(self) -> float:
        """Constant-thickness pennation: l_o^M sin(alpha_o) (m)."""
        return self.optimal_fiber_length * math.sin(self.pennation_angle_at_optimal)
