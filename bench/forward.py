"""Benchmark: 1 s of arm26 at constant excitation 0.5 from the default pose (fibres in
equilibrium), brachium's ``simulate`` against OpenSim 4.6's ``Manager`` in the same run
(OpenSim in bench/opensim_forward_worker.py, from the same initial state), with the ratios and
the largest coordinate difference. Both at relative accuracy 1e-6, states every 10 ms.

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
from pathlib import Path

import numpy as np
import pandas as pd
from timing import median_time, timed

import brachium
from brachium.io import write_storage
from brachium.model import WrapEllipsoid
from brachium.motion.forward import _initial_state

REPO = Path(__file__).resolve().parents[1]
EXCITATION = 0.5
TIMEOUT = 120
OPENSIM_REPEATS = 7
"""OpenSim's Manager runs this many times from the same state; the bench takes the median."""
"""Seconds OpenSim gets per run (without the ellipsoid wraps it sticks at a path kink)."""


def opensim_run(model_path, model, work: Path, *flags) -> tuple[float, np.ndarray] | None:
    """OpenSim's wall time (s) and coordinates (K, 2) from brachium's initial state; None if it
    does not finish within TIMEOUT."""
    names = brachium.dynamics.free_coordinates(model)
    x0 = _initial_state(model, np.full(len(model.muscles), EXCITATION), {})
    n, m = len(names), len(model.muscles)
    start = {"coordinates": dict(zip(names, x0[:n].tolist(), strict=True)),
             "speeds": dict(zip(names, x0[n:2 * n].tolist(), strict=True)),
             "activation": dict(zip(model.muscle_names, x0[2 * n:2 * n + m].tolist(),
                                    strict=True)),
             "fiber_length": dict(zip(model.muscle_names, x0[2 * n + m:].tolist(), strict=True))}
    (work / "initial.json").write_text(json.dumps(start))
    controls = pd.DataFrame(EXCITATION, index=pd.Index([0.0, 1.0], name="time"),
                            columns=model.muscle_names)
    write_storage(controls, work / "controls.sto", name="controls")
    done = subprocess.run([sys.executable, str(Path(__file__).with_name(
        "opensim_forward_worker.py")), str(model_path), str(work / "controls.sto"),
        str(work / "initial.json"), "0", "1", "0.01", str(work / "os.npz"), "--accuracy=1e-6",
        *flags], capture_output=True, text=True, cwd=Path(__file__).parent, timeout=TIMEOUT)
    if done.returncode != 0:
        sys.exit(f"OpenSim worker failed: {done.stderr.strip()[-500:]}")
    out = np.load(work / "os.npz")
    columns = [list(out["names"]).index(f"/jointset/{j}/{c}/value")
               for j, c in (("r_shoulder", "r_shoulder_elev"), ("r_elbow", "r_elbow_flex"))]
    return float(out["wall"]), out["states"][:, columns]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference", type=Path, default=REPO.parent / "shared" / "reference")
    args = parser.parse_args()
    model_path = args.reference / "models" / "arm26.osim"
    model = brachium.load_model(model_path)
    excite = lambda t: np.full(len(model.muscles), EXCITATION)  # noqa: E731
    rows = {}
    t_first, _ = timed(lambda: brachium.simulate(model, excite, t_end=1.0))
    rows["brachium (VM)"], run = timed(lambda: brachium.simulate(model, excite, t_end=1.0))
    t_jit_first, _ = timed(lambda: brachium.simulate(model, excite, t_end=1.0, jit=True))
    rows["brachium jit=True"] = median_time(                  # median of 7 runs
        lambda: brachium.simulate(model, excite, t_end=1.0, jit=True), 7)
    plain = model.without_wraps(WrapEllipsoid)
    run_plain = brachium.simulate(plain, excite, t_end=1.0)
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        theirs, q_os = opensim_run(model_path, model, work, f"--repeats={OPENSIM_REPEATS}")
        try:
            _, q_os_plain = opensim_run(model_path, plain, work, "--without-ellipsoids")
        except subprocess.TimeoutExpired:
            q_os_plain = None
    coordinates = ["r_shoulder_elev", "r_elbow_flex"]
    gap = np.degrees(np.abs(run.states[coordinates].to_numpy() - q_os).max())
    reached = len(run_plain.states)
    plain_note = f"brachium stops at t = {run_plain.states.index[-1]:g} s ({run_plain.message})"
    if q_os_plain is None:
        plain_note += f"; OpenSim did not finish in {TIMEOUT} s"
    else:
        gap_plain = np.degrees(np.abs(run_plain.states[coordinates].to_numpy()
                                      - q_os_plain[:reached]).max())
        plain_note += f"; {gap_plain:.3f} deg from OpenSim up to there"
    print("arm26, 1 s at constant excitation 0.5 from the default pose, rtol 1e-6")
    print(f"{'':22s}{'time':>9s}  ratio (OpenSim Manager {theirs:.3f} s, median of "
          f"{OPENSIM_REPEATS})")
    for name, seconds in rows.items():
        print(f"{name:22s}{seconds:8.3f}s  {theirs / seconds:6.2f}x")
    print(f"first call: {t_first:.1f} s (builds the ODE functions, once per model); jit=True "
          f"first call {t_jit_first:.1f} s (compiles once, then loads the cached library)")
    print(f"largest coordinate difference from OpenSim: {gap:.2f} deg ({run.message})")
    print(f"with the ellipsoid wraps removed from both: {plain_note}")


if __name__ == "__main__":
    main()
