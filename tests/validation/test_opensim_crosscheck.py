"""Cross-check against OpenSim 4.6 run live (in a worker process) at random arm26 postures,
beyond the grid of the stored oracles.

Muscles without ellipsoid wraps must agree to 1e-6 m everywhere (measured 3.3e-16 m, so checked
to 1e-12 m). With ellipsoid wraps (TRIlong,
BIClong) OpenSim's reported length is, at some postures, not the length of the path it has built
(its own points and surface arcs): those postures are detected (reported vs built differ by more
than 1 µm), counted, and there we compare with the built path. Everywhere lengths agree to
0.05 mm (measured 0.020 mm, TRIlong; 4.5e-4 mm, BIClong).
"""

import subprocess
from pathlib import Path

import numpy as np

import brachium

WORKER = Path(__file__).resolve().parents[2] / "bench" / "opensim_geometry_worker.py"
STRAIGHT_OR_CYLINDER = ["TRIlat", "TRImed", "BICshort", "BRA"]
ELLIPSOID = ["TRIlong", "BIClong"]
CONSISTENT = 1e-6     # m: OpenSim's reported length equals its built path
AGREE = 0.05e-3       # m


def test_random_postures_against_live_opensim(arm26, reference, opensim_python, tmp_path):
    lo, hi = np.array([c.range for c in arm26.coordinates]).T
    q = lo + (hi - lo) * np.random.default_rng(11).random((300, 2))
    np.save(tmp_path / "q.npy", q)
    subprocess.run([opensim_python, str(WORKER), str(reference / "models" / "arm26.osim"),
                    str(tmp_path / "q.npy"), str(tmp_path / "out.npy"), "--path-length"],
                   check=True, capture_output=True)
    reported = np.load(tmp_path / "out.npy")[:, :, 0]
    built = np.load(tmp_path / "out_path.npy")
    ours = brachium.muscle_tendon_lengths(arm26, q)
    index = {n: i for i, n in enumerate(arm26.muscle_names)}
    for name in STRAIGHT_OR_CYLINDER:
        np.testing.assert_allclose(ours[:, index[name]], reported[:, index[name]], atol=1e-12,
                                   err_msg=name)
    faults = np.abs(reported - built) > CONSISTENT
    # measured: TRIlong's reported length is off its own path at 79 of these 300 postures
    assert faults[:, index["TRIlong"]].sum() > 0
    assert not faults[:, [index[n] for n in STRAIGHT_OR_CYLINDER]].any()
    for name in ELLIPSOID:
        j = index[name]
        expected = np.where(faults[:, j], built[:, j], reported[:, j])
        error = np.abs(ours[:, j] - expected)
        assert error.max() < AGREE, (
            f"{name}: {error.max() * 1e3:.3f} mm off at shoulder, elbow "
            f"{np.degrees(q[error.argmax()]).round(1)} deg")
