"""Benchmark: arm26 muscle-tendon lengths + moment arms about both coordinates, 6 muscles,
10,000 random postures; brachium (CasADi VM and JIT) against OpenSim 4.6 in the same run.

Run:  python bench/geometry.py [--postures N] [--reference ../shared/reference]
OpenSim runs in a worker process (bench/opensim_geometry_worker.py) started by this script.
Prints wall times, microseconds per posture and the ratios. First-call (compile) time is
reported separately from the steady-state evaluation.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from results import publish, ratio, seconds
from timing import timed

import brachium
from brachium.analysis.geometry import evaluate_geometry
from brachium.compile import compile_model

REPO = Path(__file__).resolve().parents[1]


def opensim_geometry(model_path: Path, q: np.ndarray):
    """Run the OpenSim worker in a separate process (see its docstring for why): its time (s),
    (N, M, 1 + C) lengths and moment arms, and (N, M) lengths of the paths it built."""
    with tempfile.TemporaryDirectory() as tmp:
        postures, out = Path(tmp) / "q.npy", Path(tmp) / "out.npy"
        np.save(postures, q)
        done = subprocess.run([sys.executable, str(Path(__file__).with_name(
            "opensim_geometry_worker.py")), str(model_path), str(postures), str(out),
            "--path-length"],
            capture_output=True, text=True)
        if done.returncode != 0:
            raise ImportError(done.stderr.strip().splitlines()[-1])
        built = np.load(Path(tmp) / "out_path.npy")
        return float(done.stdout.split()[-1]), np.load(out), built


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--postures", type=int, default=10_000)
    parser.add_argument("--reference", type=Path, default=REPO.parent / "shared" / "reference")
    args = parser.parse_args()
    path = args.reference / "models" / "arm26.osim"
    model = brachium.load_model(path)
    lo, hi = np.array([c.range for c in model.coordinates]).T
    q = lo + (hi - lo) * np.random.default_rng(0).random((args.postures, len(lo)))
    n = len(q)

    start = time.perf_counter()
    vm = compile_model(model, jit=False)
    evaluate_geometry(vm, q[:10])
    first_vm = time.perf_counter() - start
    t_vm = timed(lambda: evaluate_geometry(vm, q), 3)[0]

    with tempfile.TemporaryDirectory() as cache:
        os.environ["BRACHIUM_CACHE"] = cache          # a cold cache: time the C compilation
        start = time.perf_counter()
        compile_model(model, jit=True)
        first_jit = time.perf_counter() - start
        compile_model.cache_clear()                   # as a later process: load from the cache
        start = time.perf_counter()
        jit = compile_model(model, jit=True)
        evaluate_geometry(jit, q[:10])
        cached_jit = time.perf_counter() - start
        t_jit = timed(lambda: evaluate_geometry(jit, q), 3)[0]
    lengths, _ = evaluate_geometry(jit, q)

    backend = "AVX2, 4 postures per instruction" if jit.batch is not None else "CasADi C code"
    try:
        t_osim, osim_out, built = opensim_geometry(path, q)
    except ImportError as err:
        print(f"OpenSim comparison unavailable ({err}); pip install 'brachium[opensim]'")
        t_osim, osim_out, built = None, None, None
    rows = [["OpenSim 4.6", "—", seconds(t_osim and t_osim / n), "1×" if t_osim else "—"],
            ["brachium, virtual machine (`jit=False`)", f"{first_vm:.2f} s (build)",
             seconds(t_vm / n), ratio(t_osim, t_vm)],
            [f"brachium, `jit=True` ({backend})",
             f"{first_jit:.1f} s (C compile); {cached_jit:.2f} s from the cache",
             seconds(t_jit / n), ratio(t_osim, t_jit)]]
    notes = []
    if built is not None:
        reported = np.abs(lengths - osim_out[:, :, 0])
        own_path = np.abs(lengths - built)
        notes.append("lengths within 0.05 mm of OpenSim's reported length / of the length of the "
                     "path it built: " + ", ".join(
                         f"{name} {np.mean(reported[:, j] < 5e-5):.2%} / "
                         f"{np.mean(own_path[:, j] < 5e-5):.2%}"
                         for j, name in enumerate(model.muscle_names))
                     + " of postures (the rest: 'Where OpenSim is wrong', validation.md)")
    publish("geometry", f"arm26: lengths + moment arms about both coordinates, 6 muscles, {n:,} "
            "random postures", ["", "first call", "per posture", "vs OpenSim"], rows, notes=notes)


if __name__ == "__main__":
    main()
