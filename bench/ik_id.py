"""Benchmark: the arm26 tutorial's inverse kinematics from the markers (121 frames) and inverse
dynamics with OpenSim's 6 Hz low-pass, brachium and OpenSim 4.6's tools in the same run (OpenSim
in bench/opensim_motion_worker.py), with the ratios.

Run:  python bench/ik_id.py [--reference ../shared/reference]

OpenSim's tools load their model each time, so each OpenSim time includes a model load; the
brachium times are given with the model load and the building of its CasADi functions (first
call) and with the functions built (a second call, as in a batch of trials).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import brachium
from brachium.io import read_trc

REPO = Path(__file__).resolve().parents[1]


def timed(fn):
    start = time.perf_counter()
    result = fn()
    return time.perf_counter() - start, result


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
        t_ik2, _ = timed(lambda: brachium.inverse_kinematics(model, read_trc(markers_path)))
        t_id2, _ = timed(lambda: brachium.inverse_dynamics(model, work / "ik.mot"))
        done = subprocess.run([sys.executable, str(Path(__file__).with_name(
            "opensim_motion_worker.py")), str(model_path), str(markers_path), str(work)],
            capture_output=True, text=True, cwd=Path(__file__).parent)
        if done.returncode != 0:
            sys.exit(f"OpenSim worker failed: {done.stderr.strip()[-500:]}")
        o_ik, o_id = (float(v) for v in done.stdout.split()[-2:])
    print("arm26 tutorial, 121 frames")
    print(f"{'':28s}{'first call':>12s}{'built':>10s}{'OpenSim 4.6':>13s}{'ratio (built)':>15s}")
    for name, first, built, theirs in (("inverse kinematics", t_ik, t_ik2, o_ik),
                                       ("inverse dynamics", t_id, t_id2, o_id),
                                       ("IK + ID", t_ik + t_id, t_ik2 + t_id2, o_ik + o_id)):
        print(f"{name:28s}{first:11.4f}s{built:9.4f}s{theirs:12.4f}s{theirs / built:13.1f}x"
              f"   (first call {theirs / first:.1f}x)")


if __name__ == "__main__":
    main()
