"""Benchmark: MoBL-ARMS, 1,000 random postures of the 7 independent coordinates -- assemble the
coupled coordinates, all 50 muscle-tendon lengths and the moment arms about the 7 independent
coordinates; brachium against OpenSim 4.6 in the same run (OpenSim in a worker process,
bench/opensim_mobl_worker.py).

Run:  python bench/mobl_geometry.py [--postures N] [--reference ../shared/reference]

OpenSim's work per posture: set 7 coordinates, assemble, 50 lengths, then ``computeMomentArm``
of all muscles about elbow_flexion (the work in ../shared/reference/README.md) or about all 7.
brachium computes everything in one call (coupling inside the expression, moment arms by AD).
Also: model load + compile against OpenSim's load + ``initSystem``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

import brachium
from brachium.compile import compile_model

REPO = Path(__file__).resolve().parents[1]
INDEPENDENT = ("elv_angle", "shoulder_elv", "shoulder_rot", "elbow_flexion", "pro_sup",
               "deviation", "flexion")


def opensim_times(model_path: Path, picks: np.ndarray) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        np.save(Path(tmp) / "p.npy", picks)
        (Path(tmp) / "names.txt").write_text(" ".join(INDEPENDENT))
        done = subprocess.run([sys.executable, str(Path(__file__).with_name(
            "opensim_mobl_worker.py")), str(model_path), str(Path(tmp) / "p.npy"),
            str(Path(tmp) / "names.txt")], capture_output=True, text=True)
        if done.returncode != 0:
            raise ImportError(done.stderr.strip().splitlines()[-1])
        return json.loads(done.stdout.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--postures", type=int, default=1000)
    parser.add_argument("--reference", type=Path, default=REPO.parent / "shared" / "reference")
    args = parser.parse_args()
    path = args.reference / "models" / "MOBL_ARMS_41.osim"
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = brachium.load_model(path)
    load = time.perf_counter() - start
    lo = np.array([model.coordinate(n).range[0] for n in INDEPENDENT])
    hi = np.array([model.coordinate(n).range[1] for n in INDEPENDENT])
    picks = lo + (hi - lo) * np.random.default_rng(1).random((args.postures, len(INDEPENDENT)))
    q = np.tile([c.default_value for c in model.coordinates], (args.postures, 1))
    q[:, [model.coordinate_index(n) for n in INDEPENDENT]] = picks
    print(f"MoBL-ARMS, {args.postures} postures, 50 muscles, moment arms about 7 coordinates")
    start = time.perf_counter()
    vm = compile_model(model)
    compile_vm = time.perf_counter() - start
    start = time.perf_counter()
    jit = compile_model(model, jit=True)
    compile_jit = time.perf_counter() - start
    rows = {}
    start = time.perf_counter()
    vm.geometry.map(args.postures)(q.T)
    rows["brachium VM"] = time.perf_counter() - start
    if jit.batch is not None:
        jit.batch(q)                    # warm
        start = time.perf_counter()
        jit.batch(q)
        rows["brachium jit=True"] = time.perf_counter() - start
    try:
        theirs = opensim_times(path, picks)
    except ImportError as error:
        print(f"OpenSim not run: {error}")
        theirs = None
    print(f"load: brachium {load:.3f} s + compile {compile_vm:.1f} s (VM), jit {compile_jit:.1f} s"
          " (cached on disk after the first run)")
    if theirs:
        print(f"load: OpenSim load + initSystem {theirs['load_init_s']:.3f} s")
        rows["OpenSim lengths only"] = theirs["lengths_s"]
        rows["OpenSim + elbow moment arms"] = theirs["elbow_arms_s"]
        rows["OpenSim + moment arms about 7"] = theirs["all_arms_s"]
    for name, seconds in rows.items():
        line = f"{name:32s} {seconds:8.3f} s  {seconds / args.postures * 1e6:9.1f} us/posture"
        if theirs and name.startswith("brachium"):
            line += (f"  {theirs['elbow_arms_s'] / seconds:6.1f}x vs OpenSim (elbow arms), "
                     f"{theirs['all_arms_s'] / seconds:6.1f}x (arms about 7)")
        print(line)


if __name__ == "__main__":
    main()
