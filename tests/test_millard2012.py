"""Millard 2012 curves: OpenSim 4.6's own curve objects (golden file and live), the curves'
defining points, continuity at every segment join, OpenSim's load-time parameter updates, the
fibre velocity, and parameters out of range."""

import json
import subprocess
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from brachium.errors import ModelError
from brachium.io import read_osim
from brachium.model import (
    ActiveForceLengthCurve,
    FiberForceLengthCurve,
    ForceVelocityCurve,
    GeometryPath,
    Millard2012Curves,
    Muscle,
    PathPoint,
    TendonForceLengthCurve,
)
from brachium.muscle import fiber_velocity, solve_isometric_equilibrium
from brachium.muscle import millard2012 as mi

REPO = Path(__file__).resolve().parents[1]
GOLDEN = REPO / "tests" / "validation" / "golden" / "millard_curves.json"
WORKER = REPO / "bench" / "opensim_curves_worker.py"
VALUE_TOL, SLOPE_TOL = 3e-12, 4e-10        # against OpenSim (measured: up to 6e-13, 8e-11)
PATH = GeometryPath((PathPoint("o", "ground", (0, 0, 0)), PathPoint("i", "ground", (0, 1, 0))))

MOBL = Millard2012Curves(ActiveForceLengthCurve(0.4327, 0.728, 1.595, 0.4613, 0.0),
                         ForceVelocityCurve(0.0, 0.25, 5.0, 0.0, 0.15, 1.4),
                         FiberForceLengthCurve(0.0, 0.6405, 0.0751, 6.3163, 0.6658),
                         TendonForceLengthCurve(0.033, 37.393, 0.2255, 0.4504))
OFF_DEFAULT = Millard2012Curves(ActiveForceLengthCurve(0.5, 0.8, 1.6, 0.3, 0.05),
                                ForceVelocityCurve(0.05, 0.2, 4.0, 0.05, 0.1, 1.6, 0.3, 0.7),
                                FiberForceLengthCurve(-0.05, 0.5), TendonForceLengthCurve(0.06))
PARAMETER_SETS = [Millard2012Curves(), MOBL, OFF_DEFAULT]
CURVE_CLASSES = {"ActiveForceLengthCurve": "active", "FiberForceLengthCurve": "passive",
                 "TendonForceLengthCurve": "tendon", "ForceVelocityCurve": "force_velocity"}


def _brachium_curve(case):
    name, args = case["curve"], case["args"]
    if name == "ActiveForceLengthCurve":
        return mi.active_force_length_curve(ActiveForceLengthCurve(*args))
    if name == "FiberForceLengthCurve":
        return mi.fiber_force_length_curve(FiberForceLengthCurve(*args))
    if name == "TendonForceLengthCurve":
        return mi.tendon_force_length_curve(TendonForceLengthCurve(*args))
    return mi.force_velocity_curve(ForceVelocityCurve(*args),
                                   inverse=name == "ForceVelocityInverseCurve")


def _compare(cases, curves):
    for case, curve in zip(cases, curves, strict=True):
        x = np.array(case["x"])
        value, slope = curve.value_and_derivative(x)
        label = f"{case.get('muscle', '')} {case['curve']} {case.get('args', '')}"
        np.testing.assert_allclose(value, case["value"], rtol=0, atol=VALUE_TOL, err_msg=label)
        np.testing.assert_allclose(slope, case["derivative"], rtol=0, atol=SLOPE_TOL,
                                   err_msg=label)


def test_curves_match_opensim_golden_values():
    cases = json.loads(GOLDEN.read_text())
    assert len(cases) == 10
    _compare(cases, [_brachium_curve(c) for c in cases])


def _joins(curve):
    return np.unique(curve.x_points[:, [0, 5]])


@pytest.mark.parametrize("p", PARAMETER_SETS, ids=["default", "mobl", "off-default"])
def test_defining_points(p):
    c = mi.build(p)
    active, fv = mi.curves_in_use(p).active_force_length_curve, p.force_velocity_curve
    assert c.active(1.0) == 1.0 and c.active.derivative(1.0) == pytest.approx(0.0, abs=1e-12)
    lo, hi = active.min_norm_active_fiber_length, active.max_norm_active_fiber_length
    np.testing.assert_array_equal(c.active(np.array([0.0, lo, hi, 2.5])), active.minimum_value)
    e0, e1 = p.fiber_force_length_curve.strain_at_zero_force, \
        p.fiber_force_length_curve.strain_at_one_norm_force
    k_iso = p.fiber_force_length_curve.in_use()[1]
    assert c.passive(1.0 + e0) == 0.0 and c.passive(0.5 + e0) == 0.0
    assert c.passive(1.0 + e1) == pytest.approx(1.0, abs=1e-14)
    assert c.passive.derivative(1.0 + e1) == pytest.approx(k_iso, rel=1e-12)
    tendon = p.tendon_force_length_curve
    assert mi.tendon_force_length(0.0, p) == 0.0 and mi.tendon_force_length(-0.01, p) == 0.0
    assert mi.tendon_force_length(tendon.strain_at_one_norm_force, p) == pytest.approx(1.0, 1e-12)
    assert mi.tendon_force_length_derivative(tendon.strain_at_one_norm_force, p) == \
        pytest.approx(tendon.in_use()[0], rel=1e-12)
    assert c.force_velocity(0.0) == 1.0 and c.force_velocity(-1.0) == 0.0
    assert c.force_velocity(1.0) == fv.max_eccentric_velocity_force_multiplier
    assert c.force_velocity.derivative(0.0) == pytest.approx(fv.isometric_slope, rel=1e-12)


@pytest.mark.parametrize("p", PARAMETER_SETS, ids=["default", "mobl", "off-default"])
def test_value_and_slope_continuous_at_every_join(p):
    c = mi.build(p)
    for name in ("active", "passive", "tendon", "force_velocity", "force_velocity_inverse"):
        curve = getattr(c, name)
        joins = _joins(curve)
        h = 1e-9
        left, right = curve(joins - h), curve(joins + h)
        slope_l, slope_r = curve.derivative(joins - h), curve.derivative(joins + h)
        scale = max(1.0, np.abs(curve.derivative(np.linspace(joins[0], joins[-1], 200))).max())
        np.testing.assert_allclose(left, right, atol=10 * h * scale, err_msg=name)
        # measured up to 1.2e-12 scale (2h x curvature): C1 and C2 at the joins
        np.testing.assert_allclose(slope_l, slope_r, atol=2e-11 * scale, err_msg=name)


@pytest.mark.parametrize("p", PARAMETER_SETS, ids=["default", "mobl", "off-default"])
def test_monotonic(p):
    c = mi.build(p)
    for curve, lo, hi in ((c.passive, 0.5, 2.0), (c.tendon, 0.95, 1.1),
                          (c.force_velocity, -1.5, 1.5), (c.force_velocity_inverse, -0.5, 2.0)):
        assert np.all(np.diff(curve(np.linspace(lo, hi, 2001))) >= 0)


def test_inverse_curve_inverts_the_curve_of_the_same_parameters():
    p = ForceVelocityCurve(0.05, 0.2, 4.0, 0.05, 0.1, 1.6, 0.3, 0.7)   # finite end slopes
    curve, inverse = mi.force_velocity_curve(p), mi.force_velocity_curve(p, inverse=True)
    v = np.linspace(-1.5, 1.5, 301)
    np.testing.assert_allclose(inverse(curve(v)), v, atol=1e-12)
    np.testing.assert_allclose(inverse.derivative(curve(v)) * curve.derivative(v), 1.0,
                               rtol=1e-12)                        # measured 4.6e-14


def test_opensim_load_time_updates():
    undamped = Millard2012Curves(ActiveForceLengthCurve(minimum_value=0.02),
                                 ForceVelocityCurve(concentric_slope_at_vmax=0.05),
                                 fiber_damping=0.0005)
    used = mi.curves_in_use(undamped)
    assert used.fiber_damping == 0.0
    assert used.active_force_length_curve.minimum_value == 0.1
    assert used.force_velocity_curve.concentric_slope_at_vmax == 0.125
    assert used.force_velocity_curve.eccentric_slope_at_vmax == 0.075
    for rigid_or_damped in (mi.curves_in_use(undamped, rigid_tendon=True),
                            mi.curves_in_use(Millard2012Curves())):
        assert rigid_or_damped.active_force_length_curve.minimum_value == 0.0
        assert rigid_or_damped.force_velocity_curve.concentric_slope_at_vmax == 0.0


def test_symbolic_curves_match_numeric():
    x = ca.SX.sym("x")
    c = mi.build(MOBL)
    f = ca.Function("f", [x], [mi.active_force_length(x, MOBL), mi.passive_force_length(x, MOBL),
                               mi.tendon_force_length(x - 1.0, MOBL), mi.force_velocity(x, MOBL)])
    points = np.linspace(-1.2, 2.0, 321)
    out = [np.asarray(o).ravel() for o in f.map(len(points))(points[None, :])]
    for got, curve, shift in zip(out, (c.active, c.passive, c.tendon, c.force_velocity),
                                 (0, 0, 0, 0), strict=True):
        np.testing.assert_allclose(got, curve(points + shift), atol=1e-13)


@pytest.mark.parametrize("damping", [0.1, 0.0])
def test_fibre_velocity_satisfies_the_force_equation(damping):
    p = Millard2012Curves(MOBL.active_force_length_curve, MOBL.force_velocity_curve,
                          MOBL.fiber_force_length_curve, MOBL.tendon_force_length_curve,
                          fiber_damping=damping)
    c = mi.build(p)
    a, fal = 0.7, 0.9
    force = np.linspace(0.05, 0.85, 33)          # within the near-vmax region of f_V
    v = mi.fiber_velocity(a, fal, force, p)
    np.testing.assert_allclose(a * fal * c.force_velocity(v) + c.damping * v, force, atol=1e-12)
    assert np.all(np.diff(v) > 0)
    symbols = ca.SX.sym("f")
    f = ca.Function("v", [symbols], [mi.fiber_velocity(a, fal, symbols, p)])
    np.testing.assert_allclose(np.asarray(f.map(len(force))(force[None, :])).ravel(), v,
                               atol=3e-12)                        # measured 3.2e-13


def test_isometric_fibre_has_zero_velocity_and_shortens_when_too_long():
    muscle = Muscle("DELT1", PATH, 1218.9, 0.0976, 0.093, 0.38397244, minimum_activation=0.0,
                    curves=MOBL)
    lmt = muscle.tendon_slack_length + 0.9 * muscle.optimal_fiber_length
    lce = solve_isometric_equilibrium([muscle], [[lmt]], [[0.8]]).fiber_length[0, 0]
    assert abs(fiber_velocity(muscle, 0.8, lmt, lce)) < 5e-9      # measured 6.2e-10
    assert fiber_velocity(muscle, 0.8, lmt, lce * 1.02) < 0 < fiber_velocity(muscle, 0.8, lmt,
                                                                              lce * 0.98)


def test_out_of_range_parameters_name_curve_and_property():
    with pytest.raises(ModelError, match="ActiveForceLengthCurve: transition_norm_fiber_length"):
        ActiveForceLengthCurve(min_norm_active_fiber_length=0.8)
    with pytest.raises(ModelError, match="shallow_ascending_slope"):
        ActiveForceLengthCurve(shallow_ascending_slope=5.0)
    with pytest.raises(ModelError, match="TendonForceLengthCurve: stiffness_at_one_norm_force"):
        TendonForceLengthCurve(0.05, 10.0, 0.5, 0.5)
    with pytest.raises(ModelError, match="given together"):
        FiberForceLengthCurve(stiffness_at_low_force=0.2)
    with pytest.raises(ModelError, match="ForceVelocityCurve: isometric_slope"):
        ForceVelocityCurve(isometric_slope=0.9)


def test_classic_hill_model_needs_an_activation_floor():
    undamped = Millard2012Curves(fiber_damping=0.0)
    with pytest.raises(ModelError, match="muscle 'BRA': minimum_activation must be >= 0.01"):
        Muscle("BRA", PATH, 100.0, 0.1, 0.1, minimum_activation=0.0, curves=undamped)
    Muscle("BRA", PATH, 100.0, 0.1, 0.1, minimum_activation=0.0, curves=undamped,
           ignore_tendon_compliance=True)        # rigid: no singularity, accepted as OpenSim


# -- live: the curves of loaded muscles, as OpenSim uses them ---------------------------------
MODEL = """<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><Model name="millard_cases">
  <BodySet name="bodyset"><objects><Body name="arm"><mass>1</mass><mass_center>0 0 0</mass_center>
    <inertia>0.1 0.1 0.1 0 0 0</inertia></Body></objects></BodySet>
  <JointSet name="jointset"><objects><PinJoint name="hinge">
    <socket_parent_frame>ground_offset</socket_parent_frame><socket_child_frame>arm_offset</socket_child_frame>
    <coordinates><Coordinate name="angle"><range>-1 1</range></Coordinate></coordinates>
    <frames>
      <PhysicalOffsetFrame name="ground_offset"><socket_parent>/ground</socket_parent></PhysicalOffsetFrame>
      <PhysicalOffsetFrame name="arm_offset"><socket_parent>/bodyset/arm</socket_parent></PhysicalOffsetFrame>
    </frames></PinJoint></objects></JointSet>
  <ForceSet name="forceset"><objects>{muscles}</objects></ForceSet>
</Model></OpenSimDocument>
"""
MUSCLE = """<Millard2012EquilibriumMuscle name="{name}">
  <GeometryPath name="path"><PathPointSet><objects>
    <PathPoint name="o"><socket_parent_frame>/ground</socket_parent_frame>
      <location>0 0.3 0</location></PathPoint>
    <PathPoint name="i"><socket_parent_frame>/bodyset/arm</socket_parent_frame>
      <location>0 -0.1 0</location></PathPoint>
  </objects></PathPointSet></GeometryPath>
  <max_isometric_force>300</max_isometric_force><optimal_fiber_length>0.1</optimal_fiber_length>
  <tendon_slack_length>0.2</tendon_slack_length><pennation_angle_at_optimal>0.1</pennation_angle_at_optimal>
  {extra}</Millard2012EquilibriumMuscle>
"""
LIVE_MUSCLES = {
    "defaults": "",
    "undamped": "<fiber_damping>0</fiber_damping><ActiveForceLengthCurve><minimum_value>0.02"
                "</minimum_value></ActiveForceLengthCurve><ForceVelocityCurve>"
                "<concentric_slope_at_vmax>0.05</concentric_slope_at_vmax></ForceVelocityCurve>",
    "rigid_undamped": "<fiber_damping>0</fiber_damping><ignore_tendon_compliance>true"
                      "</ignore_tendon_compliance>",
    "optional_absent": "<FiberForceLengthCurve><strain_at_zero_force>-0.1</strain_at_zero_force>"
                       "<strain_at_one_norm_force>0.55</strain_at_one_norm_force>"
                       "</FiberForceLengthCurve><TendonForceLengthCurve>"
                       "<strain_at_one_norm_force>0.04</strain_at_one_norm_force>"
                       "</TendonForceLengthCurve>",
}
RANGES = {"active": (0.0, 2.2), "passive": (0.7, 2.0), "tendon": (0.97, 1.08),
          "force_velocity": (-1.3, 1.3)}


def _live(opensim_python, tmp_path, model_path, muscles):
    """Cases for every curve of the named brachium muscles, evaluated by OpenSim."""
    cases, curves = [], []
    for muscle in muscles:
        built = mi.build(muscle.curves, muscle.ignore_tendon_compliance)
        for cls, name in CURVE_CLASSES.items():
            curve = getattr(built, name)
            x = np.concatenate([np.linspace(*RANGES[name], 120), _joins(curve)])
            cases.append({"muscle": muscle.name, "curve": cls, "x": x.tolist()})
            curves.append(curve)
    (tmp_path / "cases.json").write_text(json.dumps(cases))
    subprocess.run([opensim_python, str(WORKER), str(tmp_path / "cases.json"),
                    str(tmp_path / "out.json"), "--model", str(model_path)], check=True,
                   capture_output=True)
    return json.loads((tmp_path / "out.json").read_text()), curves


def test_loaded_muscle_curves_match_live_opensim(opensim_python, tmp_path):
    path = tmp_path / "millard_cases.osim"
    path.write_text(MODEL.format(muscles="".join(MUSCLE.format(name=n, extra=e)
                                                 for n, e in LIVE_MUSCLES.items())))
    model = read_osim(path)
    _compare(*_live(opensim_python, tmp_path, path, model.muscles))


def test_mobl_muscle_curves_match_live_opensim(reference, opensim_python, tmp_path):
    path = reference / "models" / "MOBL_ARMS_41.osim"
    model = read_osim(path)
    chosen = [m for m in model.muscles if m.name in ("DELT1", "PECM1", "FCU")]
    assert chosen[1].ignore_tendon_compliance          # PECM1: the rigid one
    _compare(*_live(opensim_python, tmp_path, path, chosen))
