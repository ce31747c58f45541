"""The arm26 elbow minimum-time problem (shoulder fixed, rest at 0.1 rad to rest at 1.6 rad) in
brachium and in OpenSim Moco 4.6 with the same formulation (bench/ballistic.py states it; Moco
in bench/moco_min_time_worker.py, its own process): the final times agree within 2 %."""

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "bench"))

from ballistic import arm26_problem  # noqa: E402

from brachium.optimal_control import solve  # noqa: E402


def test_final_time_matches_moco(arm26, reference, opensim_python, tmp_path):
    done = subprocess.run([opensim_python, str(REPO / "bench" / "moco_min_time_worker.py"),
                           "--model", str(reference / "models" / "arm26.osim"),
                           "--intervals", "40", "--out", str(tmp_path / "moco.csv")],
                          capture_output=True, text=True, check=True)
    moco = json.loads(done.stdout.strip().splitlines()[-1])
    assert moco["status"] == "Solve_Succeeded"
    problem = arm26_problem(arm26, 40)
    coarse = solve(replace(problem, nodes=10, scheme="trapezoidal"))
    ours = solve(problem, coarse)
    assert ours.success
    assert abs(ours.final_time / moco["final_time"] - 1) < 0.02        # measured 6e-4
    last = ours.states.iloc[-1]
    assert abs(last["r_elbow_flex"] - 1.6) < 1e-6 and abs(last["r_elbow_flex_u"]) < 1e-6
