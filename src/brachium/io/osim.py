"""Read OpenSim 4 model files (``.osim``, document version 40000 and later) into :class:`Model`.

Supported: bodies, ``CustomJoint``/``PinJoint``/``WeldJoint`` with their offset frames,
coordinates, ``LinearFunction``/``Constant``/spline transform functions, coordinate couplers,
``Thelen2003Muscle``, ``Millard2012EquilibriumMuscle`` (with its four curve objects),
``Schutte1993Muscle_Deprecated`` (with its curve functions) and ``Thelen2003Muscle_Deprecated``
(OpenSim 3.x's name for OpenSim 2.x's Thelen muscle: ``Vmax``, ``Vmax0``, ``damping``), ``PathPoint``,
``ConditionalPathPoint``, ``MovingPathPoint``, ``PathWrap`` over cylinders, ellipsoids, spheres
and tori, markers and gravity. Properties a file leaves out take OpenSim 4.6's defaults.
Anything else is skipped with a warning that names it; an element that a kept component depends
on (an unknown joint type or transform function) is an error.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

from ..errors import ModelError, OsimError
from ..functions import (
    Constant,
    LinearFunction,
    MultiplierFunction,
    NaturalCubicSpline,
    PiecewiseLinearFunction,
    SimmSpline,
)
from ..model import (
    GROUND,
    ActiveForceLengthCurve,
    Body,
    ConditionalPathPoint,
    Coordinate,
    CoordinateCoupler,
    CoordinateLimitForce,
    FiberForceLengthCurve,
    ForceVelocityCurve,
    FunctionBasedPath,
    GeometryPath,
    Joint,
    Ligament,
    Marker,
    Millard2012Curves,
    Model,
    MovingPathPoint,
    Muscle,
    OffsetFrame,
    PathPoint,
    PathWrap,
    Schutte1993Curves,
    TendonForceLengthCurve,
    Thelen2003Curves,
    Thelen2003DeprecatedCurves,
    TransformAxis,
    WrapCylinder,
    WrapEllipsoid,
    WrapSphere,
    WrapTorus,
)
from ..muscle import millard2012
from .xmltree import Node, parse

MIN_VERSION = 40000
LIGAMENT_CURVE = SimmSpline(
    (-5.0, 0.998, 0.999, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.601, 1.602, 5.0),
    (0.0, 0.0, 0.0, 0.0, 0.035, 0.12, 0.26, 0.55, 1.17, 2.0, 2.0, 2.0, 2.0))
"""OpenSim 4.6's default ``Ligament`` force-length curve (normalised length -> force / pcsa)."""
SUPPORTED_JOINTS = ("CustomJoint", "PinJoint", "WeldJoint")
MUSCLES = ("Thelen2003Muscle", "Millard2012EquilibriumMuscle", "Schutte1993Muscle_Deprecated",
           "Thelen2003Muscle_Deprecated")
DEPRECATED = ("Schutte1993Muscle_Deprecated", "Thelen2003Muscle_Deprecated")
"""OpenSim 3.x muscles: pennation up to 90°; Thelen's without an activation floor."""
MILLARD_CURVES = {"active_force_length_curve": ActiveForceLengthCurve,
                  "force_velocity_curve": ForceVelocityCurve,
                  "fiber_force_length_curve": FiberForceLengthCurve,
                  "tendon_force_length_curve": TendonForceLengthCurve}
SCHUTTE_CURVES = ("active_force_length_curve", "passive_force_length_curve",
                  "tendon_force_length_curve")
SPLINES = {"SimmSpline": SimmSpline, "NaturalCubicSpline": NaturalCubicSpline,
           "PiecewiseLinearFunction": PiecewiseLinearFunction}


class OsimWarning(UserWarning):
    """An element of an ``.osim`` file was skipped."""


def read_osim(path: str | Path) -> Model:
    """Read an OpenSim 4 model file; errors name the file, line and element."""
    path = Path(path)
    if not path.is_file():
        raise OsimError(f"{path}: no such model file")
    reader = _Reader(path)
    try:
        return reader.model(parse(path))
    except ModelError as err:
        raise OsimError(f"{path}: {err}") from None


class _Reader:
    def __init__(self, path: Path):
        self.path = path

    # -- helpers -------------------------------------------------------------------------------
    def fail(self, node: Node, message: str) -> OsimError:
        return OsimError(f"{self.path}:{node.line}: <{node.tag} name=\"{node.name}\">: {message}")

    def warn(self, node: Node, message: str) -> None:
        warnings.warn(f"{self.path}:{node.line}: <{node.tag} name=\"{node.name}\">: {message}",
                      OsimWarning, stacklevel=4)

    def numbers(self, node: Node, tag: str, count: int | None, default=None) -> tuple[float, ...]:
        text = node.child_text(tag)
        if text is None:
            if default is None:
                raise self.fail(node, f"missing <{tag}>")
            return tuple(default)
        try:
            values = tuple(float(v) for v in text.split())
        except ValueError:
            raise self.fail(node, f"<{tag}> must hold numbers, got '{text}'") from None
        if count is not None and len(values) != count:
            raise self.fail(node, f"<{tag}> must hold {count} numbers, got {len(values)}")
        if not all(math.isfinite(v) for v in values):
            raise self.fail(node, f"<{tag}> holds a non-finite number: '{text}'")
        return values

    def number(self, node: Node, tag: str, default: float | None = None) -> float:
        return self.numbers(node, tag, 1, None if default is None else (default,))[0]

    def flag(self, node: Node, tag: str, default: bool) -> bool:
        text = node.child_text(tag)
        if text is None or not text.strip():
            return default
        value = text.strip().lower()
        if value not in ("true", "false", "1", "0"):
            raise self.fail(node, f"<{tag}> must be true or false, got '{text.strip()}'")
        return value in ("true", "1")

    def enabled(self, node: Node, switch: str = "appliesForce") -> bool:
        """Whether a force (``appliesForce``) or constraint (``isEnforced``) is on; OpenSim
        3.x's ``isDisabled`` switches either off too."""
        return self.flag(node, switch, True) and not self.flag(node, "isDisabled", False)

    @staticmethod
    def objects(node: Node | None, set_tag: str) -> list[Node]:
        owner = node.find(set_tag) if node is not None else None
        found = owner.find("objects") if owner is not None else None
        return found.children if found is not None else []

    @staticmethod
    def body_name(socket: str) -> str:
        """'/bodyset/r_humerus' -> 'r_humerus'; '/ground' or 'ground' -> 'ground'."""
        return socket.strip().rstrip("/").split("/")[-1]

    # -- model ---------------------------------------------------------------------------------
    def model(self, root: Node) -> Model:
        version = int(root.attrib.get("Version", "0") or 0)
        if root.tag != "OpenSimDocument" or version < MIN_VERSION:
            raise OsimError(f"{self.path}:{root.line}: not an OpenSim 4 model (document version "
                            f"{version}); open and re-save it in OpenSim 4 first")
        node = root.find("Model")
        if node is None:
            raise OsimError(f"{self.path}: no <Model> element")
        bodies, wraps = [], []
        for body in self.objects(node, "BodySet"):
            bodies.append(self.body(body))
            wraps += self.wrap_objects(body, body.name)
        ground = node.find("Ground")
        if ground is not None:
            wraps += self.wrap_objects(ground, GROUND)
        wrap_names = {w.name for w in wraps}
        couplers = []
        for constraint in self.objects(node, "ConstraintSet"):
            if not self.enabled(constraint, "isEnforced"):
                continue                        # OpenSim ignores a constraint it does not enforce
            if constraint.tag == "CoordinateCouplerConstraint":
                couplers.append(self.coupler(constraint))
            else:
                self.warn(constraint, f"{constraint.tag} is not supported yet; skipped")
        joints = tuple(self.joint(j) for j in self.objects(node, "JointSet"))
        motion = {c.name: _opensim_motion_type(j, c) for j in joints for c in j.coordinates}
        forces = [self.force(f, wrap_names, motion) for f in self.objects(node, "ForceSet")]
        return Model(
            name=node.name,
            bodies=tuple(bodies),
            joints=joints,
            muscles=tuple(f for f in forces if isinstance(f, Muscle)),
            limit_forces=tuple(f for f in forces if isinstance(f, CoordinateLimitForce)),
            ligaments=tuple(f for f in forces if isinstance(f, Ligament)),
            disabled_forces=tuple(f for f in forces if isinstance(f, str)),
            wrap_objects=tuple(wraps),
            markers=tuple(self.marker(m) for m in self.objects(node, "MarkerSet")),
            couplers=tuple(couplers),
            gravity=self.numbers(node, "gravity", 3, (0.0, -9.80665, 0.0)),
            source=str(self.path),
        )

    def body(self, node: Node) -> Body:
        return Body(node.name, self.number(node, "mass", 0.0),
                    self.numbers(node, "mass_center", 3, (0, 0, 0)),
                    self.numbers(node, "inertia", 6, (0,) * 6))

    def coupler(self, node: Node) -> CoordinateCoupler:
        holder = node.find("coupled_coordinates_function")
        if holder is None:
            raise self.fail(node, "missing <coupled_coordinates_function>")
        independents = tuple((node.child_text("independent_coordinate_names", "") or "").split())
        try:
            return CoordinateCoupler(node.name, node.child_text("dependent_coordinate_name", ""),
                                     independents, self.function(holder, skip=()),
                                     self.number(node, "scale_factor", 1.0))
        except ModelError as err:
            raise self.fail(node, str(err)) from None

    def marker(self, node: Node) -> Marker:
        return Marker(node.name, self.body_name(node.child_text("socket_parent_frame", "")),
                      self.numbers(node, "location", 3))

    # -- wrap objects --------------------------------------------------------------------------
    def wrap_objects(self, body: Node, body_name: str) -> list:
        found = []
        for node in self.objects(body, "WrapObjectSet"):
            common = dict(name=node.name, body=body_name,
                          translation=self.numbers(node, "translation", 3, (0, 0, 0)),
                          xyz_body_rotation=self.numbers(node, "xyz_body_rotation", 3, (0, 0, 0)),
                          quadrant=(node.child_text("quadrant", "all") or "all").lower(),
                          active=self.flag(node, "active", True))
            if node.tag == "WrapCylinder":
                found.append(WrapCylinder(**common, radius=self.number(node, "radius"),
                                          length=self.number(node, "length", 1.0)))
            elif node.tag == "WrapEllipsoid":
                found.append(WrapEllipsoid(**common, dimensions=self.numbers(node, "dimensions", 3)))
            elif node.tag == "WrapSphere":
                found.append(WrapSphere(**common, radius=self.number(node, "radius")))
            elif node.tag == "WrapTorus":
                found.append(WrapTorus(**common, inner_radius=self.number(node, "inner_radius"),
                                       outer_radius=self.number(node, "outer_radius")))
            else:
                self.warn(node, f"{node.tag} is not supported yet; paths wrapping over it ignore it")
        return found

    # -- joints --------------------------------------------------------------------------------
    def joint(self, node: Node) -> Joint:
        if node.tag not in SUPPORTED_JOINTS:
            raise self.fail(node, f"joint type {node.tag} is not supported (supported: "
                                  f"{', '.join(SUPPORTED_JOINTS)})")
        frames = {f.name: f for f in self.objects_plain(node, "frames")}
        parent = self.frame(node, "socket_parent_frame", frames)
        child = self.frame(node, "socket_child_frame", frames)
        coordinate_nodes = self.objects_plain(node, "coordinates")
        axes = self.transform_axes(node, [c.name for c in coordinate_nodes])
        translational = {n for a in axes if a.kind == "translation" for n in a.coordinates}
        coordinates = tuple(self.coordinate(c, c.name in translational) for c in coordinate_nodes)
        return Joint(node.name, parent, child, coordinates, axes, kind=node.tag)

    @staticmethod
    def objects_plain(node: Node, tag: str) -> list[Node]:
        owner = node.find(tag)
        return owner.children if owner is not None else []

    def frame(self, joint: Node, socket: str, frames: dict[str, Node]) -> OffsetFrame:
        target = joint.child_text(socket)
        if not target:
            raise self.fail(joint, f"missing <{socket}>")
        name = self.body_name(target)
        if name not in frames:
            return OffsetFrame(name)
        frame = frames[name]
        return OffsetFrame(self.body_name(frame.child_text("socket_parent", "")),
                           self.numbers(frame, "translation", 3, (0, 0, 0)),
                           self.numbers(frame, "orientation", 3, (0, 0, 0)))

    def coordinate(self, node: Node, translational: bool) -> Coordinate:
        kind = "translational" if translational else "rotational"
        return Coordinate(node.name, kind, self.number(node, "default_value", 0.0),
                          self.numbers(node, "range", 2, (-math.pi, math.pi)),
                          self.flag(node, "locked", False), self.flag(node, "clamped", False))

    def transform_axes(self, joint: Node, coordinates: list[str]) -> tuple[TransformAxis, ...]:
        if joint.tag == "WeldJoint":
            return ()
        if joint.tag == "PinJoint":
            return (TransformAxis("rotation", (0.0, 0.0, 1.0), (coordinates[0],), LinearFunction()),)
        spatial = joint.find("SpatialTransform")
        if spatial is None:
            raise self.fail(joint, "CustomJoint without <SpatialTransform>")
        return tuple(self.transform_axis(a) for a in spatial.findall("TransformAxis"))

    def transform_axis(self, node: Node) -> TransformAxis:
        kind = "rotation" if node.name.startswith("rotation") else "translation"
        names = tuple((node.child_text("coordinates", "") or "").split())
        function = self.function(node)
        if isinstance(function, Constant):
            names = ()
        return TransformAxis(kind, self.numbers(node, "axis", 3), names, function)

    def function(self, owner: Node, skip=("coordinates", "axis")):
        """The Function element inside ``owner`` (its first child not named in ``skip``)."""
        node = next((c for c in owner.children if c.tag not in skip), None)
        if node is None:
            return Constant(0.0)
        try:
            return self.parse_function(node)
        except ModelError as err:
            raise self.fail(node, str(err)) from None

    def parse_function(self, node: Node):
        if node.tag == "LinearFunction":
            slope, intercept = self.numbers(node, "coefficients", 2)
            return LinearFunction(slope, intercept)
        if node.tag == "Constant":
            return Constant(self.number(node, "value"))
        if node.tag in SPLINES:
            return SPLINES[node.tag](self.numbers(node, "x", None), self.numbers(node, "y", None))
        if node.tag == "MultiplierFunction":
            inner = node.find("function")
            if inner is None or not inner.children:
                raise self.fail(node, "MultiplierFunction without <function>")
            return MultiplierFunction(self.parse_function(inner.children[0]),
                                      self.number(node, "scale", 1.0))
        raise self.fail(node, f"function type {node.tag} is not supported (supported: "
                              f"LinearFunction, Constant, {', '.join(SPLINES)}, MultiplierFunction)")

    # -- muscles -------------------------------------------------------------------------------
    def force(self, node: Node, wrap_names: set[str], motion: dict[str, str]):
        """A muscle, ligament or coordinate limit force; its name alone where the file
        disables it (``appliesForce`` false: it applies no force, as in OpenSim); None (with a
        warning) for other force types."""
        if not self.enabled(node):
            return node.name
        if node.tag == "CoordinateLimitForce":
            return self.limit_force(node, motion)
        if node.tag == "Ligament":
            return self.ligament(node, wrap_names)
        if node.tag not in MUSCLES:
            self.warn(node, f"force type {node.tag} is not supported yet; skipped")
            return None
        path = self.geometry_path(node, wrap_names)
        if path is None:
            return None
        get = lambda tag, default=None: self.number(node, tag, default)  # noqa: E731
        try:
            curves = self.curves(node)
            max_pennation = (math.pi / 2 if node.tag in DEPRECATED
                             else get("maximum_pennation_angle", math.acos(0.1)))
            legacy = isinstance(curves, Thelen2003DeprecatedCurves)
            muscle = Muscle(
                name=node.name, path=path,
                max_isometric_force=get("max_isometric_force"),
                optimal_fiber_length=get("optimal_fiber_length"),
                tendon_slack_length=get("tendon_slack_length"),
                pennation_angle_at_optimal=get("pennation_angle_at_optimal", 0.0),
                max_contraction_velocity=(curves.Vmax if legacy
                                          else get("max_contraction_velocity", 10.0)),
                activation_time_constant=get("activation_time_constant", 0.01),
                deactivation_time_constant=get("deactivation_time_constant", 0.04),
                minimum_activation=0.0 if legacy else get("minimum_activation", 0.01),
                maximum_pennation_angle=max_pennation,
                ignore_tendon_compliance=self.flag(node, "ignore_tendon_compliance", False),
                default_activation=get("default_activation", 0.05),
                curves=curves,
            )
            if isinstance(curves, Millard2012Curves):   # as OpenSim adjusts and builds them
                millard2012.build(curves, muscle.ignore_tendon_compliance)
            return muscle
        except ModelError as err:
            raise self.fail(node, str(err)) from None

    def ligament(self, node: Node, wrap_names: set[str]) -> Ligament | None:
        """A ligament; OpenSim's default force-length curve where the file has none."""
        path = self.geometry_path(node, wrap_names)
        if path is None:
            return None
        curve = self.named_function(node, "force_length_curve") or LIGAMENT_CURVE
        try:
            return Ligament(node.name, path, self.number(node, "resting_length", 0.0),
                            self.number(node, "pcsa_force", 0.0), curve)
        except ModelError as err:
            raise self.fail(node, str(err)) from None

    def limit_force(self, node: Node, motion: dict[str, str]) -> CoordinateLimitForce | None:
        """OpenSim's degrees (rotational coordinates) to SI; None if it applies no force. As in
        OpenSim, a coordinate that is neither purely rotational nor translational (a spline
        or scaled transform axis: 'coupled') takes the values as given, unconverted."""
        coordinate = (node.child_text("coordinate", "") or "").strip()
        if coordinate not in motion:
            raise self.fail(node, f"coordinate limit force names unknown coordinate "
                                  f"'{coordinate}'")
        w = math.radians(1.0) if motion[coordinate] == "rotational" else 1.0
        get = lambda tag, default=None: self.number(node, tag, default)  # noqa: E731
        try:
            return CoordinateLimitForce(
                name=node.name, coordinate=coordinate,
                upper_stiffness=get("upper_stiffness", 1.0) / w,
                upper_limit=get("upper_limit", 0.0) * w,
                lower_stiffness=get("lower_stiffness", 1.0) / w,
                lower_limit=get("lower_limit", 0.0) * w,
                damping=get("damping", 0.001) / w, transition=get("transition", 0.1) * w)
        except ModelError as err:
            raise self.fail(node, str(err)) from None

    def curves(self, node: Node):
        """The curve parameters of a muscle element, OpenSim's defaults where absent."""
        if node.tag == "Thelen2003Muscle":
            return self.properties(node, Thelen2003Curves)
        if node.tag == "Thelen2003Muscle_Deprecated":
            return self.properties(node, Thelen2003DeprecatedCurves)
        if node.tag == "Millard2012EquilibriumMuscle":
            objects = {}
            for key, cls in MILLARD_CURVES.items():
                child = node.find(cls.__name__)
                try:
                    objects[key] = cls() if child is None else self.properties(child, cls)
                except ModelError as err:      # name the muscle, at the curve's line
                    line = (child or node).line
                    raise OsimError(f"{self.path}:{line}: <{node.tag} name=\"{node.name}\">: "
                                    f"{err}") from None
            return Millard2012Curves(**objects, fiber_damping=self.number(node, "fiber_damping", 0.1),
                                     default_fiber_length=self.number(node, "default_fiber_length",
                                                                      0.1))
        functions = {key: f for key in SCHUTTE_CURVES
                     if (f := self.named_function(node, key)) is not None}
        scalars = {key: self.number(node, key, getattr(Schutte1993Curves, key))
                   for key in ("time_scale", "activation1", "activation2", "damping")}
        return Schutte1993Curves(**functions, **scalars)

    def properties(self, node: Node, cls):
        """A curve dataclass from the element's children named like its fields; a field whose
        default is None stays None when the element lacks it (OpenSim's optional properties)."""
        values = {}
        for key, spec in cls.__dataclass_fields__.items():
            default = spec.default
            if default is None:
                values[key] = None if node.find(key) is None else self.number(node, key)
            else:
                values[key] = self.number(node, key, default)
        return cls(**values)

    def named_function(self, owner: Node, name: str):
        """A function-valued property: ``<SimmSpline name="name">`` (OpenSim 4) or a ``<name>``
        element holding the function; None when absent."""
        node = next((c for c in owner.children if c.name == name and c.tag != name), None)
        holder = owner.find(name)
        if node is None and holder is not None and holder.children:
            node = holder.children[0]
        if node is None:
            return None
        try:
            return self.parse_function(node)
        except ModelError as err:
            raise self.fail(node, str(err)) from None

    def geometry_path(self, muscle: Node, wrap_names: set[str]
                      ) -> GeometryPath | FunctionBasedPath | None:
        node = muscle.find("GeometryPath")
        if node is None and muscle.find("FunctionBasedPath") is not None:
            return self.function_path(muscle.find("FunctionBasedPath"))
        if node is None:
            raise self.fail(muscle, "missing <GeometryPath>")
        points = []
        for point in self.objects(node, "PathPointSet"):
            if point.tag not in ("PathPoint", "ConditionalPathPoint", "MovingPathPoint"):
                self.warn(muscle, f"path point '{point.name}' is a {point.tag}, not supported yet; "
                                  "muscle skipped")
                return None
            points.append(self.path_point(point))
        wraps = []
        for wrap in self.objects(node, "PathWrapSet"):
            target = wrap.child_text("wrap_object", "")
            if target not in wrap_names:
                self.warn(wrap, f"wrap object '{target}' is unknown or unsupported; wrap ignored")
                continue
            first, last = (int(v) for v in self.numbers(wrap, "range", 2, (-1, -1)))
            wraps.append(PathWrap(target, (wrap.child_text("method", "hybrid") or "hybrid").lower(),
                                  (first, last)))
        try:
            return GeometryPath(tuple(points), tuple(wraps))
        except ModelError as err:
            raise self.fail(muscle, str(err)) from None

    def function_path(self, node: Node) -> FunctionBasedPath:
        """A FunctionBasedPath whose length is a MultivariatePolynomialFunction of its
        coordinates (the kind OpenSim's PolynomialPathFitter writes)."""
        holder = node.find("length_function")
        function = holder.children[0] if holder is not None and holder.children else None
        if function is None or function.tag != "MultivariatePolynomialFunction":
            kind = "none" if function is None else function.tag
            raise self.fail(node, f"a FunctionBasedPath's length_function must be a "
                                  f"MultivariatePolynomialFunction, got {kind}")
        coordinates = tuple(c.rsplit("/", 1)[-1]
                            for c in (node.child_text("coordinate_paths", "") or "").split())
        order = self.number(function, "order")
        dimension = self.number(function, "dimension")
        if dimension != len(coordinates) or order != int(order):
            raise self.fail(function, f"dimension {dimension:g} and order {order:g} must be "
                                      f"integers, the dimension that of the {len(coordinates)} "
                                      "coordinate_paths")
        try:
            return FunctionBasedPath(coordinates, int(order),
                                     self.numbers(function, "coefficients", None))
        except ModelError as err:
            raise self.fail(function, str(err)) from None

    def path_point(self, node: Node) -> PathPoint:
        body = self.body_name(node.child_text("socket_parent_frame", "") or "")
        if node.tag == "MovingPathPoint":
            return self.moving_point(node, body)
        location = self.numbers(node, "location", 3)
        if node.tag == "PathPoint":
            return PathPoint(node.name, body, location)
        coordinate = self.body_name(node.child_text("socket_coordinate", "") or "")
        return ConditionalPathPoint(node.name, body, location, coordinate,
                                    self.numbers(node, "range", 2))

    def moving_point(self, node: Node, body: str) -> MovingPathPoint:
        """x/y/z_location functions of the coordinates named by socket_x/y/z_coordinate."""
        entries = []
        for axis in "xyz":
            holder = node.find(f"{axis}_location")
            if holder is None or not holder.children:
                entries.append(None)
                continue
            coordinate = self.body_name(node.child_text(f"socket_{axis}_coordinate", "") or "")
            entries.append((coordinate, self.function(holder, skip=())))
        location = self.numbers(node, "location", 3, (0.0, 0.0, 0.0))
        return MovingPathPoint(node.name, body, location, tuple(entries))


def _opensim_motion_type(joint: Joint, coordinate: Coordinate) -> str:
    """OpenSim's motion type of a coordinate: in a CustomJoint, 'rotational' or 'translational'
    from the last axis that is exactly +-1 times it, else 'coupled'."""
    if joint.kind != "CustomJoint":
        return coordinate.motion_type
    kind = "coupled"
    for axis in joint.transform_axes:
        if coordinate.name in axis.coordinates:
            f = axis.function
            if isinstance(f, LinearFunction) and abs(f.slope) == 1.0:
                kind = "rotational" if axis.kind == "rotation" else "translational"
    return kind
