"""CustomJoint kinematics against OpenSim 4.6 run live: a joint with three coupled rotations and
a translation (all LinearFunction), checked through the length of a two-point path from ground to
the moving body, at random postures. Confirms the body-fixed rotation sequence and that
translations are along the parent frame's axes."""

import subprocess
from pathlib import Path

import numpy as np
import pytest

import brachium

WORKER = Path(__file__).resolve().parents[2] / "bench" / "opensim_geometry_worker.py"
KINEMATICS_WORKER = WORKER.with_name("opensim_kinematics_worker.py")


def _axis(name, coordinate, axis, slope=1.0, intercept=0.0):
    return f"""<TransformAxis name="{name}"><coordinates>{coordinate}</coordinates>
      <axis>{axis}</axis><LinearFunction name="function"><coefficients>{slope} {intercept}
      </coefficients></LinearFunction></TransformAxis>"""


MODEL = f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><Model name="gimbal">
  <BodySet name="bodyset"><objects><Body name="link"><mass>1</mass>
    <mass_center>0 0 0</mass_center><inertia>0.01 0.01 0.01 0 0 0</inertia></Body></objects></BodySet>
  <JointSet name="jointset"><objects><CustomJoint name="j">
    <socket_parent_frame>g_off</socket_parent_frame><socket_child_frame>l_off</socket_child_frame>
    <coordinates>
      <Coordinate name="a"><range>-2 2</range></Coordinate>
      <Coordinate name="b"><range>-2 2</range></Coordinate>
      <Coordinate name="c"><range>-2 2</range></Coordinate>
    </coordinates>
    <frames>
      <PhysicalOffsetFrame name="g_off"><socket_parent>/ground</socket_parent>
        <translation>0.1 0.2 -0.05</translation><orientation>0.3 -0.2 0.5</orientation>
      </PhysicalOffsetFrame>
      <PhysicalOffsetFrame name="l_off"><socket_parent>/bodyset/link</socket_parent>
        <translation>0.02 -0.03 0.01</translation><orientation>-0.1 0.4 0.2</orientation>
      </PhysicalOffsetFrame>
    </frames>
    <SpatialTransform>
      {_axis("rotation1", "a", "0 0 1")}
      {_axis("rotation2", "b", "0.6 0.8 0")}
      {_axis("rotation3", "c", "0 0.6 0.8", 0.5, 0.1)}
      {_axis("translation1", "a", "1 0 0", 0.05)}
      {_axis("translation2", "b", "0 1 0", -0.03)}
      <TransformAxis name="translation3"><coordinates></coordinates><axis>0 0 1</axis>
        <Constant name="function"><value>0.04</value></Constant></TransformAxis>
    </SpatialTransform></CustomJoint></objects></JointSet>
  <ForceSet name="forceset"><objects><Thelen2003Muscle name="probe">
    <GeometryPath name="geometrypath"><PathPointSet><objects>
      <PathPoint name="o"><socket_parent_frame>/ground</socket_parent_frame>
        <location>-0.3 0.1 0.2</location></PathPoint>
      <PathPoint name="i"><socket_parent_frame>/bodyset/link</socket_parent_frame>
        <location>0.25 -0.1 0.15</location></PathPoint>
    </objects></PathPointSet></GeometryPath>
    <max_isometric_force>100</max_isometric_force><optimal_fiber_length>0.1</optimal_fiber_length>
    <tendon_slack_length>0.2</tendon_slack_length></Thelen2003Muscle></objects></ForceSet>
</Model></OpenSimDocument>
"""


def test_custom_joint_matches_opensim(opensim_python, tmp_path):
    path = tmp_path / "gimbal.osim"
    path.write_text(MODEL)
    model = brachium.load_model(path)
    q = np.random.default_rng(3).uniform(-1.5, 1.5, (40, 3))
    np.save(tmp_path / "q.npy", q)
    subprocess.run([opensim_python, str(WORKER), str(path), str(tmp_path / "q.npy"),
                    str(tmp_path / "out.npy")], check=True, capture_output=True)
    theirs = np.load(tmp_path / "out.npy")
    np.testing.assert_allclose(brachium.muscle_tendon_lengths(model, q)[:, 0], theirs[:, 0, 0],
                               atol=1e-12)
    # straight path: OpenSim's computeMomentArm is -dL/dq here too
    np.testing.assert_allclose(brachium.moment_arms(model, q)[:, 0, :], theirs[:, 0, 1:],
                               atol=1e-12)                              # measured 2.2e-16


def _body_origins(model, q):
    import casadi as ca

    from brachium.kinematics import body_transforms

    qs = ca.SX.sym("q", len(model.coordinates))
    poses = body_transforms(model, qs)
    f = ca.Function("origins", [qs], [ca.horzcat(*[poses[b.name].p for b in model.bodies])])
    return np.array(f.map(len(q))(q.T)).reshape(3, len(model.bodies), len(q), order="F").transpose(2, 1, 0)


@pytest.mark.parametrize("name", ["MOBL_ARMS_41.osim", "wrist.osim"])
def test_spline_joints_and_couplers_match_opensim(name, reference, opensim_python, tmp_path):
    """MoBL-ARMS (12 CustomJoints with splines, 13 coordinate couplers) and wrist.osim: every
    body origin at 50 random postures of the independent coordinates, OpenSim assembling the
    dependent ones at accuracy 1e-12."""


    model = brachium.load_model(reference / "models" / name)
    q = np.tile([c.default_value for c in model.coordinates], (50, 1))
    rng = np.random.default_rng(4)
    ground_free = {"r_x", "r_y", "r_z", "t_x", "t_y", "t_z"}
    for coordinate in model.independent_coordinate_names:
        c = model.coordinate(coordinate)
        if not c.locked and coordinate not in ground_free:
            i = model.coordinate_index(coordinate)
            q[:, i] = c.range[0] + (c.range[1] - c.range[0]) * rng.random(50)
    np.save(tmp_path / "q.npy", q)
    subprocess.run([opensim_python, str(KINEMATICS_WORKER), str(reference / "models" / name),
                    str(tmp_path / "q.npy"), str(tmp_path / "out.npy")], check=True,
                   capture_output=True)
    theirs = np.load(tmp_path / "out.npy")
    # measured 5.9e-12 m: OpenSim's assembly of the coupled coordinates (accuracy 1e-12)
    np.testing.assert_allclose(_body_origins(model, q), theirs, atol=5e-11)
