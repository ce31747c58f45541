"""Seed 002's analyses on OpenSim's wrist model (wrist.osim: Gonzalez, Buchanan & Delp 1997, the
wrist of the Holzbaur lineage, with an index finger) against OpenSim 4.6 run live
(bench/opensim_holzbaur_worker.py) and the paper.

This is the model that has the index MCP joint (``MCP2_flex``), so the passive MCP protocols of
Figs. 6C and 7A run here. wrist.osim carries ECU twice (``ECU_pre-surgery`` and the transferred
``ECU_post-surgery``); the paper's intact wrist has one, so the paper comparison leaves the
transferred one out. Tolerances: totals within 0.05 % or 2e-3 N m of OpenSim at every angle
where OpenSim's paths have no jump (measured: 1.3e-4 relative, 7.4e-4 N m, wrist extension);
peaks within 0.5 % (measured 1.2e-3 relative for the intact wrist's extension peak).
"""

import json
import subprocess
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from brachium.analysis import holzbaur as hz
from brachium.analysis import holzbaur_comparison as hc
from brachium.analysis.holzbaur_report import OpenSimValues, without_muscles

WORKER = Path(__file__).resolve().parents[2] / "bench" / "opensim_holzbaur_worker.py"
REL, ABS = 5e-3, 0.01
CURVE_REL, CURVE_ABS = 5e-4, 2e-3


@pytest.fixture(scope="module")
def runs(wrist_model, reference, opensim_python, tmp_path_factory):
    work = tmp_path_factory.mktemp("holzbaur_wrist")
    available, unavailable = hz.available_protocols(wrist_model)
    (work / "request.json").write_text(json.dumps(hz.opensim_request(wrist_model, available)))
    subprocess.run([opensim_python, str(WORKER), str(reference / "models" / "wrist.osim"),
                    str(work / "request.json"), str(work / "opensim")], check=True,
                   capture_output=True)
    results = hz.strength_curves(wrist_model, available)
    return SimpleNamespace(model=wrist_model, available=available, unavailable=unavailable,
                           curves=hz.curves_table(results),
                           opensim=OpenSimValues.read(work / "opensim"))


def test_which_protocols_run(runs):
    assert {"index_mcp_passive", "index_mcp_passive_vs_wrist_flexion"} <= set(runs.available)
    assert set(runs.unavailable) == {p.name for p in hz.HOLZBAUR_PROTOCOLS
                                     if p.name.startswith("shoulder")}


def test_curves_match_opensim(runs):
    theirs = runs.opensim.curves
    for name in runs.available:
        rows = theirs[theirs.protocol == name]
        ours = runs.curves[runs.curves.protocol == name]
        clean = rows.jumps.isna().to_numpy()
        assert len(rows) >= 14 and clean.mean() > 0.6, name   # measured: 0.72 (wrist flexion) to 1
        np.testing.assert_allclose(ours.moment_Nm.to_numpy()[clean],
                                   rows.moment_Nm.to_numpy()[clean], rtol=REL, atol=ABS,
                                   err_msg=name)
        np.testing.assert_allclose(ours.moment_Nm.to_numpy()[clean],
                                   rows.moment_Nm.to_numpy()[clean], rtol=CURVE_REL,
                                   atol=CURVE_ABS, err_msg=name)


def test_passive_mcp_moments_match_opensim(runs):
    """Passive (activation 0) net moment at the index MCP: wrist.osim's extrinsic finger
    muscles are slack at neutral, so the moment is small (measured: at most 0.014 N m, at full
    wrist extension, and below 1e-7 N m over the MCP sweep); it grows with wrist extension as
    the paper says (Fig. 7A)."""
    name = "index_mcp_passive_vs_wrist_flexion"
    ours = runs.curves[runs.curves.protocol == name].moment_Nm.to_numpy()
    theirs = runs.opensim.curves[runs.opensim.curves.protocol == name].moment_Nm.to_numpy()
    np.testing.assert_allclose(ours, theirs, atol=1e-4)            # measured 7.3e-5
    # largest (and a flexion moment) at full wrist extension, -70 deg; OpenSim's value there
    # (measured 0.01356 against 0.01353 N m)
    assert ours.argmax() == 0 and ours[0] > 0
    assert ours[0] == pytest.approx(theirs[0], rel=5e-3)
    assert np.all(np.diff(ours[:9]) < 0)                            # extension raises it
    trends = hc.check_trends(runs.curves).set_index("claim").holds
    assert trends["passive index MCP flexion moment increases with wrist extension"] == 1.0


def test_paper_wrist_peaks(runs, reference, opensim_python, tmp_path):
    """Holzbaur et al. (2005): wrist flexion 10.7 and extension 7.3 N m (experiment 11 and 6.5).
    Intact wrist (one ECU), measured: 11.40 and 6.31 N m; OpenSim, asked for the same muscles,
    agrees."""
    intact = without_muscles(runs.model, ["ECU_post-surgery"])
    protocols = {n: runs.available[n] for n in ("wrist_flexion", "wrist_extension")}
    curves = hz.curves_table(hz.strength_curves(intact, protocols))
    (tmp_path / "request.json").write_text(json.dumps(hz.opensim_request(intact, protocols)))
    subprocess.run([opensim_python, str(WORKER), str(reference / "models" / "wrist.osim"),
                    str(tmp_path / "request.json"), str(tmp_path)], check=True,
                   capture_output=True)
    theirs = OpenSimValues.read(tmp_path).curves
    table = hc.compare_with_paper(curves, opensim=theirs).set_index("quantity")
    assert table.loc["wrist extension peak moment", "opensim"] == pytest.approx(
        table.loc["wrist extension peak moment", "model"], rel=REL)
    assert table.loc["wrist flexion peak moment", "model"] == pytest.approx(10.7, rel=0.1)
    assert table.loc["wrist extension peak moment", "model"] == pytest.approx(7.3, rel=0.2)
    assert 20 <= table.loc["wrist flexion peak angle", "model"] <= 40     # "between 20 and 40"
    # with the transferred ECU as well (wrist.osim as it is): stronger in extension than the
    # intact wrist, and as OpenSim computes it (measured 8.1632 against 8.1629 N m)
    both = hc.compare_with_paper(runs.curves, opensim=runs.opensim.curves).set_index("quantity")
    extension = both.loc["wrist extension peak moment"]
    assert extension.model > table.loc["wrist extension peak moment", "model"] + 1.0
    assert extension.model == pytest.approx(extension.opensim, rel=2e-4)


def test_wrist_trends_as_opensim(runs):
    """The paper's statements hold in brachium where they hold in OpenSim. The passive MCP
    moment over the MCP sweep is below 1e-7 N m, so it has no trend (left out)."""
    table = hc.check_trends(runs.curves, opensim=runs.opensim.curves).set_index("claim")
    assert np.isnan(table.loc["passive index MCP flexion moment increases with MCP extension",
                              "holds"])
    applicable = table.dropna(subset=["holds"])
    assert len(applicable) == 10
    np.testing.assert_array_equal(applicable.holds, applicable.opensim_holds)
