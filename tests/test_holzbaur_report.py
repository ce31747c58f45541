"""The seed-002 report folder: every file written (atomically), the tables it holds, OpenSim's
values beside the model's when given."""

import numpy as np
import pandas as pd
import pytest

import brachium
from brachium.analysis import holzbaur as hz
from brachium.analysis.holzbaur_report import (
    OpenSimValues,
    without_muscles,
    write_holzbaur_report,
)
from brachium.errors import ModelError
from brachium.io.atomic import MANIFEST

FILES = {"moment_arms.csv", "strength_elbow_flexion.csv", "strength_elbow_extension.csv",
         "strength_forearm_pronation.csv", "strength_forearm_supination.csv",
         "coupling_supination_vs_elbow_flexion.csv", "strength_curves.csv", "model_vs_paper.csv",
         "paper_trends.csv", "table1_vs_model.csv", "moment_arms.png", "strength.png",
         "coupling.png", "report.md"}


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    return write_holzbaur_report("ejc", tmp_path_factory.mktemp("hz"))


def test_every_file_and_nothing_else(report):
    listed = {p.name for p in report.folder.iterdir()} - {MANIFEST}  # the run's own file list
    assert listed == FILES                                             # no temporary files
    assert (report.folder / MANIFEST).is_file()
    assert {p.name for p in report.files} == FILES
    for png in ("moment_arms.png", "strength.png", "coupling.png"):
        assert (report.folder / png).stat().st_size > 20_000
    assert report.success, report.message


def test_tables_hold_the_model_values(report):
    ejc = brachium.load_model("ejc")
    flexion = brachium.run_protocol(ejc, hz.protocols_by_name()["elbow_flexion"])
    table = pd.read_csv(report.folder / "model_vs_paper.csv").set_index("quantity")
    assert table.loc["elbow flexion peak moment", "model"] == pytest.approx(flexion.moment.max())
    assert table.loc["elbow flexion peak moment", "paper"] == 103.0
    wide = pd.read_csv(report.folder / "strength_elbow_flexion.csv")
    np.testing.assert_allclose(wide.moment_Nm, flexion.moment)
    curves = pd.read_csv(report.folder / "strength_curves.csv")
    assert set(curves.protocol) == set(hz.available_protocols(ejc)[0])
    arms = pd.read_csv(report.folder / "moment_arms.csv")
    assert set(arms.action) == {"elbow flexion", "forearm pronation"}


def test_report_lists_files_and_what_is_not_available(report):
    text = (report.folder / "report.md").read_text()
    assert "Holzbaur KRS, Murray WM, Delp SL (2005)" in text
    for name in FILES:
        assert f"`{name}`" in text
    assert "`index_mcp_passive`: model 'ejc' has no coordinate 'MCP2_flex'" in text
    assert "| elbow flexion peak moment | N m | 103 | 77 |" in text
    assert report.unavailable["wrist_flexion"] == "model 'ejc' has no coordinate 'flexion'"


def test_opensim_values_add_columns(report, tmp_path):
    curves = pd.read_csv(report.folder / "strength_curves.csv")
    folder = tmp_path / "opensim"
    folder.mkdir()
    theirs = curves.assign(moment_Nm=0.9 * curves.moment_Nm, jumps="")
    theirs.loc[0, "jumps"] = "BRA"
    theirs.to_csv(folder / "curves.csv", index=False)
    arms = pd.read_csv(report.folder / "moment_arms.csv")
    arms.assign(moment_arm_mm=arms.moment_arm_mm + 0.5, jump=0)[
        ["posture", "coordinate", "muscle", "moment_arm_mm", "jump"]].to_csv(
        folder / "moment_arms.csv", index=False)
    again = write_holzbaur_report("ejc", tmp_path / "out", opensim=OpenSimValues.read(folder))
    table = again.comparison.set_index("quantity")
    row = table.loc["elbow extension peak moment"]
    assert row.opensim == pytest.approx(0.9 * row.model)
    assert "OpenSim skipped at 1 of 27 angles where its path jumps (BRA)" in table.loc[
        "elbow flexion peak moment", "note"]
    merged = pd.read_csv(tmp_path / "out" / "moment_arms.csv")
    np.testing.assert_allclose(merged.model_minus_opensim_mm, -0.5)
    assert "opensim_holds" in again.trends
    assert "| quantity | unit | paper | experiment | model | difference | relative_difference | "\
           "opensim | model_minus_opensim |" in (tmp_path / "out" / "report.md").read_text()


def test_excluding_muscles(tmp_path):
    ejc = brachium.load_model("ejc")
    assert without_muscles(ejc, ["ANC"]).muscle_names == [n for n in ejc.muscle_names
                                                          if n != "ANC"]
    with pytest.raises(ModelError, match=r"no muscle\(s\) \['XYZ'\]"):
        write_holzbaur_report(ejc, tmp_path, exclude=["XYZ"])


def test_excluded_muscles_are_named_in_the_report(tmp_path):
    report = write_holzbaur_report("ejc", tmp_path, exclude=["ANC"])
    assert "Muscles left out: ANC" in (tmp_path / "report.md").read_text()
    wide = pd.read_csv(tmp_path / "strength_elbow_extension.csv")
    assert "ANC_moment_Nm" not in wide and "TRI_moment_Nm" in wide
    assert report.success
