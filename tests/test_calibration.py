"""Parameter determination: exact recovery on synthetic data, and clear errors on bad input."""

import dataclasses

import numpy as np
import pytest

from brachium.analysis.calibration import TorqueCurve, calibrate, parse_protocol, read_torque_curves
from brachium.analysis.protocols import run_protocol
from brachium.errors import InputError

ELBOW = tuple(float(a) for a in range(0, 131, 5))


def _curves(model, specs):
    protocols = [dataclasses.replace(parse_protocol(s, model, {}), angles_deg=ELBOW) for s in specs]
    return [TorqueCurve(p, np.array(ELBOW), run_protocol(model, p).moment) for p in protocols]


def test_recovers_perturbed_parameters_exactly(arm26):
    curves = _curves(arm26, ["r_elbow_flex+@r_shoulder_elev=0", "r_elbow_flex+@r_shoulder_elev=45",
                             "r_elbow_flex+@r_shoulder_elev=90"])
    fit = ["BIClong", "BICshort", "BRA"]
    factors = {"BIClong": (1.04, 0.98), "BICshort": (0.96, 1.02), "BRA": (1.03, 0.97)}
    perturbed = dataclasses.replace(arm26, muscles=tuple(
        dataclasses.replace(m, optimal_fiber_length=m.optimal_fiber_length * factors[m.name][0],
                            tendon_slack_length=m.tendon_slack_length * factors[m.name][1],
                            max_isometric_force=m.max_isometric_force * 1.05)
        if m.name in factors else m for m in arm26.muscles))
    # arm26's own biceps shorten below 0.5 l_o at full flexion, so the limits are lifted here
    result = calibrate(perturbed, curves, fit, fiber_length_limits=(0.0, 10.0))
    assert result.success
    truth = {(m.name, p): getattr(m, p) for m in arm26.muscles for p in
             ("optimal_fiber_length", "tendon_slack_length", "max_isometric_force")}
    expected = [truth[(m, p)] for m, p in zip(result.parameters.muscle, result.parameters.parameter,
                                              strict=True)]
    # measured 5e-13 and 1.4e-12 N m: least_squares stops at xtol = ftol = 1e-12, along a path
    # that another BLAS may change, so a margin over the measured values
    np.testing.assert_allclose(result.parameters.fitted, expected, rtol=1e-10)
    assert (result.errors.rms_after_Nm < 1e-10).all() and (result.errors.rms_before_Nm > 1).all()


def test_parse_protocol(arm26):
    p = parse_protocol("r_elbow_flex-@r_shoulder_elev=30", arm26, {})
    assert (p.coordinate, p.direction, p.sweep, p.fixed_deg) == (
        "r_elbow_flex", -1, "r_elbow_flex", {"r_shoulder_elev": 30.0})
    with pytest.raises(InputError, match="not a built-in protocol"):
        parse_protocol("elbow_up", arm26, {})


@pytest.mark.parametrize("text,message", [
    ("protocol,angle_deg\nr_elbow_flex+,10\n", r"missing column\(s\) \['torque_Nm'\]"),
    ("protocol,angle_deg,torque_Nm\nr_elbow_flex+,10,5\nr_elbow_flex+,20,lots\n",
     r"row 3, column 'torque_Nm': 'lots' is not a number"),
    ("protocol,angle_deg,torque_Nm\nr_elbow_flex+,10,5\nr_elbow_flex+,200,5\n",
     r"row 3, column 'angle_deg': 200 deg is outside r_elbow_flex's range"),
    ("protocol,angle_deg,torque_Nm\nreach_up,10,5\n", "not a built-in protocol"),
])
def test_bad_torque_files_name_file_row_and_column(arm26, tmp_path, text, message):
    path = tmp_path / "torques.csv"
    path.write_text(text)
    with pytest.raises(InputError, match=message) as err:
        read_torque_curves(path, arm26, {})
    assert "torques.csv" in str(err.value)


def test_unknown_muscle(arm26):
    with pytest.raises(InputError, match="unknown"):
        calibrate(arm26, [], ["deltoid"])
