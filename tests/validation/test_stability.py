"""The glenohumeral stability cone as a constraint, on arm26's shoulder with a synthetic
glenoid (normal along the mean direction of the static-optimization shoulder reaction, radii
small enough that unconstrained static optimization leaves the cone at some frames)."""

import numpy as np
import pytest

from brachium.load_sharing.joint_reaction import reaction_terms
from brachium.load_sharing.stability import Glenoid
from brachium.load_sharing.static_optimization import static_optimization


@pytest.fixture(scope="module")
def setting(arm26, reference):
    motion = (reference / "arm26" / "OutputReference" / "InverseKinematics" /
              "arm26_InverseKinematics.mot")
    free = static_optimization(arm26, motion)
    base, per_force, _ = reaction_terms(arm26, "r_shoulder", free.states, "parent")
    force = base[:, 3:] + np.einsum("nkm,nm->nk", per_force[:, 3:],
                                    free.forces[arm26.muscle_names].to_numpy())
    normal = (force / np.linalg.norm(force, axis=1)[:, None]).mean(axis=0)
    glenoid = Glenoid("r_shoulder", tuple(normal), (0.0, 1.0, 0.0), a_is=0.010, a_pa=0.008,
                      depth=0.025)
    return motion, free, glenoid, force


def test_unconstrained_static_optimization_leaves_the_cone(setting):
    _, _, glenoid, force = setting
    ratio = glenoid.stability_ratio(force)
    assert (ratio < 0).sum() >= 1 and ratio.max() <= 1


def test_hard_cone_keeps_every_frame_inside(arm26, setting):
    motion, free, glenoid, _ = setting
    hard = static_optimization(arm26, motion, stability=glenoid)
    assert not hard.failures
    assert np.abs(hard.residuals.to_numpy()).max() < 1e-11          # measured 7.6e-15
    ratio = hard.stability_ratio.to_numpy()
    assert ratio.min() >= 0 and ratio.max() <= 1                    # measured min 0.0036
    assert np.abs(hard.forces - free.forces).to_numpy().max() > 1.0  # the cone changed forces
    reactions = hard.joint_reactions(arm26, ["r_shoulder"], expressed_in="parent")
    force = reactions[[f"r_shoulder_on_r_humerus_in_parent_f{a}" for a in "xyz"]].to_numpy()
    # every linearised plane; measured 8.9e-15 N (forces up to 100 N: roundoff)
    assert (force @ glenoid.cone_rows().T <= 1e-11).all()
    np.testing.assert_allclose(glenoid.stability_ratio(force), ratio, atol=1e-12)  # measured 0


def test_soft_cone_and_report_only(arm26, setting):
    motion, free, glenoid, _ = setting
    soft = static_optimization(arm26, motion, stability=glenoid, stability_mode="soft")
    assert not soft.failures and soft.stability_ratio.min() >= -1e-6
    report = static_optimization(arm26, motion, stability=glenoid, stability_mode="report")
    np.testing.assert_allclose(report.forces.to_numpy(), free.forces.to_numpy(),
                               atol=1e-11)                               # measured 1.1e-16 N
    assert report.stability_ratio.min() < 0


def test_stability_ratio_geometry():
    """SR is 1 along the normal, 0 on the rim, negative beyond it or when pulling away."""
    g = Glenoid("j", (0, 0, 1), (0, 1, 0), a_is=0.02, a_pa=0.01, depth=0.025)
    rim_is = np.array([0.0, -0.02 / 0.025, 1.0])      # line through d_IS = a_IS
    rim_pa = np.array([0.01 / 0.025, 0.0, 1.0])
    beyond = rim_is * [1, 2, 1]                          # twice as far off the normal
    ratio = g.stability_ratio(np.array([[0, 0, 1.0], rim_is, rim_pa, beyond, [0, 0, -1.0]]))
    np.testing.assert_allclose(ratio[:3], [1, 0, 0], atol=1e-12)
    assert ratio[3] < 0 and ratio[4] == -np.inf


MOBL_LOCKED = ["r_x", "r_y", "r_z", "t_x", "t_y", "t_z"]     # the thorax (massless, gimbal-locked)


def test_mobl_arm_elevation_stays_in_the_glenoid(mobl_model, reference):
    """MoBL-ARMS, synthetic 1 s arm elevation (shoulder elevation 30→90°, elbow 10→60°) with
    1 N·m reserves, the default glenoid: unconstrained SO aims the reaction off the glenoid,
    the hard cone keeps every frame inside with the muscles alone."""
    from brachium.io.storage import read_storage

    model = mobl_model.with_locked(MOBL_LOCKED)
    motion = read_storage(reference / "opensim" / "mobl_so" / "mobl_synthetic_motion.mot")
    reserves = dict.fromkeys(["elv_angle", "shoulder_elv", "shoulder_rot", "elbow_flexion",
                              "pro_sup", "deviation", "flexion"], 1.0)
    glenoid = Glenoid.from_tubercles(model)
    assert 0.02 < glenoid.depth < 0.05
    free = static_optimization(model, motion, reserves=reserves, stability=glenoid,
                               stability_mode="report")
    hard = static_optimization(model, motion, reserves=reserves, stability=glenoid)
    assert not free.failures and not hard.failures
    assert free.stability_ratio.min() < 0
    ratio = hard.stability_ratio.to_numpy()
    assert ratio.min() >= -1e-12 and ratio.max() <= 1               # measured -5e-15 .. 0.17
    assert np.abs(hard.residuals.to_numpy()).max() < 1e-11          # measured 2.7e-14
    reserve_columns = [c for c in hard.forces.columns if c.endswith("_reserve")]
    assert hard.forces[reserve_columns].abs().max().max() < 0.05    # N·m; measured 0.012
