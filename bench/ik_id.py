"""Benchmark: the arm26 tutorial's inverse kinematics from the markers (121 frames) and inverse
dynamics with OpenSim's 6 Hz low-pass, brachium and OpenSim 4.6's tools in the same run (OpenSim
in bench/opensim_motion_worker.py), with the ratios.

Run:  python bench/ik_id.py [--reference ../shared/reference]

OpenSim's tools load their model each time, so each OpenSim time includes a model load (the
median of OPENSIM_REPEATS runs in one process, the first of which also warms it up); the
brachium times are given with the model load and the building of its CasADi functions (first
call), with the functions built (later calls, as in a batch of trials) and with ``jit=True``
(the solver step and the dynamics as machine code, compiled once and cached on disk).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

from results import publish, ratio, seconds
from timing import median_time, timed

import brachium
from brachium.io import read_trc

REPO = Path(__file__).resolve().parents[1]
OPENSIM_REPEATS = 7
"""OpenSim's tools run this many times in one process; the bench takes the median."""


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference", type=Path, default=REPO.parent / "shared" / "reference")
    args = parser.parse_args()
    model_path = args.reference / "models" / "arm26.osim"
    markers_path = args.reference / "arm26" / "InverseKinematics" / "arm26_elbow_flex.trc"
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        t_ik, ik = timed(lambda: brachium.inverse_kinematics(brachium.load_model(model_path),
                                                             read_trc(markers_path)))
        model = brachium.load_model(model_path)
        ik.to_mot(model, work / "ik.mot")
        t_id, _ = timed(lambda: brachium.inverse_dynamics(model, work / "ik.mot"))
        ik_built = lambda **kw: brachium.inverse_kinematics(model, read_trc(markers_path), **kw)  # noqa: E731
        id_built = lambda **kw: brachium.inverse_dynamics(model, work / "ik.mot", **kw)  # noqa: E731
        t_ik2, t_id2 = median_time(ik_built), median_time(id_built)
        ik_built(jit=True), id_built(jit=True)               # compile (or load the cache)
        t_ik3 = median_time(lambda: ik_built(jit=True))
        t_id3 = median_time(lambda: id_built(jit=True))
        done = subprocess.run([sys.executable, str(Path(__file__).with_name(
            "opensim_motion_worker.py")), str(model_path), str(markers_path), str(work),
            str(OPENSIM_REPEATS)],
            capture_output=True, text=True, cwd=Path(__file__).parent)
        if done.returncode != 0:
            sys.exit(f"OpenSim worker failed: {done.stderr.strip()[-500:]}")
        o_ik, o_id = (float(v) for v in done.stdout.split()[-2:])
    rows = []
    for name, first, built, jit, theirs in (
            ("inverse kinematics", t_ik, t_ik2, t_ik3, o_ik),
            ("inverse dynamics", t_id, t_id2, t_id3, o_id),
            ("IK + ID", t_ik + t_id, t_ik2 + t_id2, t_ik3 + t_id3, o_ik + o_id)):
        rows.append([name, seconds(theirs), seconds(first), seconds(built), seconds(jit),
                     f"{ratio(theirs, first)} / {ratio(theirs, built)} / {ratio(theirs, jit)}"])
    publish("ik_id", "arm26 tutorial: inverse kinematics (121 frames) and inverse dynamics (6 Hz)",
            ["", "OpenSim 4.6", "brachium first call", "built", "`jit=True`",
             "vs OpenSim: first / built / jit"], rows,
            notes=["built and `jit=True`: medians of 30 runs in one process; OpenSim: median of "
                   f"{OPENSIM_REPEATS} runs of its tools in one process"])


if __name__ == "__main__":
    main()
