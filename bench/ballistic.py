"""Benchmark: the minimum-time elbow flexion of arm26 (shoulder fixed at 0, rest at 0.1 rad to
rest at 1.6 rad), brachium against OpenSim Moco 4.6 with the same formulation in the same run
(Moco in bench/moco_min_time_worker.py), and the ejc ballistic problem alone.

Formulation (both): De Groote-Fregly muscles with rigid tendons made from arm26's Thelen
muscles (activation smoothing 0.1, Moco's default), Hermite-Simpson on 40 intervals with the
midpoint controls the mean of the interval's end controls, objective t_f + 0.01 ∫ Σ e² dt,
t_f in [0.01, 1] s, elbow in its range, speed within ±50 rad/s, activations and excitations in
[0, 1] (activations free at both ends), IPOPT with a limited-memory Hessian. brachium starts
from its linear guess, Moco from the midpoints of the bounds. brachium's time includes compiling
the freshly loaded model (the first solve); a second solve on the compiled model is shown too.
Moco's is ``study.solve()``.

Run:  python bench/ballistic.py [--reference ../shared/reference] [--intervals 40]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import brachium
from brachium.muscle.replace import degroote_muscles
from brachium.optimal_control import OptimalControlProblem, solve
from brachium.optimal_control.ballistic import EJC_END, EJC_START
from brachium.optimal_control.minimum_time import minimum_time

REPO = Path(__file__).resolve().parents[1]


def arm26_problem(model, intervals):
    elbow = "r_elbow_flex"
    model = degroote_muscles(model.with_locked(["r_shoulder_elev"]), activation_smoothing=0.1)
    return OptimalControlProblem(model, final_time=(0.01, 1.0),
                                 initial={elbow: 0.1, f"{elbow}_u": 0.0},
                                 final={elbow: 1.6, f"{elbow}_u": 0.0},
                                 effort_weight=0.01, nodes=intervals, scheme="hermite-simpson")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference", type=Path, default=REPO.parent / "shared" / "reference")
    parser.add_argument("--intervals", type=int, default=40)
    args = parser.parse_args()
    began = time.perf_counter()
    model = brachium.load_model(args.reference / "models" / "arm26.osim")
    problem = arm26_problem(model, args.intervals)
    ours = solve(problem)
    total = time.perf_counter() - began
    again = solve(problem)
    with tempfile.TemporaryDirectory() as work:
        done = subprocess.run([sys.executable, str(REPO / "bench" / "moco_min_time_worker.py"),
                               "--model", str(args.reference / "models" / "arm26.osim"),
                               "--intervals", str(args.intervals), "--out",
                               str(Path(work) / "moco.csv")], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"Moco worker failed: {done.stderr.strip()[-500:]}")
    moco = json.loads(done.stdout.strip().splitlines()[-1])
    began = time.perf_counter()
    ejc = minimum_time(brachium.load_model("ejc"), EJC_START, EJC_END, nodes=args.intervals)
    t_ejc = time.perf_counter() - began
    print(f"arm26 elbow minimum time, {args.intervals} Hermite-Simpson intervals")
    print(f"{'':24s}{'t_f (s)':>10s}{'iterations':>12s}{'solve (s)':>11s}  status")
    print(f"{'OpenSim Moco 4.6':24s}{moco['final_time']:10.5f}{moco['iterations']:12d}"
          f"{moco['solve_seconds']:11.2f}  {moco['status']}")
    print(f"{'brachium (first solve)':24s}{ours.final_time:10.5f}{ours.iterations:12d}"
          f"{total:11.2f}  {ours.status} (model compile included)")
    print(f"{'brachium (compiled)':24s}{again.final_time:10.5f}{again.iterations:12d}"
          f"{again.solve_seconds:11.2f}  {again.status}")
    print(f"t_f brachium / Moco: {ours.final_time / moco['final_time']:.4f}; "
          f"time ratio Moco / brachium: {moco['solve_seconds'] / total:.2f}x")
    print(f"ejc ballistic: t_f {ejc.final_time:.4f} s, {ejc.iterations} iterations, "
          f"{t_ejc:.1f} s, {ejc.status}")


if __name__ == "__main__":
    main()
