"""One result contract: every result object has ``success``, ``message``, ``to_dataframe()`` and
``write(folder)``, and what it writes is what it holds (tables read back equal, summary.json
says the same success and message)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

import brachium
from brachium.io import read_storage
from brachium.results import Result

from .test_dynamics import pendulum


def _strength():
    ejc = brachium.load_model("ejc")
    q = np.radians(np.column_stack([np.arange(0, 140, 20), np.zeros(7)]))
    return brachium.max_isometric_moment(ejc, q, "elbow_flexion")


def _protocol():
    return brachium.run_protocol(brachium.load_model("ejc"),
                                 brachium.PROTOCOLS["ejc"]["flexion_supinated"])


def _simulation():
    return brachium.simulate(pendulum(), lambda t: np.zeros(0), t_end=0.2,
                             initial=dict(q=[0.5, 0.2], qdot=[0.0, 0.0]))


def _inverse_kinematics(reference):
    model = brachium.load_model(reference / "models" / "arm26.osim")
    markers = brachium.io.read_trc(reference / "arm26" / "InverseKinematics" /
                                   "arm26_elbow_flex.trc")
    return brachium.inverse_kinematics(model, markers.iloc[:12])


def _static_optimization(reference):
    model = brachium.load_model(reference / "models" / "arm26.osim")
    return brachium.static_optimization(model, reference / "arm26" / "OutputReference" /
                                        "InverseKinematics" / "arm26_InverseKinematics.mot")


def _calibration():
    ejc = brachium.load_model("ejc")
    protocol = brachium.PROTOCOLS["ejc"]["flexion_supinated"]
    measured = brachium.run_protocol(ejc, protocol)
    curves = [brachium.TorqueCurve(protocol, measured.angles_deg, 1.1 * measured.moment)]
    return brachium.calibrate(ejc, curves, ["BRA"], bounds=0.3)


def _solution():
    from brachium.optimal_control.minimum_time import minimum_time

    return minimum_time(brachium.load_model("ejc"), {"elbow_flexion": 0.3, "pro_sup": 0.0},
                        {"elbow_flexion": 0.8, "pro_sup": 0.0}, nodes=6)


MAKERS = {"IsometricStrength": _strength, "ProtocolResult": _protocol,
          "SimulationResult": _simulation, "CalibrationResult": _calibration,
          "Solution": _solution, "InverseKinematicsResult": _inverse_kinematics,
          "StaticOptimizationResult": _static_optimization}
NEEDS_REFERENCE = {"InverseKinematicsResult", "StaticOptimizationResult"}


@pytest.mark.parametrize("kind", MAKERS)
def test_every_result_keeps_the_contract(kind, tmp_path, request):
    make = MAKERS[kind]
    result = make(request.getfixturevalue("reference")) if kind in NEEDS_REFERENCE else make()
    assert type(result).__name__ == kind and isinstance(result, Result)
    assert isinstance(result.success, bool) and result.success, result.message
    assert isinstance(result.message, str) and result.message
    table = result.to_dataframe()
    assert isinstance(table, pd.DataFrame) and len(table) > 0
    written = result.write(tmp_path / "out")
    assert all(path.is_file() and path.parent.is_relative_to(tmp_path / "out") for path in written)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["success"] is True and summary["message"] == result.message
    for name, expected in result.tables().items():
        if (tmp_path / "out" / f"{name}.sto").is_file():
            back = read_storage(tmp_path / "out" / f"{name}.sto")
            np.testing.assert_allclose(back.to_numpy(float), expected.to_numpy(float),
                                       rtol=1e-9, atol=1e-12)    # written with 10 digits
        else:
            assert (tmp_path / "out" / f"{name}.csv").is_file()


def test_a_failed_result_says_so_in_its_summary(tmp_path):
    """A simulation that stops early: success False, and the same in summary.json."""
    result = brachium.simulate(pendulum(), lambda t: np.array([1e8 if t > 0.05 else 0.0]),
                               t_end=0.2, initial=dict(q=[0.5, 0.2], qdot=[0.0, 0.0]),
                               reserves={"motor": ("theta1", 2.0)}, rtol=1e-10, atol=1e-12)
    assert not result.success
    result.write(tmp_path / "out")
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary == {"success": False, "message": result.message}


def test_holzbaur_report_keeps_the_contract(tmp_path):
    from brachium.analysis.holzbaur_report import write_holzbaur_report

    report = write_holzbaur_report("ejc", tmp_path / "hz")
    assert report.success and isinstance(report.to_dataframe(), pd.DataFrame)
    copied = report.write(tmp_path / "copy")
    assert sorted(p.name for p in copied) == sorted(p.name for p in report.files)
    assert report.write(tmp_path / "hz") == report.files          # already there
