"""Benchmark: the arm26 tutorial pipeline -- inverse kinematics from the markers (121 frames),
inverse dynamics with OpenSim's 6 Hz low-pass, and a 1 s muscle-driven forward simulation from
the tutorial's static-optimization controls (relative tolerance 1e-6 in both) -- brachium and
OpenSim 4.6 in the same run (OpenSim in bench/opensim_motion_worker.py), with the ratios.

Run:  python bench/motion.py [--reference ../shared/reference]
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
    tutorial = args.reference / "arm26"
    markers_path = tutorial / "InverseKinematics" / "arm26_elbow_flex.trc"
    controls = (tutorial / "OutputReference" / "ForwardDynamics" / "PhysiologicalResults"
                / "arm26_controls.sto")
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        t_ik, ik = timed(lambda: brachium.inverse_kinematics(brachium.load_model(model_path),
                                                             read_trc(markers_path)))
        model = brachium.load_model(model_path)
        ik.to_mot(model, work / "ik.mot")
        t_id, _ = timed(lambda: brachium.inverse_dynamics(model, work / "ik.mot"))
        t_ik2, _ = timed(lambda: brachium.inverse_kinematics(model, read_trc(markers_path)))
        t_id2, _ = timed(lambda: brachium.inverse_dynamics(model, work / "ik.mot"))
        t_build, _ = timed(lambda: brachium.simulate(model, controls, t_end=0.01))
        t_fd, run = timed(lambda: brachium.simulate(model, controls, t_end=1.0))
        t_jit_first, _ = timed(lambda: brachium.simulate(model, controls, t_end=0.01, jit=True))
        t_jit, run_jit = timed(lambda: brachium.simulate(model, controls, t_end=1.0, jit=True))
        gap = (run_jit.states - run.states).abs().to_numpy().max()
        done = subprocess.run([sys.executable, str(Path(__file__).with_name(
            "opensim_motion_worker.py")), str(model_path), str(markers_path), str(controls),
            str(work)], capture_output=True, text=True, cwd=Path(__file__).parent)
        if done.returncode != 0:
            sys.exit(f"OpenSim worker failed: {done.stderr.strip()[-500:]}")
        o_ik, o_id, o_fd = (float(v) for v in done.stdout.split()[-3:])
    print("arm26 tutorial (121 frames; forward 1 s, rtol 1e-6); times include model load")
    print(f"{'':24s}{'brachium':>12s}{'OpenSim 4.6':>14s}{'ratio':>9s}")
    for name, ours, theirs in (("inverse kinematics", t_ik, o_ik), ("inverse dynamics", t_id, o_id),
                               ("forward simulation", t_fd, o_fd),
                               ("forward, jit=True", t_jit, o_fd)):
        print(f"{name:24s}{ours:11.3f}s{theirs:13.3f}s{theirs / ours:8.2f}x")
    print(f"again, functions built: inverse kinematics {t_ik2:.3f} s ({o_ik / t_ik2:.2f}x), "
          f"inverse dynamics {t_id2:.3f} s ({o_id / t_id2:.2f}x)")
    print(f"forward: first call builds the ODE functions ({t_build:.1f} s, once per model); "
          f"jit=True first call {t_jit_first:.1f} s (compiles or loads the cached library); "
          f"states agree to {gap:.1e}; {run.message}")


if __name__ == "__main__":
    main()
