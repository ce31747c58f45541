"""Benchmark: static optimization of the arm26 tutorial motion (121 frames, OpenSim's problem:
Σ a², rigid-tendon strength at the filtered speeds, activation >= 0.01), brachium against
OpenSim 4.6's StaticOptimization tool in the same run (OpenSim in bench/opensim_so_worker.py,
best of 3 of ``tool.run()``), with the ratios and the optimality of both answers.

Run:  python bench/static_optimization.py [--reference ../shared/reference] [--mobl]

With --mobl also MoBL-ARMS (50 muscles, thorax locked, 1 N·m reserves on the 7 free
coordinates) along the reference's synthetic 1 s arm elevation (101 frames): brachium's SLS and
EALS (two muscles' "EMG": SLS activations of DELT2 and BIClong) per frame against OpenSim's
StaticOptimization on the same setup (one run: it takes about half a minute).

brachium's times cover the whole job from the motion table: smoothing, inverse dynamics, muscle
geometry, strengths and the 121 QPs. "first call" includes building the CasADi functions;
"built" is a second call (as in a batch of trials); "jit" uses machine-code geometry
(``jit=True``, compiled once and cached on disk), best of 30 runs and their median (a 4 ms run
is at the mercy of the machine's other work; OpenSim's 0.5 s runs average it out).
Optimality: the mean of Σ a² per frame, and the largest violation of the joint moments
(brachium's own inverse dynamics; OpenSim's activations are put into the same equations, with
its strengths, so its violation includes the differences between the two tools' inputs).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from results import publish, ratio, seconds
from timing import median_time, timed

import brachium
from brachium.io.storage import read_storage

REPO = Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference", type=Path, default=REPO.parent / "shared" / "reference")
    parser.add_argument("--mobl", action="store_true")
    args = parser.parse_args()
    arm26(args.reference)
    if args.mobl:
        mobl(args.reference)


def opensim_so(setup, files, work, extra=()):
    done = subprocess.run([sys.executable, str(REPO / "bench" / "opensim_so_worker.py"),
                           "--setup", str(setup), "--files", *map(str, files), "--out",
                           str(work), *extra], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"OpenSim worker failed: {done.stderr.strip()[-500:]}")
    return float(done.stdout.split()[-1])


def mobl(ref):
    import warnings

    folder = ref / "opensim" / "mobl_so"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = brachium.load_model(ref / "models" / "MOBL_ARMS_41.osim")
    thorax = ["r_x", "r_y", "r_z", "t_x", "t_y", "t_z"]
    model = model.with_locked(thorax)
    motion = read_storage(folder / "mobl_synthetic_motion.mot")
    reserves = dict.fromkeys(["elv_angle", "shoulder_elv", "shoulder_rot", "elbow_flexion",
                              "pro_sup", "deviation", "flexion"], 1.0)
    run = lambda **kw: brachium.static_optimization(model, motion, cost="activation",  # noqa: E731
                                                    reserves=reserves, **kw)
    t_first, sls = timed(lambda: run(jit=False))
    t_vm, _ = timed(lambda: run(jit=False))
    run(jit=True)
    t_jit, sls = timed(lambda: run(jit=True), repeat=3)
    emg = sls.activations[["DELT2", "BIClong"]]
    run(jit=True, emg=emg)
    t_eals, eals = timed(lambda: run(jit=True, emg=emg), repeat=3)
    with tempfile.TemporaryDirectory() as work:
        t_osim = opensim_so(folder / "mobl_Setup_SO_locked_reserves7.xml",
                            [ref / "models" / "MOBL_ARMS_41.osim",
                             folder / "mobl_synthetic_motion.mot", folder / "mobl_reserves7.xml"],
                            work, ["--repeat", "1", "--lock", "MOBL_ARMS_41_thorax_locked.osim",
                                   *thorax])
    n = len(motion)
    publish("static_optimization_mobl", f"MoBL-ARMS: static optimization, {n} frames, 50 muscles "
            "+ 7 reserves (OpenSim's formulation, thorax locked)", COLUMNS,
            _rows(t_osim, n, [("brachium SLS, first call (virtual machine)", t_first),
                              ("brachium SLS, built (virtual machine)", t_vm),
                              ("brachium SLS, `jit=True`", t_jit),
                              (f"brachium EALS, `jit=True` (ε = {eals.epsilon:.3g})", t_eals)]))


COLUMNS = ["", "time", "per frame", "vs OpenSim"]


def _rows(t_osim: float, frames: int, ours: list[tuple[str, float]]) -> list[list[str]]:
    """OpenSim's row, then one per (name, time) of ours: time, per frame, ratio."""
    return [["OpenSim 4.6, StaticOptimization tool", seconds(t_osim), seconds(t_osim / frames),
             "1×"]] + [[name, seconds(t), seconds(t / frames), ratio(t_osim, t)]
                       for name, t in ours]


def arm26(ref):
    model_path = ref / "models" / "arm26.osim"
    ik_path = ref / "arm26" / "OutputReference" / "InverseKinematics" / "arm26_InverseKinematics.mot"
    setup = ref / "arm26" / "OutputReference" / "StaticOptimization" / "arm26_Setup_StaticOptimization.xml"
    run = lambda model, **kw: brachium.static_optimization(model, read_storage(ik_path),  # noqa: E731
                                                           cost="activation", **kw)
    t_first, _ = timed(lambda: run(brachium.load_model(model_path), jit=False))
    model = brachium.load_model(model_path)
    t_built, ours = timed(lambda: run(model, jit=False), repeat=5)
    run(model, jit=True)                                  # compile (or load the cache)
    t_jit, _ = timed(lambda: run(model, jit=True), repeat=30)
    t_jit_median = median_time(lambda: run(model, jit=True), 30)
    with tempfile.TemporaryDirectory() as work:
        t_osim = opensim_so(setup, [model_path, ik_path], work)
        theirs_a = read_storage(Path(work) / "so_activation.sto")[model.muscle_names].to_numpy()
        theirs_f = read_storage(Path(work) / "so_force.sto")[model.muscle_names].to_numpy()
    a = ours.activations[model.muscle_names].to_numpy()
    problem = ours.problem
    violation = lambda forces: np.abs(np.einsum("kcm,km->kc", problem.moment_arms,  # noqa: E731
                                                forces) - problem.tau).max()
    n = len(a)
    rows = _rows(t_osim, n, [("brachium, first call (virtual machine)", t_first),
                             ("brachium, built (virtual machine)", t_built),
                             ("brachium, `jit=True`, best of 30", t_jit),
                             ("brachium, `jit=True`, median of 30", t_jit_median)])
    publish("static_optimization", f"arm26 tutorial: static optimization, {n} frames "
            "(OpenSim's formulation: activations squared, rigid-tendon strengths)", COLUMNS, rows,
            notes=[f"mean Σa² per frame: brachium {np.mean((a ** 2).sum(1)):.6f}, OpenSim "
                   f"{np.mean((theirs_a ** 2).sum(1)):.6f}",
                   "largest joint-moment violation (N·m): brachium "
                   f"{violation(ours.forces.to_numpy()):.2e}, OpenSim {violation(theirs_f):.2e}"])


if __name__ == "__main__":
    main()
