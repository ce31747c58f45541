"""wrist.osim (Gonzalez, Buchanan & Delp 1997: splines, couplers, 54 conditional points, wraps)
against OpenSim 4.6 run live: every muscle-tendon length at random postures of the independent
coordinates, OpenSim assembling the coupled ones at accuracy 1e-12."""

import subprocess
from pathlib import Path

import numpy as np

import brachium

WORKER = Path(__file__).resolve().parents[2] / "bench" / "opensim_geometry_worker.py"
SWEPT = ("elbow_flexion", "pro_sup", "deviation", "flexion")
TOLERANCE = 1e-12       # m; measured 3.3e-14


def test_wrist_lengths_match_opensim(reference, opensim_python, tmp_path):
    path = reference / "models" / "wrist.osim"
    model = brachium.load_model(path)
    assert len(model.muscles) == 25
    q = np.tile([c.default_value for c in model.coordinates], (60, 1))
    rng = np.random.default_rng(8)
    for name in SWEPT:
        lo, hi = model.coordinate(name).range
        q[:, model.coordinate_index(name)] = lo + (hi - lo) * rng.random(len(q))
    np.save(tmp_path / "q.npy", q)
    subprocess.run([opensim_python, str(WORKER), str(path), str(tmp_path / "q.npy"),
                    str(tmp_path / "out.npy"), "--path-length"], check=True, capture_output=True)
    built = np.load(tmp_path / "out_path.npy")
    ours = brachium.muscle_tendon_lengths(model, q)
    error = np.abs(ours - built)
    worst = np.unravel_index(error.argmax(), error.shape)
    assert error.max() < TOLERANCE, (f"{model.muscle_names[worst[1]]}: {error.max() * 1e3:.4f} mm "
                                     f"at posture {worst[0]}")
