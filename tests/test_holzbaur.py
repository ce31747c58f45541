"""Seed 002's analyses as library functions: protocols on any model with the paper's coordinate
names, moment arms at its postures, the published numbers, model-vs-paper and trend tables."""

import dataclasses

import numpy as np
import pandas as pd
import pytest

import brachium
from brachium.analysis import holzbaur as hz
from brachium.analysis import holzbaur_comparison as hc
from brachium.analysis.moment_arm_table import moment_arm_table
from brachium.analysis.protocols import run_protocol
from brachium.errors import ModelError

ELBOW_FOREARM = {"elbow_flexion", "elbow_extension", "forearm_pronation", "forearm_supination",
                 "supination_vs_elbow_flexion"}


@pytest.fixture(scope="module")
def ejc():
    return brachium.load_model("ejc")


@pytest.fixture(scope="module")
def ejc_curves(ejc):
    return hz.curves_table(hz.strength_curves(ejc))


def test_which_protocols_a_model_can_run(ejc, arm26):
    available, unavailable = hz.available_protocols(ejc)
    assert set(available) == ELBOW_FOREARM
    assert unavailable["index_mcp_passive"] == "model 'ejc' has no coordinate 'MCP2_flex'"
    assert unavailable["shoulder_flexion"] == "model 'ejc' has no coordinate 'shoulder_elv'"
    assert hz.available_protocols(arm26)[0] == {}


def test_paper_postures_and_signs():
    p = hz.protocols_by_name()
    assert (p["shoulder_flexion"].fixed_deg, p["shoulder_abduction"].fixed_deg) == (
        {"elv_angle": 90.0, "elbow_flexion": 60.0}, {"elv_angle": 0.0, "elbow_flexion": 60.0})
    assert p["shoulder_internal_rotation"].fixed_deg == {"elv_angle": 0.0, "shoulder_elv": 60.0,
                                                         "elbow_flexion": 60.0}
    for name in ("forearm_pronation", "wrist_flexion", "wrist_ulnar_deviation"):
        assert p[name].fixed_deg == {"elbow_flexion": 90.0} and p[name].direction == +1
    assert p["wrist_radial_deviation"].direction == -1 and p["forearm_supination"].direction == -1
    assert p["index_mcp_passive"].activation == 0.0 and p["index_mcp_passive"].net
    assert p["supination_vs_elbow_flexion"].angles_deg[47] == 94.0       # the paper's peak angle
    assert all(p[n].neutral_deg == hz.NEUTRAL_DEG for n in p)


def test_same_posture_same_moment(ejc):
    """forearm_supination at pro_sup 0 and supination_vs_elbow_flexion at elbow 90 are the same
    posture; the paper's forearm protocol is the EJC's supination_flexed (seed 000)."""
    p = hz.protocols_by_name()
    rotation = run_protocol(ejc, p["forearm_supination"])
    coupling = run_protocol(ejc, p["supination_vs_elbow_flexion"])
    assert coupling.moment[list(coupling.angles_deg).index(90.0)] == pytest.approx(
        rotation.moment[list(rotation.angles_deg).index(0.0)], rel=1e-12)
    ejc_protocol = run_protocol(ejc, brachium.PROTOCOLS["ejc"]["supination_flexed"])
    np.testing.assert_allclose(rotation.moment, ejc_protocol.moment, rtol=1e-12)


def test_moment_arms_at_the_paper_postures(ejc):
    table = hz.holzbaur_moment_arms(ejc)
    assert set(table.posture) == {"elbow_90_forearm_wrist_neutral"}          # no shoulder here
    assert set(table.action) == {"elbow flexion", "forearm pronation"}
    q = np.radians([[90.0, 0.0]])
    arms = 1000 * brachium.moment_arms(ejc, q)[0]
    for row in table.itertuples():
        expected = arms[ejc.muscle_names.index(row.muscle), ejc.coordinate_index(row.coordinate)]
        assert row.moment_arm_mm == pytest.approx(expected, rel=1e-12)
    elbow = table[table.coordinate == "elbow_flexion"].set_index("muscle").moment_arm_mm
    assert elbow["BIC"] > 0 > elbow["TRI"]


def test_moment_arm_table_wide(ejc):
    table = moment_arm_table(ejc, {"elbow_flexion": 90.0, "pro_sup": 0.0})
    assert list(table.columns) == ["elbow_flexion", "pro_sup"] and table.index.name == "muscle"
    np.testing.assert_allclose(table.to_numpy(), 1000 * brachium.moment_arms(
        ejc, np.radians([[90.0, 0.0]]))[0])
    with pytest.raises(ModelError, match="has no coordinate 'shoulder_elv'"):
        moment_arm_table(ejc, {"shoulder_elv": 0.0})


def _curve(protocol, angles, moment):
    return pd.DataFrame({"protocol": protocol, "angle_deg": angles, "moment_Nm": moment})


def test_statistics_on_known_curves():
    angles = np.arange(0.0, 131.0, 2.0)
    supination = -(8.0 + 9.0 * np.sin(np.radians(angles * 90 / 94)))     # 8 at 0, 17 at 94
    shoulder = 80.0 - 34.0 * np.linspace(0, 120, 25) / 90                # drops 34 over 0-90
    curves = pd.concat([_curve("supination_vs_elbow_flexion", angles, supination),
                        _curve("shoulder_flexion", np.linspace(0, 120, 25), shoulder)])
    table = hc.compare_with_paper(curves).set_index("quantity")
    assert table.loc["supination moment at 0 deg elbow flexion", "model"] == pytest.approx(8.0)
    assert table.loc["supination peak moment", "model"] == pytest.approx(17.0)
    assert table.loc["supination peak angle (elbow flexion)", "model"] == 94.0
    row = table.loc["shoulder flexion moment drop over 0-90 deg flexion"]
    assert (row.model, row.difference, row.relative_difference) == pytest.approx((34, 0, 0))
    assert np.isnan(table.loc["elbow flexion peak moment", "model"])
    assert list(table.columns[:6]) == ["unit", "paper", "experiment", "model", "difference",
                                       "relative_difference"]


def test_opensim_columns_skip_jumps(ejc_curves):
    theirs = ejc_curves.assign(moment_Nm=1.1 * ejc_curves.moment_Nm, jumps="")
    peak = theirs[theirs.protocol == "elbow_flexion"].moment_Nm.idxmax()
    theirs.loc[peak, ["moment_Nm", "jumps"]] = [1e4, "BRA"]        # a path jump: not a moment
    table = hc.compare_with_paper(ejc_curves, opensim=theirs).set_index("quantity")
    extension = table.loc["elbow extension peak moment"]
    assert extension.opensim == pytest.approx(1.1 * extension.model)
    assert extension.model_minus_opensim == pytest.approx(-0.1 * extension.model)
    flexion = table.loc["elbow flexion peak moment"]
    assert flexion.opensim < 1.1 * flexion.model < 1e4
    first = theirs[theirs.protocol == "supination_vs_elbow_flexion"].index[0]
    theirs.loc[first, "jumps"] = "BIClong"                 # 0 deg skipped: not extrapolated
    table = hc.compare_with_paper(ejc_curves, opensim=theirs).set_index("quantity")
    assert np.isnan(table.loc["supination moment at 0 deg elbow flexion", "opensim"])


def test_published_numbers_are_the_papers():
    values = {v.quantity: (v.value, v.experiment) for v in hc.PUBLISHED}
    assert values["elbow flexion peak moment"] == (103.0, 77.0)
    assert values["elbow extension peak moment"] == (43.0, 52.0)
    assert values["wrist flexion peak moment"] == (10.7, 11.0)
    assert values["wrist extension peak moment"] == (7.3, 6.5)
    assert values["supination moment at 0 deg elbow flexion"][0] == 8.0
    assert values["supination peak moment"][0] == 17.0
    assert values["supination peak angle (elbow flexion)"][0] == 94.0
    assert "Annals of Biomedical Engineering" in hz.CITATION
    protocols = hz.protocols_by_name()
    assert all(v.protocol in protocols for v in hc.PUBLISHED)
    assert all(n in protocols for t in hc.TRENDS for n in t.protocols + t.weaker)


def test_trends(ejc_curves):
    table = hc.check_trends(ejc_curves).set_index("claim")
    assert table.loc["elbow flexors stronger than extensors", "holds"] == 1.0
    assert table.loc["elbow flexion/extension stronger than forearm rotation", "holds"] == 1.0
    assert np.isnan(table.loc["wrist flexion stronger than extension", "holds"])
    flipped = ejc_curves.assign(moment_Nm=np.where(ejc_curves.protocol == "elbow_flexion",
                                                   0.1 * ejc_curves.moment_Nm,
                                                   ejc_curves.moment_Nm))
    assert hc.check_trends(flipped).set_index("claim").loc[
        "elbow flexors stronger than extensors", "holds"] == 0.0
    slope = table.loc["supination strength increases with elbow flexion (0-94 deg)"]
    assert slope.evidence.startswith("slope +") and slope.holds == 1.0


def test_opensim_request_resolves_postures(ejc):
    available, _ = hz.available_protocols(ejc)
    request = hz.opensim_request(ejc, available)
    by_name = {p["name"]: p for p in request["protocols"]}
    assert by_name["forearm_supination"]["held_deg"] == {"elbow_flexion": 90.0, "pro_sup": 0.0}
    assert by_name["elbow_flexion"]["held_deg"] == {"elbow_flexion": 0.0, "pro_sup": 0.0}
    assert request["postures"] == [{"name": "elbow_90_forearm_wrist_neutral",
                                    "posture_deg": {"elbow_flexion": 90.0, "pro_sup": 0.0},
                                    "coordinates": ["elbow_flexion", "pro_sup"]}]
    assert request["muscles"] == ejc.muscle_names
    coarse = dataclasses.replace(available["elbow_flexion"], angles_deg=(0.0, 90.0))
    assert hz.opensim_request(ejc, {"x": coarse})["protocols"][0]["angles_deg"] == [0.0, 90.0]


def test_hold_couplers_keeps_the_posture(reference):
    """wrist.osim's wrist helpers follow flexion through couplers: held, they stay where the
    couplers put them, so lengths are unchanged, and moment arms about flexion become partial
    derivatives (the helpers do not move)."""
    import warnings

    from brachium.analysis.moment_arm_table import hold_couplers

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        wrist = brachium.load_model(reference / "models" / "wrist.osim")
    q = np.zeros((2, len(wrist.coordinates)))
    q[:, wrist.coordinate_index("flexion")] = [0.5, -0.3]
    free, held = hold_couplers(wrist, q, {"flexion"})
    assert [c.name for c in free.couplers] == ["auxprfem-auxprrud_coord_con",
                                               "auxdrfem_auxdrrud_r1_con"]
    helper = wrist.coordinate_index("rotaxis_auxprfem_r3")
    np.testing.assert_allclose(held[:, helper], [0.25, -0.15], rtol=1e-5)     # slope 1/2
    np.testing.assert_allclose(brachium.muscle_tendon_lengths(free, held),
                               brachium.muscle_tendon_lengths(wrist, q), atol=1e-12)
    flexion = wrist.coordinate_index("flexion")
    total = brachium.moment_arms(wrist, q)[:, :, flexion]
    partial = brachium.moment_arms(free, held)[:, :, flexion]
    assert np.abs(total - partial).max() > 1e-3
