"""Benchmark: maximum isometric elbow-flexion moment curves.

1. ejc: the flexion-at-full-supination protocol on a 1-degree grid over 0-140 deg.
2. arm26: the flexor-group curve at shoulder 0 on a 1-degree grid over 0-130 deg, brachium and
   OpenSim 4.6 in the same run (OpenSim in bench/opensim_strength_worker.py), with the ratio.

Run:  python bench/strength.py [--reference ../shared/reference]
"""

from __future__ import annotations

import argparse
import dataclasses
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from results import publish, ratio, seconds
from timing import timed

import brachium
from brachium.analysis.protocols import run_protocol

REPO = Path(__file__).resolve().parents[1]
FLEXORS = ["BIClong", "BICshort", "BRA"]


def opensim_flexor_curve(model_path: Path, angles: np.ndarray):
    with tempfile.TemporaryDirectory() as tmp:
        np.save(Path(tmp) / "a.npy", angles)
        done = subprocess.run([sys.executable, str(Path(__file__).with_name(
            "opensim_strength_worker.py")), str(model_path), str(Path(tmp) / "a.npy"),
            str(Path(tmp) / "out.npy")], capture_output=True, text=True)
        if done.returncode != 0:
            raise ImportError(done.stderr.strip().splitlines()[-1])
        return float(done.stdout.split()[-1]), np.load(Path(tmp) / "out.npy")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference", type=Path, default=REPO.parent / "shared" / "reference")
    args = parser.parse_args()

    ejc = brachium.load_model("ejc")
    protocol = dataclasses.replace(brachium.PROTOCOLS["ejc"]["flexion_supinated"],
                                   angles_deg=tuple(float(a) for a in range(0, 141)))
    start = time.perf_counter()
    run_protocol(ejc, protocol, jit=True)
    first = time.perf_counter() - start
    t_vm, _ = timed(lambda: run_protocol(ejc, protocol, jit=False), 3)
    t_ejc, result = timed(lambda: run_protocol(ejc, protocol, jit=True), 3)
    k = int(result.moment.argmax())

    arm26 = brachium.load_model(args.reference / "models" / "arm26.osim")
    angles = np.arange(0.0, 131.0)
    q = np.column_stack([np.zeros_like(angles), np.radians(angles)])
    groups = {"flexors": FLEXORS}
    brachium.max_isometric_moment(arm26, q, "r_elbow_flex", groups=groups, jit=True)
    t_ours, strength = timed(lambda: brachium.max_isometric_moment(
        arm26, q, "r_elbow_flex", groups=groups, jit=True), 3)
    ours = strength.group_moment["flexors"]
    try:
        t_osim, theirs = opensim_flexor_curve(args.reference / "models" / "arm26.osim", angles)
    except ImportError as err:
        print(f"OpenSim comparison unavailable ({err}); pip install 'brachium[opensim]'")
        t_osim, theirs = None, None
    rows = [["ejc flexion at full supination, 141 angles", "—",
             f"{seconds(t_ejc)} (`jit=True`; first call {first:.2f} s); {seconds(t_vm)} "
             "on the virtual machine", "—"],
            ["arm26 flexor curve, 131 angles", seconds(t_osim),
             f"{seconds(t_ours)} (`jit=True`, cached)", ratio(t_osim, t_ours)]]
    notes = [f"ejc peak {result.moment[k]:.1f} N m at {result.angles_deg[k]:g} deg"]
    if theirs is not None:
        diff = np.abs(ours - theirs) / np.abs(theirs)
        notes.append(f"arm26: largest relative difference from OpenSim {diff.max():.2%} at "
                     f"{angles[diff.argmax()]:g} deg (OpenSim's computeMomentArm for BRA near "
                     "full extension, validation.md)")
    publish("strength", "Maximum isometric moment curves (fibres equilibrated at each angle)",
            ["", "OpenSim 4.6", "brachium", "vs OpenSim"], rows, notes=notes)


if __name__ == "__main__":
    main()
