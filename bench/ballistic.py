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

With --compliant, also the same problem with compliant tendons in both (fibre damping 0; Moco's
implicit tendon dynamics, normalised tendon force in [0, 5]; Moco takes about 20 minutes on 2
cores); without it, brachium's compliant solve alone.

Run:  python bench/ballistic.py [--reference ../shared/reference] [--intervals 40] [--compliant]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from results import publish, ratio, seconds

import brachium
from brachium.muscle.replace import degroote_muscles
from brachium.optimal_control import OptimalControlProblem, solve
from brachium.optimal_control.ballistic import EJC_END, EJC_START
from brachium.optimal_control.minimum_time import minimum_time

REPO = Path(__file__).resolve().parents[1]


def arm26_problem(model, intervals, compliant=False):
    """The problem above; ``compliant``: compliant tendons (fibre damping 0, as the worker's
    --compliant), activations and fibre lengths free at both ends."""
    elbow = "r_elbow_flex"
    model = degroote_muscles(model.with_locked(["r_shoulder_elev"]), activation_smoothing=0.1,
                             rigid_tendon=not compliant, fiber_damping=0.0 if compliant else None)
    return OptimalControlProblem(model, final_time=(0.01, 1.0),
                                 initial={elbow: 0.1, f"{elbow}_u": 0.0},
                                 final={elbow: 1.6, f"{elbow}_u": 0.0},
                                 effort_weight=0.01, nodes=intervals, scheme="hermite-simpson")


def moco(model_path: Path, intervals: int, compliant: bool) -> dict:
    """Moco's summary (final_time, iterations, status, solve_seconds) from its worker."""
    with tempfile.TemporaryDirectory() as work:
        done = subprocess.run([sys.executable, str(REPO / "bench" / "moco_min_time_worker.py"),
                               "--model", str(model_path.resolve()), "--intervals",
                               str(intervals), "--out", str(Path(work) / "moco.csv"),
                               *(["--compliant"] if compliant else [])],
                              capture_output=True, text=True, cwd=work)
    if done.returncode != 0:
        sys.exit(f"Moco worker failed: {done.stderr.strip()[-500:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def row(name, t_f, iterations, spent, status) -> list:
    return [name, f"{t_f:.5f}", str(iterations), seconds(spent), status]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference", type=Path, default=REPO.parent / "shared" / "reference")
    parser.add_argument("--intervals", type=int, default=40)
    parser.add_argument("--compliant", action="store_true",
                        help="also compliant tendons in both (Moco takes about 20 minutes)")
    args = parser.parse_args()
    path = args.reference / "models" / "arm26.osim"
    began = time.perf_counter()
    model = brachium.load_model(path)
    problem = arm26_problem(model, args.intervals)
    ours = solve(problem)
    total = time.perf_counter() - began
    again = solve(problem)
    theirs = moco(path, args.intervals, False)
    rows = [row("OpenSim Moco 4.6", theirs["final_time"], theirs["iterations"],
                theirs["solve_seconds"], theirs["status"]),
            row("brachium, first solve (model build included)", ours.final_time,
                ours.iterations, total, ours.status),
            row("brachium, again", again.final_time, again.iterations, again.solve_seconds,
                again.status)]
    notes = [f"final time brachium / Moco: {ours.final_time / theirs['final_time']:.4f}; "
             f"time, Moco / brachium's first solve: {ratio(theirs['solve_seconds'], total)}"]
    compliant = solve(arm26_problem(model, args.intervals, compliant=True))
    rows.append(row("brachium, compliant tendons", compliant.final_time, compliant.iterations,
                    compliant.solve_seconds, compliant.status))
    if args.compliant:
        theirs = moco(path, args.intervals, True)
        rows.append(row("Moco 4.6, compliant tendons", theirs["final_time"],
                        theirs["iterations"], theirs["solve_seconds"], theirs["status"]))
        notes.append(f"compliant: final time brachium / Moco "
                     f"{compliant.final_time / theirs['final_time']:.4f}; time "
                     f"{ratio(theirs['solve_seconds'], compliant.solve_seconds)}")
    began = time.perf_counter()
    ejc = minimum_time(brachium.load_model("ejc"), EJC_START, EJC_END, nodes=args.intervals)
    t_ejc = time.perf_counter() - began
    rows.append(row("brachium, ejc ballistic (seed 000)", ejc.final_time, ejc.iterations, t_ejc,
                    ejc.status))
    publish("ballistic", f"Minimum-time movement (arm26 elbow, against Moco; ejc), "
            f"{args.intervals} Hermite-Simpson intervals",
            ["", "final time (s)", "iterations", "solve", "status"], rows, notes=notes)


if __name__ == "__main__":
    main()
