"""wrist.osim moment arms about its independent coordinates against central differences of
OpenSim 4.6's own lengths (re-assembled at accuracy 1e-12), at random postures; triples whose
stencil holds a jump or a conditional-point switch are left out and counted."""

import subprocess
from pathlib import Path

import numpy as np

import brachium
from tests.validation.test_mobl_geometry import JUMP, STEP, _conditional_switch

WORKER = Path(__file__).resolve().parents[2] / "bench" / "opensim_fd_worker.py"
INDEPENDENT = ("elbow_flexion", "pro_sup", "deviation", "flexion")
POSTURES = 60


def test_wrist_moment_arms_match_opensim_differences(reference, opensim_python, tmp_path,
                                                    measured):
    path = reference / "models" / "wrist.osim"
    model = brachium.load_model(path)
    lo = np.array([model.coordinate(n).range[0] for n in INDEPENDENT])
    hi = np.array([model.coordinate(n).range[1] for n in INDEPENDENT])
    picks = lo + (hi - lo) * np.random.default_rng(11).random((POSTURES, len(INDEPENDENT)))
    np.save(tmp_path / "p.npy", picks)
    (tmp_path / "names.txt").write_text(" ".join(INDEPENDENT))
    subprocess.run([opensim_python, str(WORKER), str(path), str(tmp_path / "p.npy"),
                    str(tmp_path / "names.txt"), str(tmp_path / "os.npz"), str(STEP)],
                   cwd=WORKER.parent, check=True, capture_output=True)
    osim = np.load(tmp_path / "os.npz")
    q = np.tile([c.default_value for c in model.coordinates], (POSTURES, 1))
    columns = [model.coordinate_index(n) for n in INDEPENDENT]
    q[:, columns] = picks
    lengths = brachium.muscle_tendon_lengths(model, q)
    arms = brachium.moment_arms(model, q)[:, :, columns]
    stencil = osim["stencil"]
    theirs = -(stencil[..., 1] - stencil[..., 0]) / (2 * STEP)
    jump = np.abs(stencil[..., 1] - 2 * osim["length"][..., None] + stencil[..., 0]) > JUMP
    switch = _conditional_switch(dict(model=model, q=q, columns=columns))
    used = ~jump & ~switch
    assert used.sum() >= 5900                       # measured: all 6,000 triples
    error = np.abs(arms - theirs)[used]
    print(f"wrist: {used.sum()} triples ({jump.sum()} jumps, {switch.sum()} switches left out); "
          f"{(error < 5e-4).mean():.3%} within 0.5 mm, largest {error.max() * 1e3:.3f} mm; "
          f"lengths within {np.abs(lengths - osim['length']).max() * 1e3:.5f} mm")
    assert np.abs(lengths - osim["length"]).max() < 1e-12          # measured 4e-14
    assert (error < 5e-4).mean() >= 0.99 and error.max() < 2e-3     # as MoBL-ARMS's targets
    # measured 3.0e-10 m: the difference quotient's own error at STEP = 1e-4 rad
    assert error.max() < 3e-9
    measured(f"wrist.osim: moment arms about its 4 coordinates ({used.sum():,} triples)",
             f"largest {error.max() * 1e3:.1e} mm", oracle="central differences of OpenSim "
             "4.6's lengths, run live", tolerance="99 % within 0.5 mm, all within 2 mm")
