"""The .osim reader: a small model written here, and the errors it gives on bad files."""

import math
import warnings

import pytest

from brachium.errors import OsimError
from brachium.io import OsimWarning, read_osim
from brachium.model import (
    ActiveForceLengthCurve,
    ForceVelocityCurve,
    Millard2012Curves,
    Schutte1993Curves,
    TendonForceLengthCurve,
)

# the small model has deliberately unsupported elements; one test checks the warnings they give
pytestmark = pytest.mark.filterwarnings("ignore::brachium.io.OsimWarning")

MINIMAL = """<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="tiny">
    <gravity>0 -9.81 0</gravity>
    <BodySet name="bodyset"><objects>
      <Body name="arm">
        <mass>2</mass><mass_center>0 -0.1 0</mass_center><inertia>0.1 0.01 0.1 0 0 0</inertia>
        <WrapObjectSet name="wrapobjectset"><objects>
          <WrapCylinder name="cyl"><xyz_body_rotation>0 0 0</xyz_body_rotation>
            <translation>0 -0.2 0</translation><quadrant>-x</quadrant><radius>0.01</radius>
            <length>0.05</length></WrapCylinder>
          <WrapSphere name="ball"><radius>0.02</radius></WrapSphere>
        </objects></WrapObjectSet>
      </Body>
    </objects></BodySet>
    <JointSet name="jointset"><objects>
      <PinJoint name="shoulder">
        <socket_parent_frame>ground_offset</socket_parent_frame>
        <socket_child_frame>arm_offset</socket_child_frame>
        <coordinates><Coordinate name="elev"><default_value>0.1</default_value>
          <range>-1 2</range><locked>false</locked></Coordinate></coordinates>
        <frames>
          <PhysicalOffsetFrame name="ground_offset"><socket_parent>/ground</socket_parent>
            <translation>0 1 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
          <PhysicalOffsetFrame name="arm_offset"><socket_parent>/bodyset/arm</socket_parent>
            <translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
        </frames>
      </PinJoint>
    </objects></JointSet>
    <ForceSet name="forceset"><objects>
      <Thelen2003Muscle name="flexor">
        <GeometryPath name="geometrypath">
          <PathPointSet><objects>
            <PathPoint name="o"><socket_parent_frame>/ground</socket_parent_frame>
              <location>0.02 0.9 0</location></PathPoint>
            <ConditionalPathPoint name="c"><socket_parent_frame>/bodyset/arm</socket_parent_frame>
              <location>0.03 -0.1 0</location><socket_coordinate>/jointset/shoulder/elev</socket_coordinate>
              <range>0 1</range></ConditionalPathPoint>
            <PathPoint name="i"><socket_parent_frame>/bodyset/arm</socket_parent_frame>
              <location>0.01 -0.25 0</location></PathPoint>
          </objects></PathPointSet>
          <PathWrapSet><objects>
            <PathWrap name="w"><wrap_object>cyl</wrap_object><method>hybrid</method>
              <range>-1 -1</range></PathWrap>
          </objects></PathWrapSet>
        </GeometryPath>
        <max_isometric_force>500</max_isometric_force>
        <optimal_fiber_length>0.1</optimal_fiber_length>
        <tendon_slack_length>0.05</tendon_slack_length>
        <pennation_angle_at_optimal>0.1</pennation_angle_at_optimal>
        <FmaxTendonStrain>0.033</FmaxTendonStrain>
      </Thelen2003Muscle>
      <CoordinateActuator name="reserve"><coordinate>elev</coordinate></CoordinateActuator>
    </objects></ForceSet>
    <MarkerSet name="markerset"><objects>
      <Marker name="elbow"><socket_parent_frame>/bodyset/arm</socket_parent_frame>
        <location>0 -0.3 0</location></Marker>
    </objects></MarkerSet>
  </Model>
</OpenSimDocument>
"""


def _write(tmp_path, text, name="tiny.osim"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_reads_every_supported_element(tmp_path):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = read_osim(_write(tmp_path, MINIMAL))
    messages = " ".join(str(w.message) for w in caught if issubclass(w.category, OsimWarning))
    assert "CoordinateActuator" in messages and "WrapSphere" not in messages
    assert model_radius(tmp_path) == 0.02
    assert model.name == "tiny" and model.gravity == (0.0, -9.81, 0.0)
    assert model.coordinate_names == ["elev"]
    c = model.coordinate("elev")
    assert c.range == (-1.0, 2.0) and c.default_value == 0.1 and c.motion_type == "rotational"
    joint = model.joints[0]
    assert joint.parent.body == "ground" and joint.parent.translation == (0.0, 1.0, 0.0)
    assert joint.child.body == "arm"
    muscle = model.muscle("flexor")
    assert muscle.max_isometric_force == 500 and muscle.curves.FmaxTendonStrain == 0.033
    assert muscle.curves.KshapeActive == 0.45        # default when absent from the file
    assert muscle.maximum_pennation_angle == pytest.approx(math.acos(0.1))
    assert [p.name for p in muscle.path.points] == ["o", "c", "i"]
    assert muscle.path.points[1].coordinate == "elev" and muscle.path.points[1].range == (0, 1)
    assert muscle.path.wraps[0].wrap_object == "cyl"
    assert model.wrap_object("cyl").quadrant == "-x"
    assert model.markers[0].name == "elbow"


def model_radius(tmp_path):
    return read_osim(tmp_path / "tiny.osim").wrap_object("ball").radius


def test_truncated_file_names_the_line(tmp_path):
    path = _write(tmp_path, MINIMAL[: len(MINIMAL) // 2])
    with pytest.raises(OsimError, match=r"tiny\.osim:\d+: malformed XML"):
        read_osim(path)


def test_old_format_is_refused(tmp_path):
    path = _write(tmp_path, MINIMAL.replace('Version="40000"', 'Version="30000"'))
    with pytest.raises(OsimError, match="not an OpenSim 4 model"):
        read_osim(path)


def test_negative_optimal_fibre_length_names_file_line_and_muscle(tmp_path):
    text = MINIMAL.replace("<optimal_fiber_length>0.1<", "<optimal_fiber_length>-0.1<")
    with pytest.raises(OsimError, match=r"tiny\.osim:\d+: <Thelen2003Muscle name=\"flexor\">: "
                                        r"muscle 'flexor': optimal_fiber_length must be > 0"):
        read_osim(_write(tmp_path, text))


def test_path_point_on_unknown_body(tmp_path):
    text = MINIMAL.replace("<socket_parent_frame>/bodyset/arm</socket_parent_frame>\n"
                           "              <location>0.01", "<socket_parent_frame>/bodyset/ulna"
                           "</socket_parent_frame>\n              <location>0.01")
    with pytest.raises(OsimError, match=r"path point 'i' is on unknown body 'ulna'"):
        read_osim(_write(tmp_path, text))


def test_non_numeric_property(tmp_path):
    text = MINIMAL.replace("<max_isometric_force>500<", "<max_isometric_force>lots<")
    with pytest.raises(OsimError, match=r"<max_isometric_force> must hold numbers, got 'lots'"):
        read_osim(_write(tmp_path, text))


def test_missing_file():
    with pytest.raises(OsimError, match="no such model file"):
        read_osim("/nonexistent/model.osim")



SPLINE_JOINT = (
    '<SpatialTransform><TransformAxis name="rotation1"><coordinates>elev</coordinates>'
    '<axis>0 0 1</axis><SimmSpline name="function"><x>0 1 0.5</x><y>0 1 2</y></SimmSpline>'
    '</TransformAxis></SpatialTransform></CustomJoint>'
)
COUPLER = (
    '<ConstraintSet name="constraintset"><objects><CoordinateCouplerConstraint name="c">'
    '<coupled_coordinates_function><LinearFunction><coefficients>1 0</coefficients>'
    '</LinearFunction></coupled_coordinates_function>'
    '<independent_coordinate_names>shrug</independent_coordinate_names>'
    '<dependent_coordinate_name>elev</dependent_coordinate_name>'
    '</CoordinateCouplerConstraint></objects></ConstraintSet>'
)
MOVING = (
    '<MovingPathPoint name="m"><socket_parent_frame>/bodyset/arm</socket_parent_frame>'
    '<socket_x_coordinate>/jointset/shoulder/elev</socket_x_coordinate>'
    '<socket_y_coordinate>/jointset/shoulder/elev</socket_y_coordinate>'
    '<socket_z_coordinate>/jointset/shoulder/elev</socket_z_coordinate>'
    '<x_location><LinearFunction><coefficients>0.1 0.02</coefficients></LinearFunction>'
    '</x_location><y_location><Constant><value>-0.2</value></Constant></y_location>'
    '<z_location><Constant><value>0</value></Constant></z_location></MovingPathPoint>'
)


def test_spline_with_unsorted_knots_names_the_element(tmp_path):
    text = MINIMAL.replace('<PinJoint name="shoulder">', '<CustomJoint name="shoulder">')
    text = text.replace("</PinJoint>", SPLINE_JOINT)
    with pytest.raises(OsimError, match=r'<SimmSpline name="function">: SimmSpline: x values '
                                        "must increase strictly"):
        read_osim(_write(tmp_path, text))


def test_coupler_with_unknown_independent_coordinate(tmp_path):
    text = MINIMAL.replace("<ForceSet", COUPLER + "<ForceSet")
    with pytest.raises(OsimError, match="coupler 'c' names unknown coordinate 'shrug'"):
        read_osim(_write(tmp_path, text))


def test_moving_path_point_follows_its_coordinate(tmp_path):
    import numpy as np

    import brachium

    text = MINIMAL.replace('<ConditionalPathPoint name="c">', MOVING + '<ConditionalPathPoint name="c">')
    start, end = text.index("<PathWrapSet>"), text.index("</PathWrapSet>") + len("</PathWrapSet>")
    model = read_osim(_write(tmp_path, text[:start] + text[end:]))      # straight segments only
    point = model.muscle("flexor").path.points[1]
    assert type(point).__name__ == "MovingPathPoint" and point.coordinates == ["elev"] * 3
    # the straight path o -> m: m = (0.1 q + 0.02, -0.2, 0) on the arm, which rotates by q
    q = np.linspace(-0.9, -0.1, 5)[:, None]      # conditional point c inactive (range 0..1)
    origin = np.array([0.02, 0.9, 0.0])
    m = np.stack([np.cos(q[:, 0]) * (0.1 * q[:, 0] + 0.02) + 0.2 * np.sin(q[:, 0]),
                  1.0 + np.sin(q[:, 0]) * (0.1 * q[:, 0] + 0.02) - 0.2 * np.cos(q[:, 0]),
                  np.zeros(5)], axis=1)
    insertion = np.stack([0.01 * np.cos(q[:, 0]) + 0.25 * np.sin(q[:, 0]),
                          1.0 + 0.01 * np.sin(q[:, 0]) - 0.25 * np.cos(q[:, 0]), np.zeros(5)], axis=1)
    expected = np.linalg.norm(m - origin, axis=1) + np.linalg.norm(insertion - m, axis=1)
    ours = brachium.muscle_tendon_lengths(model, q)[:, 0]
    np.testing.assert_allclose(ours, expected, rtol=1e-12)


MILLARD_AND_SCHUTTE = """
      <Millard2012EquilibriumMuscle name="delt">
        <GeometryPath name="geometrypath"><PathPointSet><objects>
          <PathPoint name="o"><socket_parent_frame>/ground</socket_parent_frame>
            <location>0 0.9 0</location></PathPoint>
          <PathPoint name="i"><socket_parent_frame>/bodyset/arm</socket_parent_frame>
            <location>0 -0.2 0</location></PathPoint>
        </objects></PathPointSet></GeometryPath>
        <max_isometric_force>1000</max_isometric_force>
        <optimal_fiber_length>0.1</optimal_fiber_length>
        <tendon_slack_length>0.09</tendon_slack_length>
        <minimum_activation>0</minimum_activation>
        <ActiveForceLengthCurve name="delt_ActiveForceLengthCurve">
          <min_norm_active_fiber_length>0.4327</min_norm_active_fiber_length>
          <minimum_value>0</minimum_value>
        </ActiveForceLengthCurve>
        <FiberForceLengthCurve name="delt_FiberForceLengthCurve">
          <strain_at_one_norm_force>0.6405</strain_at_one_norm_force>
          <stiffness_at_low_force>0.0751</stiffness_at_low_force>
          <stiffness_at_one_norm_force>6.3163</stiffness_at_one_norm_force>
          <curviness>0.6658</curviness>
        </FiberForceLengthCurve>
      </Millard2012EquilibriumMuscle>
      <Schutte1993Muscle_Deprecated name="ecrl">
        <GeometryPath name="geometrypath"><PathPointSet><objects>
          <PathPoint name="o"><socket_parent_frame>/ground</socket_parent_frame>
            <location>0 0.9 0</location></PathPoint>
          <PathPoint name="i"><socket_parent_frame>/bodyset/arm</socket_parent_frame>
            <location>0 -0.2 0</location></PathPoint>
        </objects></PathPointSet></GeometryPath>
        <max_isometric_force>65.7</max_isometric_force>
        <optimal_fiber_length>0.0936</optimal_fiber_length>
        <tendon_slack_length>0.2026</tendon_slack_length>
        <damping>0.05</damping>
        <SimmSpline name="tendon_force_length_curve">
          <x> -10 0 0.0123 9.2 </x><y> 0 0 0.227 345 </y></SimmSpline>
        <SimmSpline name="active_force_length_curve">
          <x> 0 0.5 1 1.5 2 </x><y> 0 0.3 1 0.3 0 </y></SimmSpline>
      </Schutte1993Muscle_Deprecated>
      <CoordinateActuator name="reserve">"""


def _with_millard_and_schutte(tmp_path, edit=lambda text: text):
    text = MINIMAL.replace('\n      <CoordinateActuator name="reserve">', MILLARD_AND_SCHUTTE)
    return _write(tmp_path, edit(text))


def test_reads_millard_and_schutte_muscles_with_opensim_defaults(tmp_path):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = read_osim(_with_millard_and_schutte(tmp_path))
    messages = " ".join(str(w.message) for w in caught)
    assert "delt" not in messages and "ecrl" not in messages
    delt = model.muscle("delt").curves
    assert isinstance(delt, Millard2012Curves)
    assert delt.active_force_length_curve == ActiveForceLengthCurve(
        min_norm_active_fiber_length=0.4327, minimum_value=0.0)
    assert delt.fiber_force_length_curve.curviness == 0.6658
    assert delt.fiber_force_length_curve.strain_at_zero_force == 0.0
    assert delt.tendon_force_length_curve == TendonForceLengthCurve()   # absent: all defaults
    assert delt.tendon_force_length_curve.curviness is None             # computed by OpenSim
    assert delt.force_velocity_curve == ForceVelocityCurve()
    assert delt.fiber_damping == 0.1 and delt.default_fiber_length == 0.1
    assert model.muscle("delt").minimum_activation == 0.0
    ecrl = model.muscle("ecrl")
    assert isinstance(ecrl.curves, Schutte1993Curves)
    assert ecrl.curves.damping == 0.05 and ecrl.curves.time_scale == 0.1
    assert ecrl.curves.active_force_length_curve(1.0) == pytest.approx(1.0)
    assert ecrl.curves.tendon_force_length_curve.x == (-10, 0, 0.0123, 9.2)
    assert ecrl.curves.passive_force_length_curve is None               # OpenSim's exponential
    assert ecrl.maximum_pennation_angle == pytest.approx(math.pi / 2)   # Schutte has no limit


def test_millard_curve_property_out_of_range_names_muscle_curve_and_property(tmp_path):
    path = _with_millard_and_schutte(tmp_path, lambda text: text.replace(
        "<min_norm_active_fiber_length>0.4327<", "<min_norm_active_fiber_length>0.75<"))
    with pytest.raises(OsimError, match=r"tiny\.osim:\d+: <Millard2012EquilibriumMuscle "
                                        r"name=\"delt\">: ActiveForceLengthCurve: "
                                        r"transition_norm_fiber_length \(0.73\) must exceed "
                                        r"min_norm_active_fiber_length \(0.75\)"):
        read_osim(path)


def test_millard_optional_properties_all_or_none(tmp_path):
    path = _with_millard_and_schutte(tmp_path, lambda text: text.replace(
        "<curviness>0.6658</curviness>", ""))
    with pytest.raises(OsimError, match=r"<Millard2012EquilibriumMuscle name=\"delt\">: "
                                        r"FiberForceLengthCurve: .* together or not at all"):
        read_osim(path)


def test_schutte_bad_function_names_the_function(tmp_path):
    path = _with_millard_and_schutte(tmp_path, lambda text: text.replace(
        "<x> 0 0.5 1 1.5 2 </x>", "<x> 0 0.5 0.4 1.5 2 </x>"))
    with pytest.raises(OsimError, match=r"<SimmSpline name=\"active_force_length_curve\">: "
                                        r"SimmSpline: x values must increase"):
        read_osim(path)


def test_millard_parameters_invalid_after_opensims_adjustment_are_refused(tmp_path):
    # valid as written, but without damping OpenSim raises minimum_value to 0.1, and the slope
    # must then stay below (1 - 0.1) / (1 - 0.73) = 3.33
    path = _with_millard_and_schutte(tmp_path, lambda text: text.replace(
        "<minimum_value>0</minimum_value>", "<minimum_value>0</minimum_value>"
        "<shallow_ascending_slope>3.5</shallow_ascending_slope>").replace(
        "<minimum_activation>0</minimum_activation>",
        "<minimum_activation>0.01</minimum_activation><fiber_damping>0</fiber_damping>"))
    with pytest.raises(OsimError, match=r"<Millard2012EquilibriumMuscle name=\"delt\">: with "
                                        r"OpenSim's load-time adjustments, ActiveForceLengthCurve:"
                                        r" shallow_ascending_slope"):
        read_osim(path)
