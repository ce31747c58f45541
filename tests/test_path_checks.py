"""Impossible muscle paths detected, repaired and reported (brachium.path_checks).

The oracle is a cylinder wrap in closed form: a muscle from (-a, -b) on ground to (a, -b) on a
forearm that turns about the cylinder's axis (radius r, at the origin). At flexion 0 the straight
line passes the cylinder on its -y side. Restricted to the +y quadrant, OpenSim's cylinder (and
ours) wraps the long way round, 1.6 x the straight path; the repair lifts the quadrant, and the
cylinder is wrapped the short way: 2 sqrt(d^2 - r^2) + r (2 atan2(a, b) - 2 acos(r / d)).
"""

import math
import warnings

import numpy as np
import pandas as pd
import pytest

import brachium
from brachium.analysis.geometry import checked_geometry, raw_geometry
from brachium.compile import compile_model, straight_lengths
from brachium.functions import LinearFunction
from brachium.model import (
    Body,
    GeometryPath,
    Joint,
    Model,
    Muscle,
    OffsetFrame,
    PathPoint,
    PathWrap,
    TransformAxis,
    WrapCylinder,
)
from brachium.model.skeleton import Coordinate
from brachium.path.crossings import crossed_surfaces
from brachium.path_checks import (
    LONG,
    MOMENT_ARM,
    NEGATIVE,
    NOT_FINITE,
    SHORT,
    PathWarning,
    check_paths,
)

R, A, B = 0.02, 0.024, 0.006        # m: radius, half the span, depth below the axis
SHORT_WAY = 2 * math.sqrt(A**2 + B**2 - R**2) + R * (
    2 * math.atan2(A, B) - 2 * math.acos(R / math.hypot(A, B)))
LONG_WAY = 2 * math.sqrt(A**2 + B**2 - R**2) + R * (
    2 * math.pi - 2 * math.atan2(A, B) - 2 * math.acos(R / math.hypot(A, B)))


def _model(quadrant: str = "+y") -> Model:
    joint = Joint("elbow", OffsetFrame("ground"), OffsetFrame("forearm"),
                  (Coordinate("flexion", range=(-math.pi, math.pi)),),
                  (TransformAxis("rotation", (0, 0, 1), ("flexion",), LinearFunction()),))
    path = GeometryPath((PathPoint("origin", "ground", (-A, -B, 0)),
                         PathPoint("insertion", "forearm", (A, -B, 0))), (PathWrap("cyl"),))
    straight = GeometryPath(path.points)
    return Model("tiny", (Body("forearm", 1.0, (0.1, 0, 0), (0.01, 0.01, 0.01, 0, 0, 0)),),
                 (joint,), (Muscle("M", path, 100.0, 0.02, 0.01),
                            Muscle("PLAIN", straight, 50.0, 0.02, 0.01)),
                 (WrapCylinder("cyl", "ground", radius=R, length=0.2, quadrant=quadrant),))


@pytest.fixture(scope="module")
def tiny():
    return _model()


def test_long_way_wrap_is_the_closed_form_and_flagged(tiny):
    q = np.zeros((1, 1))
    raw, _ = raw_geometry(compile_model(tiny), q)
    assert raw[0, 0] == pytest.approx(LONG_WAY, abs=1e-9)
    straight = np.array(straight_lengths(tiny)(q.T)).ravel()
    assert straight == pytest.approx([2 * A, 2 * A], abs=1e-12)
    assert raw[0, 0] / straight[0] > 1.5                       # 1.60: beyond the bound


def test_repair_lifts_the_quadrant_and_takes_its_branch(tiny):
    q = np.linspace(-1.0, 1.0, 41)[:, None]
    raw, raw_arms = raw_geometry(compile_model(tiny), q)
    geometry = checked_geometry(compile_model(tiny), q)
    lengths, arms = geometry
    free, free_arms = raw_geometry(compile_model(_model("all")), q)
    straight = np.array(straight_lengths(tiny).map(len(q))(q.T)).T
    failed = raw[:, 0] > 1.5 * straight[:, 0]
    assert failed.sum() == 24 and failed[20]                   # flexion -1 .. 0.15 rad
    np.testing.assert_allclose(lengths[failed, 0], free[failed, 0], atol=1e-12)
    np.testing.assert_allclose(arms[failed], free_arms[failed], atol=1e-12)
    assert lengths[20, 0] == pytest.approx(SHORT_WAY, abs=1e-9)
    np.testing.assert_array_equal(lengths[~failed], raw[~failed])      # sane: untouched
    np.testing.assert_array_equal(arms[~failed], raw_arms[~failed])
    checks = geometry.checks
    np.testing.assert_array_equal(checks.repaired[:, 0], failed)
    assert not checks.repaired[:, 1].any()
    rows = checks.flags[checks.flags["repair"] != ""]
    assert set(rows["check"]) == {LONG} and set(rows["repair"]) == {"quadrant of cyl lifted"}
    np.testing.assert_allclose(rows["value"], raw[failed, 0], atol=0)
    assert checks.lines() == ["M: 24 of 41 postures repaired: longer than 1.5 x its straight "
                              "path (24); quadrant of cyl lifted (24)"]


def test_moment_arm_derivative_of_repaired_branch_matches_differences(tiny):
    q, h = np.array([[-0.4]]), 1e-6
    arms = checked_geometry(compile_model(tiny), q).moment_arms
    ends = checked_geometry(compile_model(tiny), np.array([[-0.4 + h], [-0.4 - h]])).lengths
    assert arms[0, 0, 0] == pytest.approx(-(ends[0, 0] - ends[1, 0]) / (2 * h), abs=1e-8)


@pytest.mark.parametrize("value, reason", [(np.nan, NOT_FINITE), (np.inf, NOT_FINITE),
                                           (-0.01, NEGATIVE), (0.01, SHORT), (-2.7e41, NEGATIVE),
                                           (1.2e40, LONG)])
def test_each_length_check_names_its_reason_and_repairs(tiny, value, reason):
    q = np.array([[0.9], [0.0]])
    raw, arms = raw_geometry(compile_model(tiny), q)
    bad = raw.copy()
    bad[0, 0] = value
    lengths, _, checks = check_paths(tiny, q, bad, arms)
    row = checks.flags.iloc[0]
    assert (int(row["frame"]), row["muscle"], row["check"]) == (0, "M", reason)
    assert np.isnan(row["value"]) if np.isnan(value) else row["value"] == value
    assert lengths[0, 0] == pytest.approx(raw[0, 0], abs=1e-12)   # its own path is sane there
    assert row["repair"] == "quadrant of cyl lifted"
    assert np.isfinite(lengths).all() and (lengths > 0).all()


def test_repair_falls_back_to_the_straight_path(monkeypatch):
    import brachium.path_checks as checks_module

    model = _model()
    q, h = np.array([[0.9]]), 1e-6
    raw, arms = raw_geometry(compile_model(model), q)
    bad = raw.copy()
    bad[0, 0] = np.nan
    monkeypatch.setattr(checks_module, "LONGER", 1.0 + 1e-9)   # no wrapped candidate passes
    lengths, new_arms, checks = check_paths(model, q, bad, arms)
    # the straight path runs through the cylinder there, and is taken only as the last resort
    assert checks.flags.iloc[0]["repair"] == \
        "straight path (no wrap) (no candidate clear of the surfaces)"

    def straight(angle):          # |insertion rotated by the angle - origin|
        c, s = math.cos(angle), math.sin(angle)
        return math.hypot(A * c + B * s + A, A * s - B * c + B)

    assert lengths[0, 0] == pytest.approx(straight(0.9), abs=1e-12)
    assert new_arms[0, 0, 0] == pytest.approx(-(straight(0.9 + h) - straight(0.9 - h)) / (2 * h),
                                              abs=1e-8)


@pytest.mark.parametrize("quadrant, straight, wrapped", [
    ("+y", "", ""), ("-y", "cyl", ""), ("all", "cyl", ""), ("+x", "cyl", "")])
def test_crossings_of_the_straight_and_the_wrapped_path(quadrant, straight, wrapped):
    """At flexion 0 the straight line dips 14 mm into the cylinder (radius 20 mm) on its -y
    side: a crossing unless the quadrant makes that side inactive; the wrapped path has none."""
    model, q = _model(quadrant), np.zeros((1, 1))
    assert list(crossed_surfaces(model, 0, q, kept=())) == [straight]
    assert list(crossed_surfaces(model, 0, q)) == [wrapped]


def test_large_moment_arms_are_flagged_with_the_coordinate(tiny):
    q = np.array([[0.9]])
    lengths, arms = raw_geometry(compile_model(tiny), q)
    arms = arms.copy()
    arms[0, 1, 0] = -0.2
    _, out_arms, checks = check_paths(tiny, q, lengths, arms)
    row = checks.flags.iloc[0]
    assert (row["muscle"], row["check"], row["coordinate"], row["value"]) == \
        ("PLAIN", MOMENT_ARM, "flexion", -0.2)
    assert row["repair"] == "" and out_arms[0, 1, 0] == -0.2     # flagged, not changed
    assert not checks.path_ok[0, 1] and checks.path_ok[0, 0]
    assert "PLAIN: moment arm above 0.15 m at 1 of 1 postures, about flexion (1)" in \
        checks.lines()[0]


def test_public_functions_warn_once_per_muscle_and_still_unpack(tiny):
    q = np.array([[0.0], [0.9]])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        geometry = brachium.lengths_and_moment_arms(tiny, q)
        lengths = brachium.muscle_tendon_lengths(tiny, q)
    lengths_pair, arms = geometry
    np.testing.assert_array_equal(lengths, lengths_pair)
    assert lengths[0, 0] == pytest.approx(SHORT_WAY, abs=1e-9) and arms.shape == (2, 2, 1)
    lines = [str(w.message) for w in caught if issubclass(w.category, PathWarning)]
    assert lines == ["M: 1 of 2 postures repaired: longer than 1.5 x its straight path (1); "
                     "quadrant of cyl lifted (1)"] * 2


def test_static_optimization_reports_repaired_frames_in_warnings(tiny):
    t = np.linspace(0.0, 1.0, 101)
    motion = pd.DataFrame({"flexion": np.degrees(-1.0 + 1.5 * t)},
                          index=pd.Index(t, name="time"))
    motion.attrs["in_degrees"] = True
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PathWarning)
        result = brachium.static_optimization(tiny, motion, reserves=100.0, lowpass_hz=None)
    geometry = checked_geometry(compile_model(tiny), result.states.q)
    repaired = np.flatnonzero(geometry.checks.repaired[:, 0])
    assert repaired.size > 20
    reported = [r.frame for r in result.warnings if "path of M" in r.message]
    assert reported == list(repaired)
    first = next(r for r in result.warnings if r.frame == repaired[0])
    assert "longer than 1.5 x its straight path" in first.message
    assert "repaired: quadrant of cyl lifted" in first.message
    assert "frame warning(s), first: frame" in result.message
    np.testing.assert_allclose(result.problem.mt_length, geometry.lengths, atol=0)


def test_forward_simulation_names_impossible_paths_it_used(tiny):
    excitation = pd.DataFrame({"M": [0.2, 0.2], "PLAIN": [0.2, 0.2]},
                              index=pd.Index([0.0, 0.1], name="time"))
    result = brachium.simulate(tiny, excitation, t_end=0.1, step=0.02,
                               initial={"q": [-0.5]})
    flags = result.path_checks.flags
    assert not flags.empty and set(flags["muscle"]) == {"M"}
    assert set(flags["repair"]) == {""}
    assert "M: path not repaired at" in result.message
    assert "longer than 1.5 x its straight path" in result.message
    assert "path_checks" in result.tables()


TINY_OSIM = """<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="tiny">
    <BodySet name="bodyset"><objects>
      <Body name="forearm">
        <mass>1</mass><mass_center>0.1 0 0</mass_center><inertia>0.01 0.01 0.01 0 0 0</inertia>
        <WrapObjectSet name="wrapobjectset"><objects>
          <WrapCylinder name="cyl"><xyz_body_rotation>0 0 0</xyz_body_rotation>
            <translation>0 0 0</translation><quadrant>+y</quadrant><radius>0.02</radius>
            <length>0.2</length></WrapCylinder>
        </objects></WrapObjectSet>
      </Body>
    </objects></BodySet>
    <JointSet name="jointset"><objects>
      <PinJoint name="elbow">
        <socket_parent_frame>/ground</socket_parent_frame>
        <socket_child_frame>/bodyset/forearm</socket_child_frame>
        <coordinates><Coordinate name="flexion"><default_value>0</default_value>
          <range>-3 3</range></Coordinate></coordinates>
      </PinJoint>
    </objects></JointSet>
    <ForceSet name="forceset"><objects>
      <Thelen2003Muscle name="M">
        <GeometryPath name="geometrypath">
          <PathPointSet><objects>
            <PathPoint name="o"><socket_parent_frame>/ground</socket_parent_frame>
              <location>-0.024 -0.006 0</location></PathPoint>
            <PathPoint name="i"><socket_parent_frame>/bodyset/forearm</socket_parent_frame>
              <location>0.024 -0.006 0</location></PathPoint>
          </objects></PathPointSet>
          <PathWrapSet><objects>
            <PathWrap name="w"><wrap_object>cyl</wrap_object></PathWrap>
          </objects></PathWrapSet>
        </GeometryPath>
        <max_isometric_force>100</max_isometric_force>
        <optimal_fiber_length>0.02</optimal_fiber_length>
        <tendon_slack_length>0.01</tendon_slack_length>
      </Thelen2003Muscle>
    </objects></ForceSet>
  </Model>
</OpenSimDocument>
"""


def test_cli_prints_one_line_per_muscle_and_writes_the_flags(tmp_path):
    from typer.testing import CliRunner

    from brachium.cli.main import app

    path = tmp_path / "tiny.osim"
    path.write_text(TINY_OSIM)
    out = tmp_path / "ma.csv"
    result = CliRunner().invoke(app, ["moment-arms", str(path), "--coordinate", "flexion",
                                      "--from", "-20", "--to", "20", "--step", "5", "-o", str(out)])
    assert result.exit_code == 0, result.output
    table, flags = pd.read_csv(out), pd.read_csv(tmp_path / "ma_path_checks.csv")
    bad = np.flatnonzero(~table["M_path_ok"].to_numpy(bool))
    assert list(flags["posture"]) == list(bad) and bad.size > 3
    assert set(flags["repair"]) == {"quadrant of cyl lifted"}
    lines = [line for line in result.output.splitlines() if "postures repaired" in line]
    assert lines == [f"warning: M: {bad.size} of 9 postures repaired: longer than 1.5 x its "
                     f"straight path ({bad.size}); quadrant of cyl lifted ({bad.size})"]
    at_zero = table.loc[table["flexion_deg"] == 0, "M_length_m"].item()
    assert at_zero == pytest.approx(SHORT_WAY, abs=1e-9)


@pytest.mark.parametrize("shape", ["ellipsoid", "sphere", "cylinder"])
@pytest.mark.parametrize("quadrant", ["all", "+x", "-y", "+z"])
def test_segment_dips_match_dense_sampling(shape, quadrant):
    """The closed-form interval test of crossings._dips against 5,001 points per segment."""
    from brachium.model import WrapEllipsoid, WrapSphere
    from brachium.path.crossings import DEPTH, _active_side, _dips, _inside

    obj = {"ellipsoid": WrapEllipsoid("w", "b", dimensions=(0.03, 0.02, 0.015), quadrant=quadrant),
           "sphere": WrapSphere("w", "b", radius=0.02, quadrant=quadrant),
           "cylinder": WrapCylinder("w", "b", radius=0.015, length=0.06, quadrant=quadrant)}[shape]
    rng = np.random.default_rng(7)
    start, stop = rng.uniform(-0.05, 0.05, (2, 1000, 3))
    t = np.linspace(0.0, 1.0, 5_001)[None, :, None]
    points = start[:, None] + t * (stop - start)[:, None]
    sampled = (_inside(obj, points, DEPTH) & _active_side(obj, points)).any(axis=1)
    exact = _dips(obj, start, stop - start)
    assert 50 < sampled.sum() < 950                        # both outcomes well represented
    assert (exact & ~sampled).sum() <= 1 and (sampled & ~exact).sum() == 0
