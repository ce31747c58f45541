"""Joint reaction loads on arm26 against OpenSim 4.6's JointReaction analysis on the same muscle
forces (``bench/opensim_joint_reaction_worker.py``, run in its own process).

OpenSim takes the accelerations from forward dynamics under the forces it is given, not from the
motion; with forces that solve the equations of motion the two agree. Where forces do not (some
muscles switched off below), we give our function the forward-dynamics accelerations too, so the
comparison is of the reaction computation alone.
"""

import dataclasses
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from brachium.analysis.geometry import evaluate_geometry
from brachium.compile import compile_model
from brachium.dynamics import compile_dynamics
from brachium.io.storage import write_storage
from brachium.load_sharing.static_optimization import static_optimization

WORKER = Path(__file__).resolve().parents[2] / "bench" / "opensim_joint_reaction_worker.py"
JOINTS = {"r_shoulder": "r_humerus", "r_elbow": "r_ulna_radius_hand"}


@pytest.fixture(scope="module")
def so(arm26, reference):
    return static_optimization(arm26, reference / "arm26" / "OutputReference" /
                               "InverseKinematics" / "arm26_InverseKinematics.mot",
                               cost="activation")


def _opensim(python, reference, forces, folder):
    sto = write_storage(forces, folder / "forces.sto", name="forces", in_degrees=False)
    out = folder / "reactions.csv"
    subprocess.run([python, str(WORKER), "--model", str(reference / "models" / "arm26.osim"),
                    "--motion", str(reference / "arm26" / "OutputReference" / "InverseKinematics"
                                    / "arm26_InverseKinematics.mot"),
                    "--forces", str(sto), "--joints", *JOINTS, "--out", str(out)],
                   check=True, capture_output=True)
    return pd.read_csv(out)


def _error(ours, theirs, joint, part):
    """Largest |difference| over frames relative to the largest magnitude (vector norms)."""
    columns = [f"{joint}_on_{JOINTS[joint]}_in_ground_{part}{a}" for a in "xyz"]
    a, b = ours[columns].to_numpy(), theirs[columns].to_numpy()
    return np.linalg.norm(a - b, axis=1).max() / np.linalg.norm(b, axis=1).max()


def test_reactions_of_static_optimization_forces(arm26, reference, so, opensim_python, tmp_path,
                                                measured):
    theirs = _opensim(opensim_python, reference, so.forces, tmp_path)
    ours = so.joint_reactions(arm26, list(JOINTS))
    assert len(theirs) == len(ours)
    assert _error(ours, theirs, "r_elbow", "f") < 0.01            # measured 0.39 %
    assert _error(ours, theirs, "r_elbow", "m") < 0.02            # 1.2 %
    measured("arm26 tutorial: elbow reaction force (static optimization's forces)",
             f"{_error(ours, theirs, 'r_elbow', 'f'):.2%} of its peak",
             oracle="OpenSim 4.6's JointReaction analysis on the same forces", tolerance="1 %")
    # At the shoulder OpenSim applies BIClong's wrapped path force off the gradient of its own
    # path length (its force-based moment arms are not -dL/dq, ``arm26_momentarm_fdcheck.csv``):
    assert _error(ours, theirs, "r_shoulder", "f") < 0.03         # 2.5 %; see the next test


def test_reactions_without_the_inconsistent_wrapped_muscles(arm26, reference, so,
                                                            opensim_python, tmp_path):
    forces = so.forces.copy()
    forces[["BIClong", "TRIlong"]] = 0.0
    theirs = _opensim(opensim_python, reference, forces, tmp_path)
    states = so.states
    arms = evaluate_geometry(compile_model(arm26), states.q)[1]
    tau = np.einsum("nmc,nm->nc", arms, forces[arm26.muscle_names].to_numpy())
    n = len(states.times)
    qddot = np.array(compile_dynamics(arm26).forward.map(n)(states.q.T, states.qdot.T, tau.T)).T
    falling = dataclasses.replace(so, states=dataclasses.replace(states, qddot=qddot))
    ours = falling.joint_reactions(arm26, list(JOINTS), forces=forces)
    assert _error(ours, theirs, "r_shoulder", "f") < 1e-3         # measured 3e-4
    assert _error(ours, theirs, "r_elbow", "f") < 0.01            # 0.57 %


def test_no_muscle_force_gives_the_weight_carried(arm26, so):
    """With the arm at rest and no muscle force the shoulder carries the whole arm's weight and
    the elbow the forearm's (the first frame is nearly static)."""
    zero = so.forces * 0.0
    first = so.joint_reactions(arm26, list(JOINTS), forces=zero).iloc[0]
    g = 9.80665
    masses = {b.name: b.mass for b in arm26.bodies}
    assert first["r_elbow_on_r_ulna_radius_hand_in_ground_fy"] == pytest.approx(
        masses["r_ulna_radius_hand"] * g, rel=2e-3)
    assert first["r_shoulder_on_r_humerus_in_ground_fy"] == pytest.approx(
        (masses["r_ulna_radius_hand"] + masses["r_humerus"]) * g, rel=1e-3)   # measured 1.9e-4
