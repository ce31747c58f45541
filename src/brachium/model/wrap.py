"""Wrap surfaces fixed to bodies (OpenSim ``WrapCylinder``, ``WrapEllipsoid``)."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import ModelError
from .skeleton import Vec3

QUADRANTS = ("all", "x", "+x", "-x", "y", "+y", "-y", "z", "+z", "-z")


@dataclass(frozen=True)
class WrapObject:
    """Common fields: the body it is fixed to, its pose in that body (translation in m, body-fixed
    X-Y-Z rotation in rad), the quadrant to which wrapping is restricted, and whether it is active."""

    name: str
    body: str
    translation: Vec3 = (0.0, 0.0, 0.0)
    xyz_body_rotation: Vec3 = (0.0, 0.0, 0.0)
    quadrant: str = "all"
    active: bool = True

    def __post_init__(self):
        if self.quadrant not in QUADRANTS:
            raise ModelError(
                f"wrap object '{self.name}': quadrant must be one of {QUADRANTS}, got '{self.quadrant}'"
            )


@dataclass(frozen=True)
class WrapCylinder(WrapObject):
    """A cylinder along the wrap frame's z axis: radius and length (m)."""

    radius: float = 0.0
    length: float = 1.0

    def __post_init__(self):
        super().__post_init__()
        if self.radius <= 0 or self.length <= 0:
            raise ModelError(
                f"wrap cylinder '{self.name}': radius and length must be > 0 m, "
                f"got radius {self.radius}, length {self.length}"
            )


@dataclass(frozen=True)
class WrapEllipsoid(WrapObject):
    """An ellipsoid with semi-axes ``dimensions`` (m) along the wrap frame's x, y, z."""

    dimensions: Vec3 = (0.0, 0.0, 0.0)

    def __post_init__(self):
        super().__post_init__()
        if min(self.dimensions) <= 0:
            raise ModelError(
                f"wrap ellipsoid '{self.name}': dimensions must be > 0 m, got {self.dimensions}"
            )


@dataclass(frozen=True)
class WrapSphere(WrapObject):
    """A sphere of ``radius`` (m) centred on the wrap frame's origin."""

    radius: float = 0.0

    def __post_init__(self):
        super().__post_init__()
        if self.radius <= 0:
            raise ModelError(f"wrap sphere '{self.name}': radius must be > 0 m, got {self.radius}")


@dataclass(frozen=True)
class WrapTorus(WrapObject):
    """A torus about the wrap frame's z axis: tube (inner) and centre-line (outer) radii (m)."""

    inner_radius: float = 0.0
    outer_radius: float = 0.0

    def __post_init__(self):
        super().__post_init__()
        if not 0 < self.inner_radius < self.outer_radius:
            raise ModelError(f"wrap torus '{self.name}': need 0 < inner_radius < outer_radius, "
                             f"got {self.inner_radius}, {self.outer_radius}")
