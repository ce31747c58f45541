"""The tutorials (docs/tutorials/*.md) and the evidence page docs/where-opensim-is-wrong.md run as
written, and give the numbers their oracles give.

Each page's ``python`` blocks run in order in one namespace, its ``bash`` blocks in a shell, all in
a fresh working folder (``../shared/reference`` pointing at the reference data). Every figure the
page shows (``figures/NAME.png``) must have been written there by the page's own code, and be a
picture (not blank). With BRACHIUM_RENDER_DOCS=1 the figures are copied into
the page's figures/ folder, which is how the pages' figures are made.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from .conftest import REFERENCE, REPO

PAGES = REPO / "docs" / "tutorials"
BLOCK = re.compile(r"```(python|bash)\n(.*?)```", re.S)
FIGURE = re.compile(r"!\[[^\]]*\]\(figures/([^)]+\.png)\)")


def run_page(page: Path, workdir: Path) -> dict:
    """Run the page's code blocks in ``workdir``; the Python namespace they leave."""
    namespace: dict = {"__name__": "__tutorial__"}
    env = {**os.environ, "MPLBACKEND": "Agg",
           "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    cwd = Path.cwd()
    os.chdir(workdir)
    try:
        text = page.read_text()
        for match in BLOCK.finditer(text):
            language, code = match.groups()
            # line numbers in tracebacks are the page's
            code = "\n" * text.count("\n", 0, match.start(2)) + _located(code)
            if language == "python":
                exec(compile(code, str(page), "exec"), namespace)
            else:
                subprocess.run(["bash", "-euo", "pipefail", "-c", code], cwd=workdir, env=env,
                               check=True, timeout=600)
    finally:
        os.chdir(cwd)
    return namespace


def _located(code: str) -> str:
    """The page's code with its data paths made absolute: the reference data, and the
    repository's golden files (pages are read from the repository's root)."""
    return code.replace("../shared/reference", str(REFERENCE)).replace(
        '"tests/validation/golden/', f'"{REPO}/tests/validation/golden/').replace(
        '"bench/', f'"{REPO}/bench/')


def check_figures(page: Path, workdir: Path) -> None:
    import matplotlib.image

    names = FIGURE.findall(page.read_text())
    assert names, f"{page.name} shows no figure"
    for name in names:
        made = workdir / "figures" / name
        assert made.is_file(), f"{page.name}: its code did not write figures/{name}"
        pixels = matplotlib.image.imread(made)
        assert pixels.std() > 0.01, f"{page.name}: figures/{name} is blank"
        if os.environ.get("BRACHIUM_RENDER_DOCS", "") not in ("", "0"):
            shutil.copyfile(made, page.parent / "figures" / name)


def tutorial(name: str, request, tmp_path, monkeypatch) -> dict:
    page = PAGES / f"{name}.md"
    if not page.is_file():
        page = PAGES.parent / f"{name}.md"           # an evidence page
    if "../shared/reference" in page.read_text():
        request.getfixturevalue("reference")
    if "bench/opensim_" in page.read_text():               # runs OpenSim in a worker
        request.getfixturevalue("opensim_python")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    started = time.perf_counter()
    namespace = run_page(page, tmp_path)
    print(f"{name}: {time.perf_counter() - started:.1f} s")
    check_figures(page, tmp_path)
    return namespace


def test_every_tutorial_is_tested():
    tested = {name[len("test_"):].replace("_", "-") for name in globals()
              if name.startswith("test_") and name != "test_every_tutorial_is_tested"}
    assert {p.stem for p in PAGES.glob("*.md")} - {"index"} <= tested


def test_moment_arms_and_strength(request, tmp_path, monkeypatch):
    """Moment arms against central differences of the lengths; tendon forces at full activation
    against OpenSim 4.6's (the CSV the page plots)."""
    ns = tutorial("moment-arms-and-strength", request, tmp_path, monkeypatch)
    import brachium

    model, q, arms = ns["model"], ns["q"], ns["arms"]
    h = 1e-6
    step = np.zeros_like(q)
    step[:, 1] = h
    central = -(brachium.muscle_tendon_lengths(model, q + step)
                - brachium.muscle_tendon_lengths(model, q - step)) / (2 * h)
    np.testing.assert_allclose(arms[:, :, 1], central, atol=1e-7)
    opensim = ns["opensim"]
    for j, muscle in enumerate(model.muscle_names):
        expected = opensim[f"{muscle}_tendon_force"].to_numpy()
        np.testing.assert_allclose(ns["at_opensim"].tendon_force[:, j], expected, rtol=1e-6)
    assert isinstance(ns["table"], pd.DataFrame) and len(ns["table"]) == len(q)


def test_ejc_and_fitting(request, tmp_path, monkeypatch):
    """The fit finds the subject's parameters again (an exact oracle: the subject is a model)."""
    ns = tutorial("ejc-and-fitting", request, tmp_path, monkeypatch)
    fit, subject = ns["fit"], ns["subject"]
    assert fit.success, fit.message
    truth = {(m.name, p): getattr(m, p) for m in subject.muscles
             for p in ("optimal_fiber_length", "tendon_slack_length", "max_isometric_force")}
    expected = [truth[key] for key in zip(fit.parameters.muscle, fit.parameters.parameter,
                                          strict=True)]
    np.testing.assert_allclose(fit.parameters.fitted, expected, rtol=1e-6)
    assert (fit.errors.rms_before_Nm > 1).all() and (fit.errors.rms_after_Nm < 1e-6).all()
    assert (tmp_path / "fit").is_dir() and any((tmp_path / "fit").iterdir())


def test_seed001_load_sharing(request, tmp_path, monkeypatch):
    """IK against OpenSim's IK of the same trial, ID against OpenSim's filtered ID; EALS meets
    the moments with more co-contraction than SLS; the cone keeps SR >= 0 where the free
    solution leaves it."""
    ns = tutorial("seed001-load-sharing", request, tmp_path, monkeypatch)
    from brachium.io.storage import read_storage

    ours, theirs = ns["ours"], ns["opensim_ik"]
    for name in ("r_shoulder_elev", "r_elbow_flex"):
        rms = np.sqrt(np.mean((ours[name].to_numpy() - theirs[name].to_numpy()) ** 2))
        assert rms < 0.01, f"{name}: IK {rms:.4f} deg RMS from OpenSim's"
    filtered = read_storage(REFERENCE / "arm26" / "OutputReference" / "InverseDynamics" /
                            "FilteredResults" / "arm26_InverseDynamics.sto")
    tau = ns["tau"]
    for column in filtered.columns:
        rms = np.sqrt(np.mean((tau[column].to_numpy() - filtered[column].to_numpy()) ** 2))
        assert rms < 0.01, f"{column}: ID {rms:.4f} N m RMS from OpenSim's"
    sls, eals = ns["sls"], ns["eals"]
    assert sls.success and eals.success and eals.solved.all()
    assert np.abs(eals.residuals.to_numpy()).max() < 1e-6
    flexors, extensors = ["BIClong", "BICshort", "BRA"], ["TRIlong", "TRIlat", "TRImed"]

    def cocontraction(result):
        return np.minimum(result.forces[flexors].sum(axis=1),
                          result.forces[extensors].sum(axis=1)).mean()

    assert cocontraction(eals) > 1.5 * cocontraction(sls)
    assert (ns["free"].stability_ratio < 0).any()
    assert (ns["stable"].stability_ratio >= -1e-9).all()
    assert (tmp_path / "so" / "summary.json").is_file()


def test_forward_simulation(request, tmp_path, monkeypatch):
    """Driven by the tutorial's excitations, OpenSim 2.x's muscles: within 0.5 deg of that run's
    states over the whole second (measured 0.29 / 0.48 deg), activations within 1e-3."""
    ns = tutorial("forward-simulation", request, tmp_path, monkeypatch)
    run, reference = ns["run"], ns["reference"]
    assert run.success, run.message
    t = run.states.index
    for name in ns["coordinates"]:
        gap = np.degrees(np.abs(run.states[name] - np.interp(t, reference.index, reference[name])))
        assert gap.max() < 0.5, f"{name}: {gap.max():.3f} deg"
    for m in ns["model"].muscle_names:
        expected = np.interp(t, reference.index, reference[f"{m}.activation"])
        assert np.abs(run.states[f"{m}.activation"] - expected).max() < 1e-3


def test_ballistic_movement(request, tmp_path, monkeypatch):
    """Rest to rest at the given angles, a final time that the coarser mesh agrees with (1 %),
    and seed 000's agonist-antagonist-agonist order of the bursts."""
    ns = tutorial("ballistic-movement", request, tmp_path, monkeypatch)
    solution, start, end = ns["solution"], ns["start"], ns["end"]
    assert solution.status == "Solve_Succeeded"
    states = solution.states
    for name in start:
        assert abs(states[name].iloc[0] - start[name]) < 1e-8
        assert abs(states[name].iloc[-1] - end[name]) < 1e-8
        assert abs(states[f"{name}_u"].iloc[[0, -1]]).max() < 1e-8
    assert 0.1 < solution.final_time < 0.3 and ns["change"] < 0.01
    u, t = solution.excitations, solution.excitations.index.to_numpy()
    extensors = u[["TRI", "ANC"]].max(axis=1).to_numpy()
    braking = t[np.argmax(extensors > 0.5)]                      # the antagonist burst starts
    assert 0.3 * t[-1] < braking < 0.9 * t[-1]
    assert u[["BRA", "BRD"]][t < 0.5 * braking].min().min() > 0.9   # agonists first
    assert extensors[t < 0.5 * braking].max() < 0.1
    assert u[["BIC", "BRA", "BRD"]][t > braking].max().max() > 0.2  # and again at the end
    assert (tmp_path / "ballistic" / "summary.csv").is_file()


def test_holzbaur_report(request, tmp_path, monkeypatch):
    """The paper's numbers (Holzbaur et al. 2005, Results) and findings, on MoBL-ARMS: elbow
    flexion peak within 10 % of the paper's 103 N m, 18 of the 19 applicable findings."""
    ns = tutorial("holzbaur-report", request, tmp_path, monkeypatch)
    versus = ns["versus"].set_index("quantity")
    peak = versus.loc["elbow flexion peak moment"]
    assert abs(peak.model / peak.paper - 1) < 0.10
    applicable = ns["applicable"]
    assert len(applicable) == 19 and applicable.holds.sum() == 18


def test_command_line(request, tmp_path, monkeypatch):
    """The commands end as documented, and their files hold what the Python API gives."""
    tutorial("command-line", request, tmp_path, monkeypatch)
    import brachium
    from brachium.io.storage import read_storage

    model = brachium.load_model(REFERENCE / "models" / "arm26.osim")
    table = pd.read_csv(tmp_path / "ma.csv")
    assert len(table) == 27
    ik = read_storage(tmp_path / "ik.mot")
    assert ik.shape[0] > 100 and {"r_shoulder_elev", "r_elbow_flex"} <= set(ik.columns)
    forces = read_storage(tmp_path / "so" / "forces.sto")
    assert set(model.muscle_names) <= set(forces.columns) and (forces[model.muscle_names] >= -1e-9
                                                                ).all().all()
    assert (tmp_path / "fwd").is_dir() and any((tmp_path / "fwd").iterdir())


def test_where_opensim_is_wrong(request, tmp_path, monkeypatch):
    """brachium's moment arm is -dL/dq of the paths OpenSim built (0.1 mm) where
    computeMomentArm is more than 1 mm off; brachium's length is the length of the path
    OpenSim built (1e-6 m) where OpenSim reports up to 3.8 mm more; with excitation_floor=False
    the activation follows OpenSim's below its floor (1e-3), by default it stays at the floor."""
    ns = tutorial("where-opensim-is-wrong", request, tmp_path, monkeypatch)
    paths, ours = ns["paths"], ns["ours"]
    np.testing.assert_allclose(ours, paths.minus_dL_dq_path_fd, atol=1e-4)
    assert ns["gap"][0] < 1e-6 and ns["gap"].max() > 1e-3
    tri = ns["tri"]
    np.testing.assert_allclose(ns["ours_length"], tri.path_length, atol=1e-6)
    assert (tri.reported_length - tri.path_length).max() > 3.5e-3
    theirs, unclamped = ns["theirs"], ns["unclamped"].states["BIClong.activation"].to_numpy()
    assert len(theirs) == len(unclamped) and theirs.min() < 0
    np.testing.assert_allclose(unclamped, theirs, atol=1e-3)
    assert ns["floored"].states["BIClong.activation"].min() >= 0.01 - 1e-9
    _check_lengthening_speed(ns)
    _check_joint_reactions(ns)
    _check_long_way_cylinders(ns)
    _check_paths_through_bone(ns)
    _check_implausible_wraps(ns)


def _check_lengthening_speed(ns: dict) -> None:
    """GetLengtheningSpeed is not the time derivative of the length (1 %)."""
    at = ns["speed_at"]
    assert abs(ns["speed_elbow"][at] - 0.1) < 1e-9
    assert abs(ns["speed_reported"][at] - (-14.79)) < 0.01           # OpenSim, mm/s at 1 rad/s
    assert abs(ns["speed_of_length"][at] - (-14.67)) < 0.01          # d(getLength)/dt
    assert abs(ns["speed_ours"][at] - (-14.67)) < 0.01               # brachium
    assert abs(ns["speed_gap"][at] - 0.0082) < 0.0003                # 0.82 %
    assert abs(ns["speed_gap"].max() - 0.0102) < 0.0005              # 1.02 %, at 0 deg
    assert ns["speed_deg"][np.argmax(ns["speed_gap"])] == 0.0
    assert abs(ns["speed_worst"] - 0.154) < 0.005
    assert 40 < ns["speed_wrapped"].max() < 46 and ns["speed_wrapped"].min() == 0.0
    assert ns["speed_gap"][ns["speed_deg"] > 46].max() < 1e-6        # straight path: they agree
    assert ns["speed_agree"] < 1e-5                                  # measured 1.6e-7 mm/s


def _check_joint_reactions(ns: dict) -> None:
    """The shoulder reaction is 2.5 % off with the wrapped muscles, 3e-4 without."""
    all_, off = "all muscles", "BIClong, TRIlong off"
    assert abs(ns["jrf_error"][all_] - 0.025) < 0.002                  # measured 2.49 %
    assert abs(ns["jrf_error"][all_] * ns["jrf_peak"][all_] - 3.79) < 0.1   # N
    assert abs(ns["jrf_peak"][all_] - 152.7) < 0.5                     # N
    assert ns["jrf_magnitude"][all_] < 0.1                             # 0.066 N
    assert abs(ns["jrf_angle"].max() - 1.42) < 0.05                    # deg
    assert ns["jrf_error"][off] < 5e-4                                 # measured 2.6e-4
    assert abs(ns["jrf_error"][off] * ns["jrf_peak"][off] - 0.0076) < 0.002  # N
    assert abs(ns["jrf_peak"][off] - 29.1) < 0.2
    assert ns["jrf_same"] < 1e-9                                       # 5.7e-14 N


def _check_long_way_cylinders(ns: dict) -> None:
    """Long-way cylinder wraps: OpenSim 1.02x to 166x the tangent path."""
    ours, theirs, ratio = ns["cyl_ours"], ns["cyl_theirs"], ns["cyl_ratio"]
    wrapped, long_way, off = ns["cyl_wrapped"], ns["cyl_long_way"], ns["cyl_off"]
    assert len(ours) == len(theirs) == 1600
    assert wrapped.sum() == 884 and long_way.sum() == 221                  # brachium's own geometry
    assert (~wrapped).sum() == 716 and (wrapped & ~long_way).sum() == 663
    turn = np.degrees(ns["cyl_turn"])
    assert turn[wrapped & ~long_way].max() <= 180 + 1e-6 and turn[long_way].min() >= 180 - 1e-6
    assert not off[~long_way].any() and ns["cyl_short_gap"] < 1e-6        # quoted 0.47 um
    assert 100 <= off[long_way].sum() <= 118                               # quoted 109 (and 112 agree)
    assert (ratio[off] > 1).all()                                          # OpenSim always longer
    assert 1.0 < ratio[off].min() < 1.05                                   # quoted 1.02x
    assert 150 < ratio[off].max() < 180                                    # quoted 166x
    assert 8.0 < np.median(ratio[off]) < 9.5                               # quoted 8.7x
    worst = ns["cyl_worst"]
    assert abs(ours[worst] - 0.0955) < 5e-4 and 15.5 < theirs[worst] < 16.1   # 95.5 mm, 15.81 m


def _check_paths_through_bone(ns: dict) -> None:
    """TMIN's OpenSim path runs 10 mm inside its ellipsoid; brachium's wraps it."""
    j = ns["bone_j"]
    theirs_length = ns["bone_os"]["length"][0, j]
    # OpenSim: the straight path (3 points, no tangent point), reported = built = straight, 100.40 mm
    assert len(ns["bone_theirs"]) == 3 and (ns["bone_os_owner"] == -1).all()
    assert abs(theirs_length - ns["bone_os"]["path_length"][0, j]) < 1e-9
    assert abs(theirs_length - ns["bone_flag"].straight_length) < 1e-9
    assert abs(theirs_length - 0.10040) < 2e-5
    # its first segment is 9.96 mm or more inside the TMIN ellipsoid, on the active side (x = 13.2 mm)
    assert 9.5e-3 < ns["bone_dip"] < 10.5e-3
    assert 0.010 < ns["bone_deep"][0] < 0.016
    # brachium's replica: the same points; passes 303.19, 100.40, 303.19, 100.40 mm, never stopped;
    # pass 1 wraps TMINhum 227 deg round (the long way)
    assert ns["bone_replica_gap"] < 1e-9
    assert abs(ns["bone_plain"].lengths[0, 0] - theirs_length) < 1e-9
    passes = ns["bone_passes"]
    assert abs(passes[0] - 0.30319) < 1e-3 and abs(passes[2] - passes[0]) < 1e-9
    assert abs(passes[1] - theirs_length) < 1e-9 and abs(passes[3] - theirs_length) < 1e-9
    assert 2.9 < passes[0] / ns["bone_flag"].straight_length < 3.1
    assert ns["bone_stopped"] == 0
    assert (ns["bone_on"] > 0.5).all() and 215 < ns["bone_turn"] < 240
    # checked: repaired by the lifted-quadrant candidate, 103.31 mm (2.91 mm longer), wrapping the
    # TMIN ellipsoid alone with both tangent points on its active side (x = 25.3 and 19.4 mm)
    ours = ns["bone_checked"].lengths[0, 0]
    assert ns["bone_flag"].surface == "TMIN" and ns["bone_checked"].checks.repaired.all()
    assert abs(ours - 0.10331) < 3e-5 and 2.7e-3 < ours - theirs_length < 3.1e-3
    assert {int(w) for w in ns["bone_owner"] if w >= 0} == {0}
    assert (ns["bone_ours"][1:3, 0] > 0.015).all()
    assert abs(ns["bone_drawn_length"] - ours) < 1e-5 and ns["bone_off_plane"] < 1e-9


def _check_implausible_wraps(ns: dict) -> None:
    """TRIlong's and BIClong's wraps that no muscle could take."""
    tri, bic = ns["wraps_sweeps"]["TRIlong"], ns["wraps_sweeps"]["BIClong"]
    for sweep, (low, high), (lo_mm, hi_mm), inside, outside in [
            (tri, (-16.595, -16.517), (8.4, 8.6), 25, 2e-5),
            (bic, (29.503, 29.638), (86.6, 86.9), 45, 5e-4)]:
        assert np.allclose(sweep["band"], (low, high), atol=0.003)        # one band, quoted ends
        wrong = sweep["wrong"]
        assert np.ptp(np.flatnonzero(wrong)) + 1 == wrong.sum() >= inside  # contiguous
        assert lo_mm < sweep["excess"][wrong].min() and sweep["excess"].max() < hi_mm
        assert sweep["outside"] < outside                  # mm: 8 nm and 217 nm quoted
        assert sweep["cached"] < 1e-6                      # getLength = its built path (mm)
    assert np.allclose(ns["wraps_local"][:, 0], [-4.4, -18.6], atol=0.06)      # inactive side, mm
    assert (ns["wraps_local"][:, 0] < 0).all() and ns["wraps_glen"].quadrant == "x"
    assert np.allclose(ns["wraps_beyond"], [95, 204], atol=0.6)                # past its end, mm
    assert np.isclose(ns["wraps_glen"].radius, 0.003) and np.isclose(ns["wraps_glen"].length, 0.03)
