"""The protocol machinery against OpenSim 4.6 on arm26 (../shared/reference/opensim/
arm26_max_isometric.csv: shoulder 0, elbow 0:5:130 deg, activation 1, fibres equilibrated).

A flexion (extension) protocol sums the muscles whose moment arm is positive (negative) at each
posture. Oracle: OpenSim's tendon forces x -dL/dq of OpenSim's path lengths
(golden/arm26_path_lengths.csv, as in test_arm26_max_isometric.py), summed over the muscles
OpenSim's own moment arms put in that direction. Tolerance 0.5 % (the issue's group-moment
tolerance), and 1e-5 (measured 1.5e-6, extensors).
"""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from brachium.analysis.protocols import Protocol, run_protocol

GOLDEN = Path(__file__).with_name("golden") / "arm26_path_lengths.csv"
REL = 5e-3
MEASURED_REL = 1e-5


@pytest.fixture(scope="module")
def oracle(reference):
    forces = pd.read_csv(reference / "opensim" / "arm26_max_isometric.csv")
    arms = (pd.read_csv(GOLDEN).query("shoulder_deg == 0 and coord == 'r_elbow_flex'")
            .set_index(["elbow_deg", "muscle"]).minus_dL_dq_path_fd)
    return forces, arms


@pytest.mark.parametrize("direction", [+1, -1])
def test_protocol_sums_the_muscles_acting_in_its_direction(arm26, oracle, direction):
    forces, arms = oracle
    angles = forces.elbow_deg.to_numpy(float)
    protocol = Protocol("elbow", "r_elbow_flex", direction, "r_elbow_flex", tuple(angles),
                        {"r_shoulder_elev": 0.0})
    result = run_protocol(arm26, protocol)
    expected = np.zeros(len(angles))
    for muscle in arm26.muscle_names:
        r = np.array([arms[(a, muscle)] for a in angles])
        expected += np.where(direction * r > 0, forces[f"{muscle}_tendon_force"] * r, 0.0)
    np.testing.assert_allclose(result.moment, expected, rtol=REL)
    np.testing.assert_allclose(result.moment, expected, rtol=MEASURED_REL)
    summed = {n for j, n in enumerate(result.muscle_names) if result.muscle_moment[:, j].any()}
    assert summed == ({"BIClong", "BICshort", "BRA"} if direction > 0
                      else {"TRIlong", "TRIlat", "TRImed"})
    # the published peaks of this oracle (README): 66.65 N m at 85 deg, -42.83 N m at 35 deg
    k = int(np.argmax(direction * result.moment))
    assert (angles[k], result.moment[k]) == pytest.approx(
        (85, 66.65) if direction > 0 else (35, -42.83), rel=REL)
    assert k == int(np.argmax(direction * expected))
