"""The model as frozen data: skeleton, paths, wrap objects, muscles."""

from .model import Model
from .muscle import DeGrooteFregly2016Curves, Muscle, Thelen2003Curves, UnsupportedCurves
from .path import ConditionalPathPoint, GeometryPath, MovingPathPoint, PathPoint, PathWrap
from .skeleton import (
    GROUND,
    Body,
    Coordinate,
    CoordinateCoupler,
    Joint,
    Marker,
    OffsetFrame,
    TransformAxis,
)
from .wrap import WrapCylinder, WrapEllipsoid, WrapObject, WrapSphere, WrapTorus

__all__ = [
    "GROUND", "Body", "ConditionalPathPoint", "Coordinate", "CoordinateCoupler",
    "DeGrooteFregly2016Curves", "MovingPathPoint",
    "GeometryPath", "Joint", "Marker", "Model", "Muscle", "OffsetFrame", "PathPoint", "PathWrap",
    "Thelen2003Curves", "TransformAxis", "UnsupportedCurves", "WrapCylinder", "WrapEllipsoid",
    "WrapObject", "WrapSphere", "WrapTorus",
]
