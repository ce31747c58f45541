"""arm26 isometric strength against OpenSim 4.6 (../shared/reference/opensim/
arm26_max_isometric.csv: shoulder 0, elbow 0:5:130 deg, activation 1, fibres equilibrated).

Tolerances from the issue: tendon force 0.5 % (or 0.5 N), normalised fibre length 1e-3,
group moments 0.5 %. Each is kept, and checked again near what is measured: tendon forces to
4e-8 relative (BIClong), fibre lengths to 8e-8 (TRIlong), group moments to 7e-9 (flexors) and
1.5e-6 (extensors) of the oracle, the peaks to 6e-9 of OpenSim's unrounded sums.

OpenSim's group moments in that file use computeMomentArm, which departs from -dL/dq for BRA near
full extension (0.15 mm at 0 deg, while BRA wraps the TRI cylinder). The moment oracle here is
therefore OpenSim's tendon forces times -dL/dq of OpenSim's path lengths (golden file
golden/arm26_path_lengths.csv); OpenSim's own sums are checked where its moment arms are right.
"""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import brachium

FORCE_REL, FORCE_ABS = 5e-3, 0.5
FIBER_LENGTH_ABS = 1e-3
GROUP_REL = 5e-3
MEASURED_FORCE_REL, MEASURED_FIBER_LENGTH = 3e-7, 5e-7
MEASURED_FLEXORS_REL, MEASURED_EXTENSORS_REL, MEASURED_PEAK_REL = 5e-8, 1e-5, 5e-8
GOLDEN = Path(__file__).with_name("golden") / "arm26_path_lengths.csv"
FLEXORS = ["BIClong", "BICshort", "BRA"]
EXTENSORS = ["TRIlong", "TRIlat", "TRImed"]


@pytest.fixture(scope="module")
def oracle(reference):
    return pd.read_csv(reference / "opensim" / "arm26_max_isometric.csv")


@pytest.fixture(scope="module")
def strength(arm26, oracle):
    q = np.radians(oracle[["shoulder_deg", "elbow_deg"]].to_numpy(float))
    return brachium.max_isometric_moment(arm26, q, "r_elbow_flex",
                                         groups={"flexors": FLEXORS, "extensors": EXTENSORS})


def test_every_fibre_equilibrated(strength):
    assert strength.success, strength.message


@pytest.mark.parametrize("muscle", FLEXORS + EXTENSORS)
def test_tendon_force_and_fibre_length(arm26, strength, oracle, muscle, measured):
    j = arm26.muscle_names.index(muscle)
    expected = oracle[f"{muscle}_tendon_force"].to_numpy()
    allowed = np.maximum(FORCE_REL * np.abs(expected), FORCE_ABS)
    error = np.abs(strength.tendon_force[:, j] - expected)
    assert (error <= allowed).all(), f"{muscle}: worst {error.max():.3f} N"
    assert (error <= MEASURED_FORCE_REL * np.abs(expected) + 1e-6).all(), muscle
    measured(f"arm26 {muscle}: tendon force at isometric equilibrium, activation 1",
             f"{(error / np.abs(expected)).max():.1e} relative", oracle="OpenSim 4.6 "
             "(equilibrateMuscles)", tolerance="0.5 % or 0.5 N")
    lceN = strength.state.normalized_fiber_length[:, j]
    np.testing.assert_allclose(lceN, oracle[f"{muscle}_norm_fiber_length"], atol=FIBER_LENGTH_ABS)
    np.testing.assert_allclose(lceN, oracle[f"{muscle}_norm_fiber_length"],
                               atol=MEASURED_FIBER_LENGTH)


def _oracle_moment(oracle, group):
    """Σ OpenSim tendon force x OpenSim -dL/dq about the elbow (shoulder 0)."""
    fd = pd.read_csv(GOLDEN).query("shoulder_deg == 0 and coord == 'r_elbow_flex'")
    arm = fd.set_index(["elbow_deg", "muscle"]).minus_dL_dq_path_fd
    return sum(oracle[f"{m}_tendon_force"].to_numpy()
               * np.array([arm[(e, m)] for e in oracle.elbow_deg]) for m in group)


def test_group_moments(strength, oracle, measured):
    flex, ext = _oracle_moment(oracle, FLEXORS), _oracle_moment(oracle, EXTENSORS)
    worst = max(np.abs(strength.group_moment["flexors"] / flex - 1).max(),
                np.abs(strength.group_moment["extensors"] / ext - 1).max())
    measured("arm26: flexor and extensor maximum isometric moments, elbow 0–130°",
             f"{worst:.1e} relative", oracle="OpenSim 4.6's tendon forces × −dL/dq of its "
             "lengths", tolerance="0.5 %")
    np.testing.assert_allclose(strength.group_moment["flexors"], flex, rtol=GROUP_REL)
    np.testing.assert_allclose(strength.group_moment["extensors"], ext, rtol=GROUP_REL)
    np.testing.assert_allclose(strength.group_moment["flexors"], flex, rtol=MEASURED_FLEXORS_REL)
    np.testing.assert_allclose(strength.group_moment["extensors"], ext,
                               rtol=MEASURED_EXTENSORS_REL)
    # OpenSim's own sums agree too, except where computeMomentArm is off (BRA, full extension)
    reported = oracle.flexor_sum_moment_flexors_active.to_numpy()
    close = np.abs(strength.group_moment["flexors"] - reported) <= GROUP_REL * np.abs(reported)
    assert set(oracle.elbow_deg[~close]) <= {0.0}
    np.testing.assert_allclose(strength.group_moment["extensors"],
                               oracle.extensor_sum_moment_extensors_active, rtol=GROUP_REL)
    # the published peaks (README, OpenSim: 66.65 N m at 85 deg, -42.83 N m at 35 deg), and
    # OpenSim's own sums unrounded (its moment arms are right at these two angles)
    elbow = oracle.elbow_deg.to_numpy()
    assert elbow[strength.group_moment["flexors"].argmax()] == 85
    assert strength.group_moment["flexors"].max() == pytest.approx(66.65, rel=GROUP_REL)
    assert strength.group_moment["flexors"].max() == pytest.approx(reported.max(),
                                                                    rel=MEASURED_PEAK_REL)
    assert elbow[strength.group_moment["extensors"].argmin()] == 35
    assert strength.group_moment["extensors"].min() == pytest.approx(-42.83, rel=GROUP_REL)
    assert strength.group_moment["extensors"].min() == pytest.approx(
        oracle.extensor_sum_moment_extensors_active.min(), rel=MEASURED_PEAK_REL)
