"""Seed 002's analyses on MoBL-ARMS 4.1 against OpenSim 4.6 (run live by
bench/opensim_holzbaur_worker.py on the same postures) and against the paper's numbers.

Oracles and tolerances:
- moment arms at the paper's postures: OpenSim's -dL/dq by differences of its own lengths
  (never computeMomentArm), 0.1 mm wherever OpenSim's length has no jump within the step;
- isometric moments, every protocol and angle where OpenSim's paths have no jump: per muscle
  (tendon force x moment arm) within 1 % or 0.05 N m; the protocol's total within 1 % or
  0.15 N m, and within 0.01 % or 3e-3 N m (measured 5e-5, 9e-4 N m), where no muscle with a
  known, measured path difference (KNOWN_STRENGTH) acts (only the wrist sweeps: elsewhere
  such a muscle acts at every angle); the total of the other
  muscles within 0.5 % or 0.03 N m at every clean angle;
- the paper (Holzbaur et al. 2005, Results): the numbers MoBL-ARMS 4.1 still reproduces within
  stated tolerances; where it departs (its forearm muscles are several times stronger than the
  paper's Table 1), the departure is asserted and OpenSim shows the same.
"""

import json
import subprocess
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

import brachium
from brachium.analysis import holzbaur as hz
from brachium.analysis import holzbaur_comparison as hc
from brachium.analysis.holzbaur_report import OpenSimValues, write_holzbaur_report

WORKER = Path(__file__).resolve().parents[2] / "bench" / "opensim_holzbaur_worker.py"
ARM_MM = 0.1
MUSCLE_REL, MUSCLE_ABS = 0.01, 0.05
TOTAL_REL, TOTAL_ABS = 0.01, 0.15
#: totals where no KNOWN_STRENGTH muscle acts: measured up to 4.7e-5 relative, 9.2e-4 N m
#: (wrist_radial_deviation); both sides' fibre equilibria stop near 1e-8 F_max
PLAIN_REL, PLAIN_ABS = 1e-4, 3e-3
#: totals of the muscles not in KNOWN_STRENGTH at every clean angle: measured up to 0.017 N m
#: (elbow flexion, shoulder external rotation) and 2.2e-3 relative (forearm supination)
REST_REL, REST_ABS = 5e-3, 0.03
#: angles per protocol with no KNOWN_STRENGTH muscle acting (measured: all angles of the wrist
#: sweeps; none elsewhere: SUP, a known difference since its long-way wraps are repaired, acts at
#: every supination angle)
PLAIN_ANGLES = {"wrist_flexion": 29, "wrist_extension": 29, "wrist_radial_deviation": 15,
                "wrist_ulnar_deviation": 15}

#: Moment arms at the paper's postures that differ from OpenSim's by more than ARM_MM.
KNOWN_ARMS = {"TMIN": "1.3 mm at neutral (coronal plane): a torus/multi-wrap case of the "
                      "path engine under study (README: TMIN lengths within 0.1 mm at only part "
                      "of random postures)"}

#: Muscles whose moments differ from OpenSim's by more than MUSCLE_REL/ABS somewhere on the
#: paper's sweeps, with the measured reason. Neither side is copied: see the README.
KNOWN_STRENGTH = {
    "TMIN": "internal rotation beyond 45 deg at 60 deg abduction: OpenSim wraps it the long way "
            "(340 mm, fibres 3.3 x optimal), ours is repaired there (brachium.path_checks: "
            "quadrants lifted); OpenSim's path also jumps between 0 and 5 deg",
    "INFSP": "OpenSim's moment arm jumps between grid angles (-19.5 to -16.8 mm from 10 to 15 deg "
             "of the external-rotation sweep); ours is smooth at 0.5 deg steps",
    "SUBSC": "OpenSim's moment arm is off trend at 35 deg abduction (ours smooth)",
    "PQ": "OpenSim's moment arm is off trend at pro_sup -40 deg (ours smooth)",
    "LAT1": "path difference in shoulder extension above 80 deg (README: LAT lengths)",
    "LAT2": "path difference in shoulder extension above 80 deg (README: LAT lengths)",
    "LAT3": "path difference in shoulder extension above 80 deg (README: LAT lengths)",
    "PECM1": "path difference (README: PECM1 lengths)",
    "TRIlong": "path difference in shoulder extension above 85 deg (README: TRIlong lengths)",
    "BIClong": "moment arm about pro_sup at pro_sup 0 off by up to 0.65 mm (ours -7.04, OpenSim "
               "-7.69 mm at elbow 0; its difference quotient is the same for steps of 0.001 to "
               "1 deg) though the lengths agree to 1 um there: supination moment up to 4 % off",
    "BICshort": "as BIClong",
    "SUP": "OpenSim wraps SUP's radius cylinder (quadrant-restricted) the long way round at "
           "pronated angles of the pronation sweep, 2.4 x its straight path, and its moment arm "
           "turns to pronation; ours is repaired there (brachium.path_checks: the quadrant "
           "lifted, the short way round) and stays a supinator",
}


@pytest.fixture(scope="module")
def runs(mobl_model, reference, opensim_python, tmp_path_factory):
    """Ours and OpenSim's values for every protocol MoBL-ARMS can run (OpenSim works while we
    compile)."""
    work = tmp_path_factory.mktemp("holzbaur_mobl")
    available, unavailable = hz.available_protocols(mobl_model)
    request = hz.opensim_request(mobl_model, available, scapula_fixed=True)
    (work / "request.json").write_text(json.dumps(request))
    worker = subprocess.Popen([opensim_python, str(WORKER),
                               str(reference / "models" / "MOBL_ARMS_41.osim"),
                               str(work / "request.json"), str(work / "opensim")],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    results = hz.strength_curves(mobl_model, available)
    arms = hz.holzbaur_moment_arms(mobl_model)
    _, err = worker.communicate()
    assert worker.returncode == 0, err
    opensim = OpenSimValues.read(work / "opensim")
    return SimpleNamespace(model=mobl_model, available=available, unavailable=unavailable,
                           results=results, curves=hz.curves_table(results), arms=arms,
                           opensim=opensim, muscles=pd.read_csv(work / "opensim" / "muscles.csv"),
                           folder=work)


def test_index_mcp_is_not_available(runs):
    assert set(runs.unavailable) == {"index_mcp_passive", "index_mcp_passive_vs_wrist_flexion"}
    assert all("has no coordinate 'MCP2_flex'" in r for r in runs.unavailable.values())
    assert len(runs.available) == 15


def test_moment_arms_at_the_paper_postures_match_opensim(runs):
    theirs = runs.opensim.moment_arms.set_index(["posture", "coordinate", "muscle"])
    ours = runs.arms.set_index(["posture", "coordinate", "muscle"]).sort_index().moment_arm_mm
    crossing = theirs[(theirs.moment_arm_mm.abs() > 1e-3) | theirs.index.isin(ours.index)]
    clean = crossing[crossing.jump == 0]
    error = (ours.reindex(clean.index).fillna(0.0) - clean.moment_arm_mm).abs()
    off = error[error > ARM_MM]
    print(f"moment arms at the paper's postures: {len(clean) - len(off)} of {len(clean)} within "
          f"0.1 mm of OpenSim's; off: {off.round(2).to_dict()}")
    assert set(off.index.get_level_values("muscle")) <= set(KNOWN_ARMS), off.to_string()
    assert len(clean) >= 160 and len(off) <= 4 and (off < 1.5).all()     # measured: 164 of 168
    # the ones left out had a jump in OpenSim's length within the step (measured: LAT3)
    assert set(crossing[crossing.jump == 1].index.get_level_values("muscle")) <= {"LAT3"}
    # Fig. 3A (elbow flexion at 90 deg, forearm neutral). The paper gives no moment arm of its
    # own in numbers there, so: OpenSim's -dL/dq for the same muscles (measured < 1e-4 mm off),
    # and what the paper does state -- its caption: "All compartments of biceps (BIC) have the
    # same moment arms at the elbow", likewise triceps; Table 1's average moment arms ma_ave
    # (BRD 5.7, BIC 3.6, BRA 1.8 cm; TRI -2.1, ANC -1.2 cm): flexors positive, extensors
    # negative, BRD > BIC > BRA and |TRI| > |ANC|.
    posture = ("elbow_90_forearm_wrist_neutral", "elbow_flexion")
    fig3 = ours.loc[posture]
    osim3 = theirs.loc[posture].moment_arm_mm
    for muscle in ("BIClong", "BICshort", "BRA", "BRD", "TRIlong", "TRIlat", "TRImed", "ANC"):
        assert fig3[muscle] == pytest.approx(osim3[muscle], abs=1e-3), muscle  # < 1e-4 mm
    assert fig3["BIClong"] == pytest.approx(fig3["BICshort"], abs=0.01)     # measured 0
    assert np.ptp(fig3[["TRIlong", "TRIlat", "TRImed"]].to_numpy()) < 0.01   # measured 2e-3 mm
    assert fig3["BRD"] > fig3["BIClong"] > fig3["BRA"] > 0 > fig3["ANC"] > fig3["TRIlong"]


def test_scapula_fixed_moment_arms_match_opensim(runs):
    """The paper's Fig. 2 method: the shoulder girdle held (OpenSim: its couplers driven by
    shoulder_elv not enforced, the dependent coordinates where they were). Holding it changes
    the abduction moment arms by up to 22 mm (DELT2 at 60 deg abduction: 28.6 moving, 37.2
    fixed)."""
    fixed = hz.holzbaur_moment_arms(runs.model, scapula="fixed").set_index(
        ["posture", "coordinate", "muscle"]).sort_index().moment_arm_mm
    theirs = runs.opensim.moment_arms.set_index(["posture", "coordinate", "muscle"])
    theirs = theirs[(theirs.held_moment_arm_mm.abs() > 1e-3) | theirs.index.isin(fixed.index)]
    error = (fixed.reindex(theirs.index).fillna(0.0) - theirs.held_moment_arm_mm).abs()
    off = error[error > ARM_MM]
    print(f"moment arms, scapula held: {len(theirs) - len(off)} of {len(theirs)} within 0.1 mm of "
          f"OpenSim's; off: {off.round(2).to_dict()}")
    assert set(off.index.get_level_values("muscle")) <= set(KNOWN_ARMS) | {"LAT3"}, \
        off.to_string()
    assert len(theirs) >= 160 and len(off) <= 6
    # DELT2's abduction moment arm, against OpenSim's (measured 1.3e-4 and 1.0e-4 mm apart),
    # and the change holding the girdle makes, which OpenSim's shows too
    moving = runs.arms.set_index(["posture", "coordinate", "muscle"]).sort_index().moment_arm_mm
    delt2 = ("shoulder_abducted_60", "shoulder_elv", "DELT2")
    assert fixed[delt2] == pytest.approx(theirs.held_moment_arm_mm[delt2], abs=1e-3)
    assert moving[delt2] == pytest.approx(theirs.moment_arm_mm[delt2], abs=1e-3)
    assert fixed[delt2] - moving[delt2] > 5.0                # measured 8.6 mm (28.6 -> 37.2)
    elbow = ("elbow_90_forearm_wrist_neutral", "elbow_flexion")
    np.testing.assert_allclose(fixed.loc[elbow], moving.loc[elbow], atol=1e-12)   # measured 0


def _per_muscle(runs, name):
    """(ours, theirs) moments per muscle (N, M) at OpenSim's angles, and the jump mask."""
    result = runs.results[name]
    rows = runs.muscles[runs.muscles.protocol == name]
    theirs = (rows.tendon_force_N * rows.moment_arm_mm / 1000 * rows.summed).to_numpy()
    shape = (len(result.angles_deg), len(result.muscle_names))
    assert list(rows.muscle[:shape[1]]) == result.muscle_names
    return result.muscle_moment, theirs.reshape(shape), rows.jump.to_numpy().reshape(shape)


MOBL_PROTOCOLS = [p.name for p in hz.HOLZBAUR_PROTOCOLS if not p.name.startswith("index_mcp")]


def _offenders(runs, name):
    """Muscles whose moment differs from OpenSim's beyond MUSCLE_REL/ABS at an angle where
    OpenSim's paths have no jump; and the arrays used."""
    ours, theirs, jump = _per_muscle(runs, name)
    clean = ~jump.any(axis=1)                       # OpenSim's moment is defined there
    error = np.abs(ours - theirs)
    bad = clean[:, None] & (error > np.maximum(MUSCLE_REL * np.abs(theirs), MUSCLE_ABS))
    names = np.array(runs.results[name].muscle_names)
    return set(names[bad.any(axis=0)]), ours, theirs, clean, names


def test_known_differences_are_all_still_measured(runs):
    """No stale entry: every muscle of KNOWN_STRENGTH differs somewhere."""
    seen = set().union(*(_offenders(runs, name)[0] for name in MOBL_PROTOCOLS))
    assert seen == set(KNOWN_STRENGTH)


@pytest.mark.parametrize("name", MOBL_PROTOCOLS)
def test_isometric_moments_match_opensim(runs, name):
    offenders, ours, theirs, clean, names = _offenders(runs, name)
    assert offenders <= set(KNOWN_STRENGTH), sorted(offenders - set(KNOWN_STRENGTH))
    known = np.isin(names, sorted(KNOWN_STRENGTH))
    acting = (np.abs(theirs) > MUSCLE_ABS) | (np.abs(ours) > MUSCLE_ABS)
    plain = clean & ~(acting & known).any(axis=1)
    total_ours, total_theirs = ours.sum(axis=1), theirs.sum(axis=1)
    assert plain.sum() >= PLAIN_ANGLES.get(name, 0)
    np.testing.assert_allclose(total_ours[plain], total_theirs[plain], rtol=TOTAL_REL,
                               atol=TOTAL_ABS)
    np.testing.assert_allclose(total_ours[plain], total_theirs[plain], rtol=PLAIN_REL,
                               atol=PLAIN_ABS)
    assert clean.mean() >= 0.5
    # where a known muscle acts at every angle the totals above compare nothing: the total of
    # the other muscles, at every clean angle
    rest_ours = ours[clean][:, ~known].sum(axis=1)
    rest_theirs = theirs[clean][:, ~known].sum(axis=1)
    assert np.abs(rest_theirs).max() > 1.0          # measured 5.0 to 73 N m: they do act
    np.testing.assert_allclose(rest_ours, rest_theirs, rtol=REST_REL, atol=REST_ABS)


def test_elbow_forearm_wrist_totals_match_opensim(runs):
    """These curves' totals are within 1 % or 0.15 N m at every angle where OpenSim's paths
    are continuous, though a muscle of KNOWN_STRENGTH acts in most (measured up to 0.63 N m,
    0.8 %: its known difference is smaller than the tolerance here)."""
    theirs = runs.opensim.curves
    for name in ("elbow_flexion", "elbow_extension", "forearm_pronation", "forearm_supination",
                 "wrist_flexion", "wrist_extension", "wrist_radial_deviation",
                 "wrist_ulnar_deviation", "shoulder_flexion", "shoulder_adduction"):
        rows = theirs[theirs.protocol == name]
        clean = rows.jumps.isna().to_numpy()
        assert len(clean) >= 15 and clean.mean() >= 0.9, name   # measured 23 of 25 to all
        ours, total = runs.results[name].moment, rows.moment_Nm.to_numpy()
        if name == "forearm_pronation":     # OpenSim's long-way SUP: a stronger pronator
            total = total - _sup_difference(runs, name)
        np.testing.assert_allclose(ours[clean], total[clean], rtol=TOTAL_REL, atol=TOTAL_ABS,
                                   err_msg=name)


def _sup_difference(runs, name) -> np.ndarray:
    """OpenSim's SUP moment minus ours (N m per angle) where our SUP path was repaired (its
    long way round), zero elsewhere: the whole difference of the totals there."""
    ours, theirs, _ = _per_muscle(runs, name)
    sup = runs.results[name].muscle_names.index("SUP")
    repaired = runs.results[name].path_checks.repaired[:, sup]
    print("SUP at repaired angles, OpenSim / ours (N m):",
          np.round(theirs[repaired, sup], 2), np.round(ours[repaired, sup], 2))
    assert repaired.sum() >= 10                                 # measured 18 of 37 angles
    return np.where(repaired, theirs[:, sup] - ours[:, sup], 0.0)


def test_paper_numbers_this_model_reproduces(runs):
    """Holzbaur et al. (2005), Results, on MoBL-ARMS 4.1 (measured in brackets)."""
    table = hc.compare_with_paper(runs.curves).set_index("quantity").model
    assert table["elbow flexion peak moment"] == pytest.approx(103.0, rel=0.10)       # 108.2
    assert table["elbow extension peak moment"] == pytest.approx(43.0, rel=0.20)      # 49.6
    assert table["supination peak moment"] == pytest.approx(17.0, rel=0.05)           # 17.4
    assert table["supination moment at 0 deg elbow flexion"] == pytest.approx(8.0, rel=0.3)  # 10.0
    assert table["shoulder flexion moment drop over 0-90 deg flexion"] == pytest.approx(
        34.0, rel=0.3)                                                                 # 26.0


def test_paper_numbers_this_model_departs_from(runs):
    """MoBL-ARMS 4.1 (Saul et al. 2015) gives its forearm muscles several times the peak force of
    the paper's Table 1 (FCR 407.9 N against 74.0 N), so its wrist is about three times as
    strong; OpenSim computes the same, so it is the model, not brachium."""
    assert runs.model.muscle("FCR").max_isometric_force == pytest.approx(407.9)
    ours = hc.compare_with_paper(runs.curves, opensim=runs.opensim.curves).set_index("quantity")
    for quantity, ratio in (("wrist flexion peak moment", (2.5, 3.5)),
                            ("wrist extension peak moment", (2.0, 3.0))):
        row = ours.loc[quantity]
        assert ratio[0] < row.model / row.paper < ratio[1]
        assert row.model == pytest.approx(row.opensim, rel=1e-5)      # measured 1.7e-6


def test_paper_trends_as_opensim(runs):
    """Every qualitative statement of the paper holds in brachium exactly where it holds in
    OpenSim; measured: all that apply hold except "radial deviation strength decreases with ulnar
    deviation" (both: slope +0.02 N m/deg)."""
    table = hc.check_trends(runs.curves, opensim=runs.opensim.curves).set_index("claim")
    applicable = table.dropna(subset=["holds"])
    assert len(applicable) == 19
    np.testing.assert_array_equal(applicable.holds, applicable.opensim_holds)
    assert set(applicable.index[applicable.holds == 0]) == {
        "radial deviation strength decreases with ulnar deviation"}


def test_report_on_mobl_with_opensim(runs):
    out = runs.folder / "report"
    report = write_holzbaur_report(runs.model, out, opensim=runs.opensim)
    table = pd.read_csv(out / "model_vs_paper.csv").set_index("quantity")
    # measured 4.6e-9: both fibre equilibria stop near 1e-8 F_max
    assert table.loc["elbow flexion peak moment", "opensim"] == pytest.approx(
        table.loc["elbow flexion peak moment", "model"], rel=5e-8)
    text = (out / "report.md").read_text()
    assert "`index_mcp_passive`: model 'Right' has no coordinate 'MCP2_flex'" in text
    assert "(MOBL_ARMS_41.osim)" in text
    assert report.success, report.message


def test_fdsr_length_is_continuous(runs):
    """FDSR once took a far-side wrap at elbow 65.75-66 deg (the FDS ellipsoid's tangent point
    nearer the seed, not the one OpenSim's search reaches)."""
    protocol = hz.protocols_by_name()["supination_vs_elbow_flexion"]
    angles = np.arange(60.0, 72.01, 0.25)
    lengths = brachium.muscle_tendon_lengths(runs.model, protocol.postures(runs.model, angles))
    fdsr = lengths[:, runs.model.muscle_names.index("FDSR")]
    # measured 5.1e-5 m per 0.25 deg (its moment arm's share): a far-side jump shows above that
    assert np.abs(np.diff(fdsr)).max() < 1.5e-4
