"""The arm26 elbow minimum-time problem (shoulder fixed, rest at 0.1 rad to rest at 1.6 rad) in
brachium and in OpenSim Moco 4.6 with the same formulation (bench/ballistic.py states it; Moco
in bench/moco_min_time_worker.py, its own process): the final times agree within 0.3 % (measured 0.06 %).

With compliant tendons Moco takes about 20 minutes, so its answer is a golden file
(golden/moco_min_time_compliant.json, made by golden/make_moco_min_time_compliant.py). Moco's
state is the normalised tendon force, ours the fibre length; at 40 intervals the final times
differ by 0.53 %, and ours approaches Moco's as the mesh is refined (0.125238, 0.124925,
0.124703 s at 40, 80, 160 intervals; Moco 0.124909, 0.124578 s at 20, 40)."""

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "bench"))

import json as _json  # noqa: E402

import numpy as np  # noqa: E402
from ballistic import arm26_problem  # noqa: E402

from brachium.optimal_control import solve  # noqa: E402


def test_final_time_matches_moco(arm26, reference, opensim_python, tmp_path, measured):
    done = subprocess.run([opensim_python, str(REPO / "bench" / "moco_min_time_worker.py"),
                           "--model", str(reference / "models" / "arm26.osim"),
                           "--intervals", "40", "--out", str(tmp_path / "moco.csv")],
                          capture_output=True, text=True, check=True, cwd=tmp_path)
    moco = json.loads(done.stdout.strip().splitlines()[-1])
    assert moco["status"] == "Solve_Succeeded"
    problem = arm26_problem(arm26, 40)
    coarse = solve(replace(problem, nodes=10, scheme="trapezoidal"))
    ours = solve(problem, coarse)
    assert ours.success
    assert abs(ours.final_time / moco["final_time"] - 1) < 3e-3        # measured 6e-4
    measured("arm26: minimum-time elbow flexion, final time (rigid tendons, 40 intervals)",
             f"{abs(ours.final_time / moco['final_time'] - 1):.1e} relative",
             oracle="OpenSim Moco 4.6 on the same problem, run live", tolerance="3e-3")
    last = ours.states.iloc[-1]
    # measured 0: bounds, which IPOPT keeps exactly
    assert abs(last["r_elbow_flex"] - 1.6) < 1e-12 and abs(last["r_elbow_flex_u"]) < 1e-12


def test_compliant_tendons_match_moco_golden(arm26):
    moco = _json.loads((Path(__file__).parent / "golden" / "moco_min_time_compliant.json")
                       .read_text())
    problem = arm26_problem(arm26, 40, compliant=True)
    ours = solve(problem)
    assert ours.success
    assert abs(ours.final_time / moco["final_time"] - 1) < 0.01         # measured 5.3e-3
    last, forces = ours.states.iloc[-1], ours.forces.iloc[-1]
    for muscle in problem.model.muscles:
        theirs = moco["end"][muscle.name]
        # measured up to 2.5e-5 m (BIClong), 1.7e-3 (BRA), 4.3e-3 (TRIlat): the two meshes
        assert abs(last[f"{muscle.name}.fiber_length"] - theirs["fiber_length"]) < 1e-4
        assert abs(last[f"{muscle.name}.activation"] - theirs["activation"]) < 0.01
        tendon = forces[muscle.name] / muscle.max_isometric_force
        assert abs(tendon - theirs["normalized_tendon_force"]) < 0.01
    start = np.array([ours.states.iloc[0][f"{m}.fiber_length"] for m in arm26.muscle_names])
    theirs = np.array([moco["start"][m]["fiber_length"] for m in arm26.muscle_names])
    assert np.abs(start - theirs).max() < 1e-3          # measured 0.76 mm (BIClong)
