"""Benchmark: fitting every muscle path of arm26 with polynomials, brachium against OpenSim 4.6's
PolynomialPathFitter in the same run, and evaluating the fitted model's lengths and moment arms.

The same work on both sides: postures drawn around 21 frames of a sweep of the free coordinates
(20 % to 80 % of their ranges), 20 per frame, within OpenSim's default ±10°; polynomials up to
order 4 (OpenSim tries orders 2 to 4 per muscle and keeps the lowest within its tolerances;
brachium fits order 4); the fitted model written as an .osim file. Each side runs in a fresh
process, timed from outside (interpreter, imports, load, fit, write), brachium with an empty
cache. Then the model OpenSim wrote is evaluated at 1,000 random postures by both: OpenSim
(bench/opensim_geometry_worker.py) and brachium (virtual machine and ``jit=True``; first call
in a fresh process with an empty cache, and warm).

Run:  python bench/path_fit.py [--reference ../shared/reference]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np
from results import publish, ratio, seconds
from timing import timed

import brachium

REPO = Path(__file__).resolve().parents[1]
FRAMES, PER_FRAME = 21, 20


def fresh(args: list[str], cache: Path) -> tuple[float, str]:
    """(wall time (s), stdout) of a new Python process running ``args``, with ``cache`` as its
    cache."""
    env = {**os.environ, "BRACHIUM_CACHE": str(cache), "BRACHIUM_QUIET": "1"}
    env.pop("BRACHIUM_JIT", None)
    started = time.perf_counter()
    done = subprocess.run([sys.executable, *args], check=True, capture_output=True, env=env,
                          text=True)
    return time.perf_counter() - started, done.stdout


def ours_script(model_path: Path, out: Path, jit: bool = False) -> str:
    """brachium's side of the fit, the sweep and sampling as the OpenSim worker's."""
    return textwrap.dedent(f"""
        import numpy as np, warnings, brachium
        warnings.simplefilter("ignore")
        model = brachium.load_model({str(model_path)!r})
        free = [c for c in model.coordinates if not c.locked]
        share = np.linspace(0.2, 0.8, {FRAMES})[:, None]
        lo, hi = np.array([c.range for c in free]).T
        frames = np.tile([c.default_value for c in model.coordinates], ({FRAMES}, 1))
        frames[:, [model.coordinate_index(c.name) for c in free]] = lo + share * (hi - lo)
        fit = brachium.fit_paths(model, order=4, samples={FRAMES * PER_FRAME}, motion=frames,
                                 spread=np.radians(10.0))
        fit.write_osim(model, {str(model_path)!r}, {str(out)!r})
        fit.save({str(out.with_suffix(".json"))!r})
    """)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference", type=Path, default=REPO.parent / "shared" / "reference")
    args = parser.parse_args()
    path = args.reference / "models" / "arm26.osim"
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        theirs_fit, _ = fresh([str(REPO / "bench" / "opensim_path_fitter_worker.py"),
                               str(path), str(tmp / "fit"), str(tmp / "opensim_fit.osim")],
                              tmp / "c0")
        ours_fit, _ = fresh(["-c", ours_script(path, tmp / "ours_fit.osim")], tmp / "c1")
        errors = brachium.PathFit.load(tmp / "ours_fit.json").errors

        model = brachium.load_model(tmp / "opensim_fit.osim")       # OpenSim's fitted paths
        lo, hi = np.array([c.range for c in model.coordinates]).T
        q = lo + (hi - lo) * np.random.default_rng(0).uniform(0.2, 0.8, (1000, len(lo)))
        np.save(tmp / "q.npy", q)
        first_osim, printed = fresh([str(REPO / "bench" / "opensim_geometry_worker.py"),
                                     str(tmp / "opensim_fit.osim"), str(tmp / "q.npy"),
                                     str(tmp / "out.npy")], tmp / "c0")
        t_osim = float(printed.split()[-1])
        theirs = np.load(tmp / "out.npy")
        np.save(tmp / "q.npy", q)
        evaluate = ("import numpy as np, brachium; m = brachium.load_model("
                    f"{str(tmp / 'opensim_fit.osim')!r}); brachium.lengths_and_moment_arms("
                    f"m, np.load({str(tmp / 'q.npy')!r}), jit={{}})")
        first_vm, _ = fresh(["-c", evaluate.format(False)], tmp / "c2")
        first_jit, _ = fresh(["-c", evaluate.format(True)], tmp / "c3")
        vm = timed(lambda: brachium.lengths_and_moment_arms(model, q, jit=False), 5)[0]
        jit = timed(lambda: brachium.lengths_and_moment_arms(model, q, jit=True), 5)[0]
        lengths, arms = brachium.lengths_and_moment_arms(model, q)
        gap = max(np.abs(lengths - theirs[:, :, 0]).max(), np.abs(arms - theirs[:, :, 1:]).max())
    n = len(q)
    publish("path_fit", "arm26: fitting every muscle path (6 muscles, 420 postures around a "
            "sweep, order 4) and evaluating OpenSim's fitted model (1,000 postures)",
            ["work", "OpenSim 4.6", "brachium", "OpenSim / brachium"],
            [["fit + write the .osim, fresh process (brachium: empty cache)", seconds(theirs_fit),
              seconds(ours_fit), ratio(theirs_fit, ours_fit)],
             ["evaluate, first call in a fresh process (brachium: empty cache), virtual "
              "machine", seconds(first_osim), seconds(first_vm), ratio(first_osim, first_vm)],
             ["evaluate, first call in a fresh process (brachium: empty cache), `jit=True`",
              seconds(first_osim), seconds(first_jit), ratio(first_osim, first_jit)],
             ["evaluate, warm, per posture: virtual machine", seconds(t_osim / n),
              seconds(vm / n), ratio(t_osim, vm)],
             ["evaluate, warm, per posture: `jit=True`", seconds(t_osim / n), seconds(jit / n),
              ratio(t_osim, jit)]],
            notes=[f"brachium's fit: RMS length errors {errors.length_rms_mm.min():.3f}–"
                   f"{errors.length_rms_mm.max():.3f} mm at postures not fitted",
                   f"OpenSim's fitted model: brachium within {gap:.1e} m of OpenSim's lengths "
                   "and moment arms",
                   "OpenSim's evaluation is its worker's loop (set coordinates, realize, "
                   "getLength, computeMomentArm), without its process start"])


if __name__ == "__main__":
    main()
