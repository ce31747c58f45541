"""`brachium demo`: runs offline on the built-in model and writes what it says."""

import numpy as np
import pandas as pd
from typer.testing import CliRunner

from brachium.cli.main import app


def test_demo_writes_figures_tables_and_summary(tmp_path):
    result = CliRunner().invoke(app, ["demo", "--output", str(tmp_path)])
    assert result.exit_code == 0, result.output
    assert "[4/4]" in result.output
    for name in ("moment_arms_elbow_flexion", "moment_arms_pro_sup", "torque_angle_protocols",
                 "fiber_length_ranges"):
        assert (tmp_path / f"{name}.csv").stat().st_size > 0
        assert (tmp_path / f"{name}.png").stat().st_size > 20_000
    protocols = pd.read_csv(tmp_path / "torque_angle_protocols.csv")
    assert protocols.protocol.nunique() == 8
    assert np.isfinite(protocols.moment_Nm).all()
    flexion = protocols[protocols.protocol == "flexion_supinated"].moment_Nm
    assert 20 < flexion.max() < 150                       # N m, a human elbow
    ranges = pd.read_csv(tmp_path / "fiber_length_ranges.csv")
    assert ranges.min_normalized_fiber_length.min() >= 0.5
    assert ranges.max_normalized_fiber_length.max() <= 1.5
    summary = (tmp_path / "summary.txt").read_text()
    assert "flexion_supinated: peak" in summary and "files:" in summary
    assert "Solve_Succeeded" in summary
    for name in ("states.sto", "controls.sto", "forces.sto", "summary.csv", "ballistic.png"):
        assert (tmp_path / "ballistic" / name).stat().st_size > 0
