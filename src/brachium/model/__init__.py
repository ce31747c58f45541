"""The model as frozen data: skeleton, paths, wrap objects, muscles."""

from .force import CoordinateLimitForce, Ligament
from .model import Model
from .muscle import (
    ActiveForceLengthCurve,
    DeGrooteFregly2016Curves,
    FiberForceLengthCurve,
    ForceVelocityCurve,
    Millard2012Curves,
    Muscle,
    Schutte1993Curves,
    TendonForceLengthCurve,
    Thelen2003Curves,
    Thelen2003DeprecatedCurves,
    UnsupportedCurves,
)
from .path import (
    ConditionalPathPoint,
    FunctionBasedPath,
    GeometryPath,
    MovingPathPoint,
    PathPoint,
    PathWrap,
)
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
    "GROUND", "ActiveForceLengthCurve", "Body", "ConditionalPathPoint", "Coordinate",
    "CoordinateLimitForce", "Ligament",
    "CoordinateCoupler", "DeGrooteFregly2016Curves", "FiberForceLengthCurve", "ForceVelocityCurve",
    "FunctionBasedPath",
    "Millard2012Curves", "MovingPathPoint", "Schutte1993Curves", "TendonForceLengthCurve",
    "GeometryPath", "Joint", "Marker", "Model", "Muscle", "OffsetFrame", "PathPoint", "PathWrap",
    "Thelen2003Curves", "Thelen2003DeprecatedCurves", "TransformAxis", "UnsupportedCurves",
    "WrapCylinder", "WrapEllipsoid", "WrapObject", "WrapSphere", "WrapTorus",
]
