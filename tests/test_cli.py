"""The brachium command: each subcommand writes what it says, errors exit non-zero."""

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from brachium.cli.main import app

runner = CliRunner()


def test_info(arm26, reference):
    result = runner.invoke(app, ["info", str(reference / "models" / "arm26.osim")])
    assert result.exit_code == 0, result.output
    assert "r_elbow_flex" in result.output and "BIClong" in result.output
    assert "6 muscles" in result.output


def test_moment_arms_sweep_writes_csv_and_plot(reference, tmp_path):
    out, png = tmp_path / "ma.csv", tmp_path / "ma.png"
    result = runner.invoke(app, [
        "moment-arms", str(reference / "models" / "arm26.osim"), "--coordinate", "r_elbow_flex",
        "--from", "0", "--to", "130", "--step", "10", "--set", "r_shoulder_elev=45",
        "--output", str(out), "--plot", str(png)])
    assert result.exit_code == 0, result.output
    table = pd.read_csv(out)
    assert len(table) == 14
    np.testing.assert_allclose(table.r_shoulder_elev_deg, 45.0)
    assert (table.BRA_moment_arm_r_elbow_flex_mm > 0).all()
    assert png.stat().st_size > 10_000


def test_moment_arms_from_postures_file(reference, tmp_path):
    postures = tmp_path / "p.csv"
    pd.DataFrame({"r_shoulder_elev_deg": [0, 90], "r_elbow_flex_deg": [30, 60]}).to_csv(postures)
    postures.write_text(pd.read_csv(postures, index_col=0).to_csv(index=False))
    out = tmp_path / "ma.csv"
    result = runner.invoke(app, ["moment-arms", str(reference / "models" / "arm26.osim"),
                                 "--postures", str(postures), "--output", str(out)])
    assert result.exit_code == 0, result.output
    assert list(pd.read_csv(out).r_elbow_flex_deg) == [30, 60]


def test_strength_writes_group_curves(reference, tmp_path):
    out = tmp_path / "s.csv"
    result = runner.invoke(app, [
        "strength", str(reference / "models" / "arm26.osim"), "--coordinate", "r_elbow_flex",
        "--from", "0", "--to", "130", "--step", "5", "--output", str(out),
        "--plot", str(tmp_path / "s.png")])
    assert result.exit_code == 0, result.output
    table = pd.read_csv(out)
    assert table.flexors_moment.max() == pytest.approx(66.65, rel=5e-3)
    assert table.extensors_moment.min() == pytest.approx(-42.83, rel=5e-3)


def test_bad_model_path_exits_with_message(tmp_path):
    result = runner.invoke(app, ["info", str(tmp_path / "missing.osim")])
    assert result.exit_code == 2
    assert "no such model file" in result.output


def test_bad_postures_file_names_row(reference, tmp_path):
    postures = tmp_path / "p.csv"
    postures.write_text("r_elbow_flex_deg\n30\nabc\n")
    result = runner.invoke(app, ["moment-arms", str(reference / "models" / "arm26.osim"),
                                 "--postures", str(postures)])
    assert result.exit_code == 2
    assert "row 3" in result.output


def test_calibrate_command_on_ejc(tmp_path):
    import brachium
    from brachium.analysis.protocols import run_protocol

    ejc = brachium.load_model("ejc")
    protocol = brachium.PROTOCOLS["ejc"]["flexion_supinated"]
    measured = 1.1 * run_protocol(ejc, protocol).moment          # a 10 % stronger subject
    data = tmp_path / "torques.csv"
    pd.DataFrame({"protocol": protocol.name, "angle_deg": protocol.angles_deg,
                  "torque_Nm": measured}).to_csv(data, index=False)
    result = runner.invoke(app, ["calibrate", "ejc", str(data), "--muscles", "BIC,BRA,BRD,PRT",
                                 "--output", str(tmp_path / "fit")])
    assert result.exit_code == 0, result.output
    errors = pd.read_csv(tmp_path / "fit" / "errors.csv")
    assert errors.rms_after_Nm.iloc[0] < 0.05 * errors.rms_before_Nm.iloc[0]
    assert (tmp_path / "fit" / "calibration.png").stat().st_size > 10_000
    fitted = pd.read_csv(tmp_path / "fit" / "fitted_parameters.csv")
    force = fitted[fitted.parameter == "max_isometric_force"]
    np.testing.assert_allclose(force.fitted / force.initial, 1.1, rtol=0.02)


def test_calibrate_command_reports_bad_file(tmp_path):
    data = tmp_path / "torques.csv"
    data.write_text("protocol,angle\nflexion_supinated,10\n")
    result = runner.invoke(app, ["calibrate", "ejc", str(data), "--muscles", "BIC"])
    assert result.exit_code == 2
    assert "missing column(s)" in result.output and "torques.csv" in result.output


def test_strength_by_protocol_name(tmp_path):
    import brachium
    from brachium.analysis.protocols import run_protocol

    out = tmp_path / "s.csv"
    result = runner.invoke(app, ["strength", "ejc", "--protocol", "supination_vs_elbow_flexion",
                                 "--output", str(out), "--plot", str(tmp_path / "s.png")])
    assert result.exit_code == 0, result.output
    expected = run_protocol(brachium.load_model("ejc"),
                            brachium.PROTOCOLS["holzbaur"]["supination_vs_elbow_flexion"])
    np.testing.assert_allclose(pd.read_csv(out).moment_Nm, expected.moment)
    assert "peak -10.84 N m at elbow_flexion 92 deg" in result.output
    assert (tmp_path / "s.png").stat().st_size > 10_000


def test_strength_unknown_protocol_lists_available():
    result = runner.invoke(app, ["strength", "ejc", "--protocol", "wrist_flexion"])
    assert result.exit_code == 2
    assert "model 'ejc' has no coordinate 'flexion'" in result.output
    assert "flexion_supinated" in result.output and "elbow_flexion" in result.output
    result = runner.invoke(app, ["strength", "ejc"])
    assert result.exit_code == 2 and "--coordinate (a sweep) or --protocol NAME" in result.output


def test_report_holzbaur(tmp_path):
    result = runner.invoke(app, ["report", "holzbaur", "ejc", "--out", str(tmp_path / "hz")])
    assert result.exit_code == 0, result.output
    assert "wrote" in result.output and "report.md" in result.output
    assert "not available for this model (reasons in report.md): shoulder_flexion" in \
        result.output
    table = pd.read_csv(tmp_path / "hz" / "model_vs_paper.csv")
    assert "elbow flexion peak moment" in set(table.quantity)


def test_report_unknown_name_lists_reports():
    result = runner.invoke(app, ["report", "delp1990", "ejc"])
    assert result.exit_code == 2
    assert "unknown report 'delp1990'; available: holzbaur" in result.output


def test_version_is_the_installed_one():
    import importlib.metadata

    import brachium

    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0
    assert result.output.strip() == f"brachium {brachium.__version__}"
    assert brachium.__version__ == importlib.metadata.version("brachium")
