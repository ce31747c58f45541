"""Bodies, frames, coordinates and joints: the skeleton as frozen data (OpenSim names)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from ..errors import ModelError
from ..functions import Constant, CoordinateFunction

Vec3 = tuple[float, float, float]
GROUND = "ground"


def _vec3(value, what: str) -> Vec3:
    v = tuple(float(x) for x in value)
    if len(v) != 3:
        raise ModelError(f"{what}: expected 3 numbers, got {len(v)}")
    return v  # type: ignore[return-value]


@dataclass(frozen=True)
class Body:
    """A rigid body: mass (kg), centre of mass (m, body frame), inertia about the centre of mass
    (kg·m², ``Ixx Iyy Izz Ixy Ixz Iyz``)."""

    name: str
    mass: float = 0.0
    mass_center: Vec3 = (0.0, 0.0, 0.0)
    inertia: tuple[float, ...] = (0.0,) * 6

    def __post_init__(self):
        if self.mass < 0:
            raise ModelError(f"body '{self.name}': mass must be >= 0 kg, got {self.mass}")
        if len(self.inertia) != 6:
            raise ModelError(f"body '{self.name}': inertia needs 6 numbers, got {len(self.inertia)}")


@dataclass(frozen=True)
class OffsetFrame:
    """A frame fixed on a body (or ground): translation (m) and body-fixed X-Y-Z orientation (rad)
    relative to the body frame."""

    body: str
    translation: Vec3 = (0.0, 0.0, 0.0)
    orientation: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Coordinate:
    """A generalized coordinate: value in rad (rotational) or m (translational)."""

    name: str
    motion_type: Literal["rotational", "translational"] = "rotational"
    default_value: float = 0.0
    range: tuple[float, float] = (-3.141592653589793, 3.141592653589793)
    locked: bool = False
    clamped: bool = False

    def __post_init__(self):
        lo, hi = self.range
        if not lo <= hi:
            raise ModelError(
                f"coordinate '{self.name}': range must be (min, max) with min <= max, got {self.range}"
            )


@dataclass(frozen=True)
class TransformAxis:
    """One axis of a joint's spatial transform: a rotation (rad) or translation (m) along ``axis``
    (in the joint's parent frame, rotated by the preceding rotations), equal to
    ``function(*coordinates)``."""

    kind: Literal["rotation", "translation"]
    axis: Vec3
    coordinates: tuple[str, ...] = ()
    function: CoordinateFunction = field(default_factory=Constant)


@dataclass(frozen=True)
class Joint:
    """A joint between a parent frame and a child frame. ``transform_axes`` lists rotations (applied
    as a body-fixed sequence) then translations (along parent-frame axes), as in OpenSim's
    ``CustomJoint``; a ``PinJoint`` is one rotation about z, a ``WeldJoint`` has none."""

    name: str
    parent: OffsetFrame
    child: OffsetFrame
    coordinates: tuple[Coordinate, ...] = ()
    transform_axes: tuple[TransformAxis, ...] = ()
    kind: str = "CustomJoint"

    def __post_init__(self):
        own = {c.name for c in self.coordinates}
        for axis in self.transform_axes:
            for name in axis.coordinates:
                if name not in own:
                    raise ModelError(
                        f"joint '{self.name}': transform axis uses coordinate '{name}', which is not "
                        f"one of this joint's coordinates {sorted(own)}"
                    )
            if len(axis.coordinates) != axis.function.n_arguments:
                raise ModelError(
                    f"joint '{self.name}': a {type(axis.function).__name__} takes "
                    f"{axis.function.n_arguments} coordinate(s), the axis names {len(axis.coordinates)}"
                )


@dataclass(frozen=True)
class Marker:
    """A point fixed on a body (m, body frame)."""

    name: str
    body: str
    location: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class CoordinateCoupler:
    """A dependent coordinate that follows independent ones: q_dep = scale_factor ·
    function(q_indep...) (OpenSim ``CoordinateCouplerConstraint``)."""

    name: str
    dependent: str
    independents: tuple[str, ...]
    function: CoordinateFunction
    scale_factor: float = 1.0

    def __post_init__(self):
        if len(self.independents) != self.function.n_arguments:
            raise ModelError(f"coupler '{self.name}': a {type(self.function).__name__} takes "
                             f"{self.function.n_arguments} coordinate(s), got {len(self.independents)}")
