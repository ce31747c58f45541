"""Cross-check against OpenSim 4.6 run live (in a worker process) at random arm26 postures,
beyond the grid of the stored oracles.

Muscles without ellipsoid wraps must agree to 1e-6 m everywhere. With ellipsoid wraps (TRIlong,
BIClong) OpenSim's wrapping is known to fail at some postures (a far-side wrap of the humeral head,
or a reported length that is not the length of its own path): those are detected as OpenSim
reporting a path longer than ours by more than 1 mm, counted, and must stay rare.

Known gap (measured, seed 11, 300 postures): elsewhere 221 of 229 TRIlong and 299 of 300 BIClong
postures agree to 0.05 mm; the rest differ by up to 0.27 mm (TRIlong, shoulder 63-70 deg, where
OpenSim iterates its wrap passes beyond our two) and 0.06 mm (BIClong). The test holds that state:
at least 95 % within 0.05 mm, all within 0.3 mm. The 81-posture oracle grid meets 0.05 mm.
"""

import subprocess
from pathlib import Path

import numpy as np

import brachium

WORKER = Path(__file__).resolve().parents[2] / "bench" / "opensim_geometry_worker.py"
STRAIGHT_OR_CYLINDER = ["TRIlat", "TRImed", "BICshort", "BRA"]
ELLIPSOID = ["TRIlong", "BIClong"]
FAULT = 1e-3          # m: OpenSim longer than us by this much = OpenSim wrap failure
AGREE = 0.05e-3       # m
AGREE_SHARE = 0.95    # known gap, see the module docstring
WORST = 0.3e-3        # m, known gap


def test_random_postures_against_live_opensim(arm26, reference, opensim_python, tmp_path):
    lo, hi = np.array([c.range for c in arm26.coordinates]).T
    q = lo + (hi - lo) * np.random.default_rng(11).random((300, 2))
    np.save(tmp_path / "q.npy", q)
    subprocess.run([opensim_python, str(WORKER), str(reference / "models" / "arm26.osim"),
                    str(tmp_path / "q.npy"), str(tmp_path / "out.npy")], check=True,
                   capture_output=True)
    theirs = np.load(tmp_path / "out.npy")[:, :, 0]
    ours = brachium.muscle_tendon_lengths(arm26, q)
    index = {n: i for i, n in enumerate(arm26.muscle_names)}
    for name in STRAIGHT_OR_CYLINDER:
        np.testing.assert_allclose(ours[:, index[name]], theirs[:, index[name]], atol=1e-6,
                                   err_msg=name)
    for name in ELLIPSOID:
        diff = theirs[:, index[name]] - ours[:, index[name]]
        fault = diff > FAULT
        assert fault.mean() < 0.25, f"{name}: OpenSim differs at {fault.mean():.0%} of postures"
        sane = np.abs(diff[~fault])
        assert (sane < AGREE).mean() >= AGREE_SHARE, f"{name}: {(sane < AGREE).mean():.1%} agree"
        assert sane.max() < WORST, f"{name}: {sane.max() * 1e3:.3f} mm off where OpenSim is sane"
