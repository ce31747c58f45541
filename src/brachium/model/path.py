"""Muscle paths as data: path points, conditional path points, and wrap assignments; or a
path given as a function of coordinates."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ModelError
from .skeleton import Vec3


@dataclass(frozen=True)
class PathPoint:
    """A point fixed in a body's frame (m)."""

    name: str
    body: str
    location: Vec3


@dataclass(frozen=True)
class ConditionalPathPoint(PathPoint):
    """A path point that is part of the path only while ``coordinate`` lies within ``range``
    (rad or m, inclusive), as OpenSim's ``ConditionalPathPoint``."""

    coordinate: str = ""
    range: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self):
        if not self.coordinate:
            raise ModelError(f"conditional path point '{self.name}': needs a coordinate")


@dataclass(frozen=True)
class MovingPathPoint(PathPoint):
    """A path point whose x, y, z in the body frame (m) are functions of coordinates, as
    OpenSim's ``MovingPathPoint``: ``functions`` holds (coordinate, function) per axis, or None
    to keep that component of ``location``."""

    functions: tuple = (None, None, None)

    def __post_init__(self):
        if len(self.functions) != 3:
            raise ModelError(f"moving path point '{self.name}': needs x, y and z entries")

    @property
    def coordinates(self) -> list[str]:
        return [entry[0] for entry in self.functions if entry is not None]


@dataclass(frozen=True)
class PathWrap:
    """Assigns a wrap object to a path. ``range`` is the 1-based first and last path point the wrap
    may act between; -1 means the path's first (or last) point. ``method`` is used by ellipsoids
    (``hybrid``, ``midpoint`` or ``axial``)."""

    wrap_object: str
    method: str = "hybrid"
    range: tuple[int, int] = (-1, -1)

    def __post_init__(self):
        if self.method not in ("hybrid", "midpoint", "axial"):
            raise ModelError(
                f"path wrap over '{self.wrap_object}': method must be hybrid, midpoint or axial, "
                f"got '{self.method}'"
            )


@dataclass(frozen=True)
class GeometryPath:
    """An ordered list of path points (origin first, insertion last) and the wraps over it."""

    points: tuple[PathPoint, ...]
    wraps: tuple[PathWrap, ...] = ()

    def __post_init__(self):
        if len(self.points) < 2:
            raise ModelError(f"a path needs at least 2 points, got {len(self.points)}")
        for end in (self.points[0], self.points[-1]):
            if isinstance(end, ConditionalPathPoint):
                raise ModelError(
                    f"path point '{end.name}': the first and last points must not be conditional"
                )


@dataclass(frozen=True)
class FunctionBasedPath:
    """A path given as a function of coordinates (OpenSim's ``FunctionBasedPath`` with a
    ``MultivariatePolynomialFunction``): its length (m) is the polynomial of order ``order`` in
    ``coordinates`` (model names, rad or m) with ``coefficients`` in OpenSim's term order
    (:mod:`brachium.path.function_path`). It has no points and no wraps. ``ranges``: the
    (min, max) of each coordinate it was fitted over, where known (OpenSim's files do not say):
    the path checks flag postures outside them."""

    coordinates: tuple[str, ...]
    order: int
    coefficients: tuple[float, ...]
    ranges: tuple[tuple[float, float], ...] | None = None

    def __post_init__(self):
        if not self.coordinates:
            raise ModelError("a FunctionBasedPath needs at least one coordinate")
        if self.order < 0:
            raise ModelError(f"a polynomial's order must be >= 0, got {self.order}")
        terms = math.comb(len(self.coordinates) + self.order, self.order)
        if len(self.coefficients) != terms:
            raise ModelError(f"a polynomial of order {self.order} in {len(self.coordinates)} "
                             f"coordinates has {terms} coefficients, got "
                             f"{len(self.coefficients)}")
        if self.ranges is not None and (len(self.ranges) != len(self.coordinates) or any(
                not lo <= hi for lo, hi in self.ranges)):
            raise ModelError(f"a FunctionBasedPath's ranges need one (min, max) per coordinate "
                             f"{self.coordinates}, got {self.ranges}")

    @property
    def wraps(self) -> tuple:
        """None: a function-based path wraps over nothing."""
        return ()
