"""MoBL-ARMS's 14 CoordinateLimitForces against OpenSim 4.6's ``calcLimitForce`` (live): values
across both limits and their transitions, at random speeds."""

import subprocess
import warnings
from pathlib import Path

import numpy as np

import brachium
from brachium.limit_force import limit_force

WORKER = Path(__file__).resolve().parents[2] / "bench" / "opensim_limit_force_worker.py"


def test_limit_forces_match_opensim(reference, opensim_python, tmp_path):
    path = reference / "models" / "MOBL_ARMS_41.osim"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = brachium.load_model(path)
    forces = model.limit_forces
    assert len(forces) == 14
    rng = np.random.default_rng(4)
    lo = np.array([f.lower_limit - 1.5 * min(f.transition, 1.0) for f in forces])
    hi = np.array([f.upper_limit + 1.5 * min(f.transition, 1.0) for f in forces])
    q = lo + (hi - lo) * rng.random((300, len(forces)))
    qdot = rng.normal(0.0, 3.0, q.shape)
    np.savez(tmp_path / "values.npz", q=q, qdot=qdot)
    subprocess.run([opensim_python, str(WORKER), str(path), str(tmp_path / "values.npz"),
                    str(tmp_path / "out.npz")], check=True, capture_output=True)
    theirs = np.load(tmp_path / "out.npz")
    assert list(theirs["names"]) == [f.name for f in forces]
    ours = np.column_stack([limit_force(f, q[:, j], qdot[:, j]) for j, f in enumerate(forces)])
    scale = np.maximum(np.abs(theirs["force"]), 1.0)
    # measured 1.1e-11 N of 27,673 N (4e-16 relative: roundoff of the same formula)
    assert np.abs(ours - theirs["force"]).max() < 1e-14 * scale.max()
    stiff = [j for j, f in enumerate(forces) if f.upper_stiffness > 1.0]
    assert len(stiff) == 7 and (np.abs(theirs["force"][:, stiff]).max(axis=0) > 10.0).all()


def test_generalized_forces_sum_per_coordinate():
    from brachium.model import CoordinateLimitForce

    model = brachium.load_model("ejc")
    limit = CoordinateLimitForce("stop", "elbow_flexion", upper_stiffness=10.0, upper_limit=2.0,
                                 lower_stiffness=5.0, lower_limit=0.2, damping=0.0,
                                 transition=0.1)
    import dataclasses

    model = dataclasses.replace(model, limit_forces=(limit, limit))
    q = np.array([[2.5, 0.0], [1.0, 0.0], [0.0, 0.0]])
    tau = brachium.coordinate_limit_forces(model, q)
    np.testing.assert_allclose(tau[:, 1], 0.0)
    np.testing.assert_allclose(tau[:, 0], 2 * np.array([-10.0 * 0.5, 0.0, 5.0 * 0.2]))
