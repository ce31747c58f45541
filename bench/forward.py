"""Benchmark: 1 s of arm26 at constant excitation 0.5 from the default pose (fibres in
equilibrium), brachium's ``simulate`` against OpenSim 4.6's ``Manager`` in the same run
(OpenSim in bench/opensim_forward_worker.py), states every 10 ms.

The same work on both sides: each tool integrates from the same given state (coordinates,
speeds, activations and brachium's equilibrium fibre lengths); and, once more at the loosest
settings, each starts from the default pose and finds its own fibre equilibrium inside the timed
run (brachium's ``simulate`` without ``fiber_length``; OpenSim's ``Model.equilibrateMuscles``).

Work against precision: OpenSim at accuracy 1e-3 (the Manager's default), 1e-5 and 1e-6, and
brachium (``jit=True``) with CVODES Adams (driven from C on the compiled right-hand side) at
rtol 1e-4 and its default 1e-6 and with its compiled Dormand-Prince (``method="RK45"``) at rtol
2e-5, each with its error: the largest coordinate difference from the same tool's own tight run
(OpenSim 1e-9, brachium Adams rtol 1e-7), over a band of tolerances around the setting's
(``BAND``), as the largest and the median. A ratio is printed for every pair where brachium is at
least as accurate as OpenSim by both, and one at the same nominal tolerance (1e-6). The tools are
timed in turn, in rounds (``ROUNDS``); ratios come with their range over the rounds.

Run:  python bench/forward.py [--reference ../shared/reference]

OpenSim applies non-conservative path forces where an ellipsoid wrap is active (see the README),
so the trajectories are also compared with the ellipsoid wraps removed from both models.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
from results import publish, ratio, seconds
from timing import median_time, timed

import brachium
from brachium.io import write_storage
from brachium.model import WrapEllipsoid
from brachium.motion.forward import _initial_state

REPO = Path(__file__).resolve().parents[1]
EXCITATION = 0.5
TIMEOUT = 120
"""Seconds OpenSim gets per run (without the ellipsoid wraps it sticks at a path kink)."""
REPEATS = 7
"""Each timed setting runs this many times from the same state; the bench takes the median."""
ROUNDS = 5
"""The timings run in this many rounds, brachium's and OpenSim's in turn, so that a slow spell
of the (shared, 2-core) machine falls on both tools; each setting's time is the median of its
rounds' medians."""
OPENSIM_DEFAULT = 1e-3
"""The Manager's default accuracy."""
OPENSIM_ACCURACIES = (OPENSIM_DEFAULT, 1e-5, 1e-6)
OPENSIM_TIGHT = 1e-9
OURS = (("adams", 1e-4, 1e-6), ("RK45", 2e-5, 2e-7), ("adams", 1e-6, 1e-8))
"""brachium's (method, rtol, atol) settings: CVODES Adams and the compiled Dormand-Prince at
loose tolerances, each at least as accurate as OpenSim's default over the band (2026-12-13), and
``simulate``'s default. The first is also timed from the default pose."""
OURS_TIGHT = ("adams", 1e-7, 1e-9)
FROM_POSE = "from the default pose"
"""The timed setting where each tool also finds the fibre equilibrium (brachium: the first of
OURS; OpenSim: its default accuracy)."""
BAND = tuple(1.25 ** (k / 4) for k in range(-4, 5))
"""A setting's error is taken over its tolerance times these factors (1 among them), as the
largest and the median: each tool's error jumps with the tolerance, by where its steps cross
arm26's path kink near t = 0.076 s, so a single tolerance can be lucky (brachium Adams at rtol
1e-4: 9.5e-4 deg; at 1.007e-4: 1.2e-2 deg)."""


def initial_state(model) -> dict[str, np.ndarray]:
    """brachium's initial state from the default pose, as ``simulate``'s ``initial``."""
    n, m = len(brachium.dynamics.free_coordinates(model)), len(model.muscles)
    x0 = _initial_state(model, np.full(m, EXCITATION), {})
    return {"q": x0[:n], "qdot": x0[n:2 * n], "activation": x0[2 * n:2 * n + m],
            "fiber_length": x0[2 * n + m:]}


def opensim_run(model_path, model, work: Path, *flags, accuracy: float = 1e-6
                ) -> tuple[float, np.ndarray]:
    """OpenSim's wall time (s) and coordinates (K, 2) from brachium's initial state (raises
    TimeoutExpired if it does not finish within TIMEOUT)."""
    names, given = brachium.dynamics.free_coordinates(model), initial_state(model)
    start = {"coordinates": dict(zip(names, given["q"].tolist(), strict=True)),
             "speeds": dict(zip(names, given["qdot"].tolist(), strict=True))}
    start |= {key: dict(zip(model.muscle_names, given[key].tolist(), strict=True))
              for key in ("activation", "fiber_length")}
    (work / "initial.json").write_text(json.dumps(start))
    controls = pd.DataFrame(EXCITATION, index=pd.Index([0.0, 1.0], name="time"),
                            columns=model.muscle_names)
    write_storage(controls, work / "controls.sto", name="controls")
    done = subprocess.run([sys.executable, str(Path(__file__).with_name(
        "opensim_forward_worker.py")), str(model_path), str(work / "controls.sto"),
        str(work / "initial.json"), "0", "1", "0.01", str(work / "os.npz"),
        f"--accuracy={accuracy:g}", *flags], capture_output=True, text=True,
        cwd=Path(__file__).parent, timeout=TIMEOUT)
    if done.returncode != 0:
        sys.exit(f"OpenSim worker failed: {done.stderr.strip()[-500:]}")
    out = np.load(work / "os.npz")
    columns = [list(out["names"]).index(f"/jointset/{j}/{c}/value")
               for j, c in (("r_shoulder", "r_shoulder_elev"), ("r_elbow", "r_elbow_flex"))]
    return float(out["wall"]), out["states"][:, columns]


COORDINATES = ["r_shoulder_elev", "r_elbow_flex"]
WARM_UP = 0.5
"""Seconds of untimed brachium runs before each round's timings: its process sat idle while
OpenSim's worker ran, and without them the round's first setting came out up to 30 % slower than
the same work later in the round (OpenSim's worker warms up by loading its model)."""


def warm_up(fn, seconds: float = WARM_UP) -> None:
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        fn()


def median_of_rounds(rounds: list[dict]) -> dict:
    """{setting: time} per round -> {setting: the median time over the rounds}."""
    return {key: float(np.median([r[key] for r in rounds])) for key in rounds[0]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference", type=Path, default=REPO.parent / "shared" / "reference")
    args = parser.parse_args()
    model_path = args.reference / "models" / "arm26.osim"
    model = brachium.load_model(model_path)
    excite = lambda t: np.full(len(model.muscles), EXCITATION)  # noqa: E731
    t_first, _ = timed(lambda: brachium.simulate(model, excite, t_end=1.0, jit=False))
    t_vm, run = timed(lambda: brachium.simulate(model, excite, t_end=1.0, jit=False))
    t_jit_first, _ = timed(lambda: brachium.simulate(model, excite, t_end=1.0, jit=True))

    given = initial_state(model)

    def ours(method, rtol, atol, initial=given):
        """Median wall time (s) of REPEATS runs."""
        return median_time(lambda: brachium.simulate(
            model, excite, t_end=1.0, jit=True, method=method, rtol=rtol, atol=atol,
            initial=initial), REPEATS)

    def coordinates(method, rtol, atol):
        return brachium.simulate(model, excite, t_end=1.0, jit=True, method=method, rtol=rtol,
                                 atol=atol, initial=given).states[COORDINATES].to_numpy()

    q_ours_tight = coordinates(*OURS_TIGHT)
    ours_band = {(method, rtol, atol): [coordinates(method, f * rtol, f * atol) for f in BAND]
                 for method, rtol, atol in OURS}
    plain = model.without_wraps(WrapEllipsoid)
    run_plain = brachium.simulate(plain, excite, t_end=1.0, jit=False)
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        mine_rounds, their_rounds = [], []
        for _ in range(ROUNDS):
            warm_up(lambda: ours(*OURS[0]))
            mine_rounds.append({setting: ours(*setting) for setting in OURS}
                               | {FROM_POSE: ours(*OURS[0], initial=None)})
            repeats = f"--repeats={REPEATS}"
            their_rounds.append({a: opensim_run(model_path, model, work, repeats, accuracy=a)
                                 for a in OPENSIM_ACCURACIES} | {FROM_POSE: opensim_run(
                model_path, model, work, repeats, "--equilibrate", accuracy=OPENSIM_DEFAULT)})
        q_theirs = {a: their_rounds[0][a][1] for a in OPENSIM_ACCURACIES}
        their_times = [{a: r[a][0] for a in r} for r in their_rounds]
        mine = median_of_rounds(mine_rounds)
        theirs = median_of_rounds(their_times)
        mine_pose, theirs_pose = mine.pop(FROM_POSE), theirs.pop(FROM_POSE)
        q_os_tight = opensim_run(model_path, model, work, accuracy=OPENSIM_TIGHT)[1]
        their_band = {a: [q_theirs[a] if f == 1 else
                          opensim_run(model_path, model, work, accuracy=f * a)[1] for f in BAND]
                      for a in OPENSIM_ACCURACIES}
        try:
            q_os_plain = opensim_run(model_path, plain, work, "--without-ellipsoids")[1]
        except subprocess.TimeoutExpired:
            q_os_plain = None
    def errors(band, tight):
        """(largest, median, at the tolerance) coordinate error over the band, degrees."""
        values = [np.degrees(np.abs(q - tight).max()) for q in band]
        return max(values), float(np.median(values)), values[BAND.index(1.0)]

    def round_range(mine_key, their_key) -> str:
        """The ratio's range over the rounds, as '[low-high x]'."""
        ratios = [t[their_key] / m[mine_key] for m, t in zip(mine_rounds, their_times,
                                                             strict=True)]
        return f"[{min(ratios):.1f}-{max(ratios):.1f}x]"

    ours_err = {setting: errors(band, q_ours_tight) for setting, band in ours_band.items()}
    their_err = {a: errors(band, q_os_tight) for a, band in their_band.items()}
    rows = []
    for accuracy, spent in theirs.items():
        note = " (its default)" if accuracy == OPENSIM_DEFAULT else ""
        rows.append([f"OpenSim Manager, RK-Merson, accuracy {accuracy:g}{note}", seconds(spent),
                     "{:.1e} / {:.1e} ({:.1e})".format(*their_err[accuracy])])
    for (method, rtol, atol), spent in mine.items():
        note = " (default)" if (method, rtol) == ("adams", 1e-6) else ""
        rows.append([f"brachium `jit=True`, {method} rtol {rtol:g}, atol {atol:g}{note}",
                     seconds(spent), "{:.1e} / {:.1e} ({:.1e})".format(
                         *ours_err[method, rtol, atol])])
    notes = [f"times: medians of {ROUNDS} rounds (the tools in turn) of the median of {REPEATS} "
             "runs; error: largest coordinate difference (deg) from the tool's own tight run "
             f"(OpenSim accuracy {OPENSIM_TIGHT:g}, brachium rtol {OURS_TIGHT[1]:g}) over the "
             f"tolerance times {len(BAND)} factors from {BAND[0]:g} to {BAND[-1]:g}: largest / "
             "median (at the tolerance alone)"]
    for setting, spent in mine.items():
        method, rtol, _ = setting
        for accuracy, their_seconds in theirs.items():
            if all(o <= t for o, t in zip(ours_err[setting][:2], their_err[accuracy][:2],
                                          strict=True)):
                notes.append(f"brachium {method} rtol {rtol:g} against OpenSim accuracy "
                             f"{accuracy:g}, at least as accurate: "
                             f"{ratio(their_seconds, spent)} {round_range(setting, accuracy)}")
    notes.append(f"{FROM_POSE}, each tool finding its own fibre equilibrium in the timed run: "
                 f"brachium {seconds(mine_pose)}, OpenSim {seconds(theirs_pose)}: "
                 f"{ratio(theirs_pose, mine_pose)} {round_range(FROM_POSE, FROM_POSE)}")
    notes.append(f"at the same nominal tolerance 1e-6: {ratio(theirs[1e-6], mine[OURS[-1]])} "
                 f"(jit), {ratio(theirs[1e-6], t_vm)} (virtual machine, {seconds(t_vm)})")
    notes.append(f"first call: {t_first:.1f} s (builds the ODE functions, once per model); "
                 f"`jit=True` first call {t_jit_first:.1f} s (compiles once, then loads the "
                 "cached library)")
    gap = np.degrees(np.abs(run.states[COORDINATES].to_numpy() - q_theirs[1e-6]).max())
    notes.append(f"largest coordinate difference from OpenSim: {gap:.2f} deg")
    reached = len(run_plain.states)
    plain_note = f"brachium stops at t = {run_plain.states.index[-1]:g} s"
    if q_os_plain is None:
        plain_note += f"; OpenSim did not finish in {TIMEOUT} s"
    else:
        gap_plain = np.degrees(np.abs(run_plain.states[COORDINATES].to_numpy()
                                      - q_os_plain[:reached]).max())
        plain_note += f"; {gap_plain:.3f} deg from OpenSim up to there"
    notes.append(f"with the ellipsoid wraps removed from both: {plain_note}")
    publish("forward", "arm26: forward simulation, 1 s at constant excitation 0.5 from the "
            "default pose (fibres in equilibrium)", ["", "time", "error (deg)"], rows,
            notes=notes)


if __name__ == "__main__":
    main()
