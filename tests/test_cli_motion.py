"""``brachium ik``, ``id`` and ``forward`` on the arm26 tutorial files."""

import numpy as np
from typer.testing import CliRunner

from brachium.cli.main import app
from brachium.io.storage import read_storage

runner = CliRunner()


def test_ik_then_id(reference, tmp_path):
    model = str(reference / "models" / "arm26.osim")
    trc = reference / "arm26" / "InverseKinematics" / "arm26_elbow_flex.trc"
    result = runner.invoke(app, ["ik", model, str(trc), "--output", str(tmp_path / "ik.mot")])
    assert result.exit_code == 0, result.output
    assert "marker RMS error" in result.output
    motion = read_storage(tmp_path / "ik.mot")
    assert motion.attrs["in_degrees"] and len(motion) == 121
    assert (tmp_path / "ik_errors.csv").is_file()
    result = runner.invoke(app, ["id", model, str(tmp_path / "ik.mot"), "--output",
                                 str(tmp_path / "id.sto")])
    assert result.exit_code == 0, result.output
    ours = read_storage(tmp_path / "id.sto")
    theirs = read_storage(reference / "arm26" / "OutputReference" / "InverseDynamics"
                          / "FilteredResults" / "arm26_InverseDynamics.sto")
    assert np.sqrt(((ours.to_numpy() - theirs.to_numpy()) ** 2).mean()) < 1e-2


def test_forward_writes_states(reference, tmp_path):
    controls = (reference / "arm26" / "OutputReference" / "ForwardDynamics"
                / "PhysiologicalResults" / "arm26_controls.sto")
    result = runner.invoke(app, ["forward", str(reference / "models" / "arm26.osim"),
                                 str(controls), "--t-end", "0.2", "--output", str(tmp_path)])
    assert result.exit_code == 0, result.output
    states = read_storage(tmp_path / "states.sto")
    assert states.index[-1] == 0.2 and "BRA.fiber_length" in states.columns
    assert "BRA.tendon_force" in read_storage(tmp_path / "muscles.sto").columns


def test_bad_input_is_a_clear_error(reference, tmp_path):
    model = str(reference / "models" / "arm26.osim")
    bad = tmp_path / "bad.mot"
    bad.write_text("Coordinates\nendheader\ntime\telbow\n0\t1\n")
    result = runner.invoke(app, ["id", model, str(bad)])
    assert result.exit_code == 2
    assert "['elbow'] are not coordinates" in result.output
    result = runner.invoke(app, ["ik", model, str(bad)])
    assert result.exit_code == 2 and "not a .trc file" in result.output
