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
from results import publish, ratio, seconds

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
    vm = compile_model(model, jit=False)
    _ = vm.geometry                     # built when first asked for: the build, not the work
    compile_vm = time.perf_counter() - start
    start = time.perf_counter()
    jit = compile_model(model, jit=True)
    compile_jit = time.perf_counter() - start
    rows = {}
    start = time.perf_counter()
    vm.geometry.map(args.postures)(q.T)
    rows["brachium, virtual machine"] = time.perf_counter() - start
    if jit.batch is not None:
        jit.batch(q)                    # warm
        start = time.perf_counter()
        jit.batch(q)
        rows["brachium, `jit=True`"] = time.perf_counter() - start
    try:
        theirs = opensim_times(path, picks)
    except ImportError as error:
        print(f"OpenSim not run: {error}")
        theirs = None
    n = args.postures
    if theirs:
        rows["OpenSim 4.6, lengths only"] = theirs["lengths_s"]
        rows["OpenSim 4.6, + elbow moment arms"] = theirs["elbow_arms_s"]
        rows["OpenSim 4.6, + moment arms about 7"] = theirs["all_arms_s"]
    all_arms = theirs["all_arms_s"] if theirs else None
    elbow = theirs["elbow_arms_s"] if theirs else None
    table = [[name, seconds(t / n), ratio(all_arms, t) if name.startswith("brachium") else "",
              ratio(elbow, t) if name.startswith("brachium") else ""]
             for name, t in rows.items()]
    notes = [f"load: brachium {load:.3f} s; building the virtual machine's functions "
             f"{compile_vm:.1f} s; `jit=True` {compile_jit:.1f} s (from the cache where it is "
             "filled; the first compile is in compiled-code.md)"]
    if theirs:
        notes.append(f"OpenSim's load + initSystem {theirs['load_init_s']:.3f} s")
    publish("mobl_geometry", f"MoBL-ARMS: {n:,} random postures of the 7 independent coordinates, "
            "50 lengths + moment arms about the 7",
            ["", "per posture", "vs OpenSim, same work", "vs OpenSim, elbow arms only"], table,
            notes=notes)


if __name__ == "__main__":
    main()
