"""The whole model as frozen data, validated at construction."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from ..errors import ModelError
from .force import CoordinateLimitForce, Ligament
from .hashing import cached_hash, state_without_hash
from .muscle import Muscle
from .path import ConditionalPathPoint, FunctionBasedPath, GeometryPath, MovingPathPoint
from .skeleton import GROUND, Body, Coordinate, CoordinateCoupler, Joint, Marker
from .wrap import WrapObject


@dataclass(frozen=True)
class Model:
    """Bodies, joints (owning their coordinates), wrap objects, muscles, markers, coordinate
    couplers, coordinate limit forces and ligaments; the forces the file disables are left out
    and only named (``disabled_forces``).

    ``source`` names the file the model came from (for messages)."""

    name: str
    bodies: tuple[Body, ...]
    joints: tuple[Joint, ...]
    muscles: tuple[Muscle, ...] = ()
    wrap_objects: tuple[WrapObject, ...] = ()
    markers: tuple[Marker, ...] = ()
    couplers: tuple[CoordinateCoupler, ...] = ()
    limit_forces: tuple[CoordinateLimitForce, ...] = ()
    ligaments: tuple[Ligament, ...] = ()
    gravity: tuple[float, float, float] = (0.0, -9.80665, 0.0)
    disabled_forces: tuple[str, ...] = ()
    """Force elements the file switches off (``appliesForce`` false): named, never applied."""
    source: str = field(default="", compare=False)

    def __post_init__(self):
        where = f"model '{self.name}'" + (f" ({self.source})" if self.source else "")
        _check_unique(where, "body", [b.name for b in self.bodies] + [GROUND])
        _check_unique(where, "coordinate", [c.name for c in self.coordinates])
        _check_unique(where, "muscle", self.muscle_names)
        _check_unique(where, "wrap object", [w.name for w in self.wrap_objects])
        bodies = {b.name for b in self.bodies} | {GROUND}
        for joint in self.joints:
            for frame in (joint.parent, joint.child):
                if frame.body not in bodies:
                    raise ModelError(f"{where}: joint '{joint.name}' refers to unknown body "
                                     f"'{frame.body}'")
        coordinates = {c.name for c in self.coordinates}
        for force in self.limit_forces:
            if force.coordinate not in coordinates:
                raise ModelError(f"{where}: coordinate limit force '{force.name}' names unknown "
                                 f"coordinate '{force.coordinate}'")
        for wrap in self.wrap_objects:
            if wrap.body not in bodies:
                raise ModelError(f"{where}: wrap object '{wrap.name}' is on unknown body "
                                 f"'{wrap.body}'")
        for marker in self.markers:
            if marker.body not in bodies:
                raise ModelError(f"{where}: marker '{marker.name}' is on unknown body "
                                 f"'{marker.body}'")
        for muscle in self.muscles:
            self._check_path(where, muscle, bodies)
        for ligament in self.ligaments:
            self._check_path(where, ligament, bodies, "ligament")
        names = set(self.coordinate_names)
        for coupler in self.couplers:
            for name in (coupler.dependent, *coupler.independents):
                if name not in names:
                    raise ModelError(f"{where}: coupler '{coupler.name}' names unknown coordinate "
                                     f"'{name}'")

    __hash__ = cached_hash
    __getstate__ = state_without_hash

    def _check_path(self, where: str, muscle: Muscle | Ligament, bodies: set[str],
                    kind: str = "muscle") -> None:
        coordinates = set(self.coordinate_names)
        if isinstance(muscle.path, FunctionBasedPath):
            for name in muscle.path.coordinates:
                if name not in coordinates:
                    raise ModelError(f"{where}: {kind} '{muscle.name}': its FunctionBasedPath "
                                     f"depends on unknown coordinate '{name}'")
            return
        wraps = {w.name for w in self.wrap_objects}
        n = len(muscle.path.points)
        for point in muscle.path.points:
            if point.body not in bodies:
                raise ModelError(f"{where}: {kind} '{muscle.name}', path point '{point.name}' is on "
                                 f"unknown body '{point.body}' (known: {sorted(bodies)})")
            needed = [point.coordinate] if isinstance(point, ConditionalPathPoint) else (
                point.coordinates if isinstance(point, MovingPathPoint) else [])
            for name in needed:
                if name not in coordinates:
                    raise ModelError(f"{where}: {kind} '{muscle.name}', path point '{point.name}' "
                                     f"depends on unknown coordinate '{name}'")
        for wrap in muscle.path.wraps:
            if wrap.wrap_object not in wraps:
                raise ModelError(f"{where}: {kind} '{muscle.name}' wraps over unknown wrap object "
                                 f"'{wrap.wrap_object}'")
            for index in wrap.range:
                if index != -1 and not 1 <= index <= n:
                    raise ModelError(f"{where}: {kind} '{muscle.name}', wrap over "
                                     f"'{wrap.wrap_object}': range {wrap.range} must name points "
                                     f"1..{n} or -1")

    @property
    def coordinates(self) -> tuple[Coordinate, ...]:
        """Every joint's coordinates, in model order (the columns of q)."""
        return tuple(c for j in self.joints for c in j.coordinates)

    @property
    def coordinate_names(self) -> list[str]:
        """The coordinates' names, in model order."""
        return [c.name for c in self.coordinates]

    @property
    def independent_coordinate_names(self) -> list[str]:
        """Coordinates not set by a coupler (their values in q are used; dependent ones are
        computed, and moment arms about them are zero)."""
        dependent = {c.dependent for c in self.couplers}
        return [n for n in self.coordinate_names if n not in dependent]

    @property
    def muscle_names(self) -> list[str]:
        """The muscles' names, in model order (the columns of lengths and forces)."""
        return [m.name for m in self.muscles]

    def coordinate(self, name: str) -> Coordinate:
        """The coordinate ``name``; a ModelError naming the model where there is none."""
        return _lookup(self.coordinates, name, "coordinate", self.name)

    def muscle(self, name: str) -> Muscle:
        """The muscle ``name``; a ModelError where there is none or it is disabled."""
        if name in self.disabled_forces:
            raise ModelError(f"model '{self.name}': muscle '{name}' is disabled in the model "
                             "(appliesForce=false)")
        return _lookup(self.muscles, name, "muscle", self.name)

    def wrap_object(self, name: str) -> WrapObject:
        """The wrap object ``name``; a ModelError where there is none."""
        return _lookup(self.wrap_objects, name, "wrap object", self.name)

    def without_wraps(self, kind: type[WrapObject]) -> Model:
        """The model with every wrap over a ``kind`` wrap object (e.g. ``WrapEllipsoid``)
        taken out of the muscle paths, as OpenSim's ``set_active(False)`` on those objects."""
        def keep(wrap):
            return not isinstance(self.wrap_object(wrap.wrap_object), kind)
        def kept(path):
            if not isinstance(path, GeometryPath):         # a FunctionBasedPath has none
                return path
            return dataclasses.replace(path, wraps=tuple(filter(keep, path.wraps)))
        return dataclasses.replace(self, muscles=tuple(
            dataclasses.replace(m, path=kept(m.path)) for m in self.muscles))

    def with_locked(self, names) -> Model:
        """This model with the coordinates ``names`` locked at their default values."""
        names = set(names)
        unknown = names - set(self.coordinate_names)
        if unknown:
            raise ModelError(f"model '{self.name}': cannot lock unknown coordinate(s) "
                             f"{sorted(unknown)}")
        lock = lambda c: dataclasses.replace(c, locked=True) if c.name in names else c  # noqa: E731
        joints = tuple(dataclasses.replace(j, coordinates=tuple(lock(c) for c in j.coordinates))
                       for j in self.joints)
        return dataclasses.replace(self, joints=joints)

    def coordinate_index(self, name: str) -> int:
        """The column of coordinate ``name`` in q; a ModelError listing the names where there
        is none."""
        names = self.coordinate_names
        if name not in names:
            raise ModelError(f"model '{self.name}' has no coordinate '{name}'; it has {names}")
        return names.index(name)


def _lookup(items, name, what, model_name):
    for item in items:
        if item.name == name:
            return item
    raise ModelError(f"model '{model_name}' has no {what} '{name}'; it has "
                     f"{[i.name for i in items]}")


def _check_unique(where: str, what: str, names: list[str]) -> None:
    seen = set()
    for name in names:
        if name in seen:
            raise ModelError(f"{where}: {what} name '{name}' is used twice")
        seen.add(name)
