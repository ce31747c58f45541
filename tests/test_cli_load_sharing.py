"""``brachium so`` on the arm26 tutorial motion: SLS, then EALS with two muscles' "EMG"."""

import json

import numpy as np
import pandas as pd
from typer.testing import CliRunner

from brachium.cli.main import app
from brachium.io.storage import read_storage, write_storage

runner = CliRunner()


def _paths(reference):
    model = str(reference / "models" / "arm26.osim")
    cmc = reference / "arm26" / "OutputReference" / "ComputedMuscleControl" / "Results"
    return model, cmc


def test_so_then_eals(reference, tmp_path):
    model, cmc = _paths(reference)
    motion = cmc / "arm26_Kinematics_q.sto"
    sls = runner.invoke(app, ["so", model, str(motion), "--joint", "r_elbow",
                              "--out", str(tmp_path / "sls")])
    assert sls.exit_code == 0, sls.output
    forces = read_storage(tmp_path / "sls" / "forces.sto")
    assert list(forces.columns) == ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"]
    assert (tmp_path / "sls" / "joint_reactions.png").is_file()
    assert json.loads((tmp_path / "sls" / "summary.json").read_text())["failed_frames"] == []
    emg = read_storage(cmc / "arm26_controls.sto")[["BIClong", "TRIlong"]]
    write_storage(emg, tmp_path / "emg.sto")
    write_storage(emg * 0 + 0.02, tmp_path / "sd.sto")
    glenoid = {"joint": "r_shoulder", "normal": [0.2, 0.9, 0.1], "superior": [1, 0, 0],
               "a_is": 0.01, "a_pa": 0.008, "depth": 0.025}
    (tmp_path / "glenoid.json").write_text(json.dumps(glenoid))
    eals = runner.invoke(app, ["so", model, str(motion), "--emg", str(tmp_path / "emg.sto"),
                               "--emg-sd", str(tmp_path / "sd.sto"), "--glenoid",
                               str(tmp_path / "glenoid.json"), "--stability", "report",
                               "--joint", "r_shoulder", "--out", str(tmp_path / "eals")])
    assert eals.exit_code == 0, eals.output
    assert "epsilon: 0.379" in eals.output
    summary = json.loads((tmp_path / "eals" / "summary.json").read_text())
    assert summary["largest_residual"] < 1e-8
    driven = read_storage(tmp_path / "eals" / "emg_forces.sto")
    both = read_storage(tmp_path / "eals" / "forces.sto")
    eps = summary["epsilon"]
    assert (np.abs(both["BIClong"] / driven["BIClong"] - 1) <= eps + 1e-6).all()
    for figure in ("forces.png", "joint_reactions.png", "stability_ratio.png"):
        assert (tmp_path / "eals" / figure).is_file()
    ratio = read_storage(tmp_path / "eals" / "stability_ratio.sto")["stability_ratio"]
    assert np.isfinite(ratio).all() and (ratio <= 1).all()


def test_so_reports_infeasible_frames(reference, tmp_path):
    model, cmc = _paths(reference)
    motion = cmc / "arm26_Kinematics_q.sto"
    emg = read_storage(cmc / "arm26_controls.sto")[["BIClong", "TRIlong"]]
    write_storage(emg, tmp_path / "emg.sto")
    run = runner.invoke(app, ["so", model, str(motion), "--emg", str(tmp_path / "emg.sto"),
                              "--epsilon", "0.01", "--out", str(tmp_path / "tight")])
    assert run.exit_code == 1
    assert "failed: frame" in run.output and "model too weak" in run.output
    diagnostics = pd.read_csv(tmp_path / "tight" / "diagnostics.csv")
    forces = read_storage(tmp_path / "tight" / "forces.sto")
    assert len(forces) == 961                              # every frame kept
    assert forces.isna().any(axis=1).sum() == (diagnostics.kind == "failure").sum() > 0
    write_storage(emg.rename(columns={"BIClong": "biceps"}), tmp_path / "bad.sto")
    bad = runner.invoke(app, ["so", model, str(motion), "--emg", str(tmp_path / "bad.sto"),
                              "--out", str(tmp_path / "bad")])
    assert bad.exit_code == 2 and "['biceps'] name no muscle" in bad.output
