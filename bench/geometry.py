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
    vm = compile_model(model)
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

    print(f"arm26, {n} postures, lengths + moment arms about both coordinates, 6 muscles")
    print(f"brachium first call: VM build {first_vm:.2f} s; JIT build + C compile {first_jit:.2f} s, "
          f"later runs (library cached on disk) {cached_jit:.2f} s")
    print(f"brachium VM : {t_vm:.4f} s  ({t_vm / n * 1e6:.2f} us/posture)")
    backend = "AVX2, 4 postures per instruction" if jit.batch is not None else "CasADi C code"
    print(f"brachium JIT: {t_jit:.4f} s  ({t_jit / n * 1e6:.2f} us/posture; {backend})")
    try:
        t_osim, osim_out, built = opensim_geometry(path, q)
    except ImportError as err:
        print(f"OpenSim comparison unavailable ({err}); pip install 'brachium[opensim]'")
        return
    print(f"OpenSim 4.6 : {t_osim:.4f} s  ({t_osim / n * 1e6:.2f} us/posture)")
    print(f"ratio OpenSim/brachium: VM {t_osim / t_vm:.1f}x, JIT {t_osim / t_jit:.1f}x")
    reported = np.abs(lengths - osim_out[:, :, 0])
    own_path = np.abs(lengths - built)
    print("length within 0.05 mm of OpenSim's reported length / of the length of its built path:")
    for j, name in enumerate(model.muscle_names):
        worst = int(own_path[:, j].argmax())
        print(f"  {name:<9} {np.mean(reported[:, j] < 5e-5):7.2%} / {np.mean(own_path[:, j] < 5e-5):7.2%}"
              f" of postures; worst vs built path {own_path[worst, j] * 1e3:7.3f} mm at "
              f"{np.degrees(q[worst]).round(1)} deg")
    print("  (README, 'Where OpenSim is wrong', classifies the postures above 0.05 mm)")


if __name__ == "__main__":
    main()
