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
    t_vm, _ = timed(lambda: run_protocol(ejc, protocol), 3)
    t_ejc, result = timed(lambda: run_protocol(ejc, protocol, jit=True), 3)
    k = int(result.moment.argmax())
    print(f"ejc flexion at full supination, 141 angles: first call (jit build) {first:.2f} s, "
          f"then {t_ejc * 1e3:.1f} ms with jit=True ({t_ejc / 141 * 1e6:.0f} us/angle), "
          f"{t_vm * 1e3:.1f} ms without; peak {result.moment[k]:.1f} N m at "
          f"{result.angles_deg[k]:g} deg")

    arm26 = brachium.load_model(args.reference / "models" / "arm26.osim")
    angles = np.arange(0.0, 131.0)
    q = np.column_stack([np.zeros_like(angles), np.radians(angles)])
    groups = {"flexors": FLEXORS}
    brachium.max_isometric_moment(arm26, q, "r_elbow_flex", groups=groups, jit=True)
    t_ours, strength = timed(lambda: brachium.max_isometric_moment(
        arm26, q, "r_elbow_flex", groups=groups, jit=True), 3)
    ours = strength.group_moment["flexors"]
    print(f"arm26 flexor curve, 131 angles: brachium (jit=True, compiled library cached) "
          f"{t_ours * 1e3:.1f} ms ({t_ours / 131 * 1e6:.0f} us/angle)")
    try:
        t_osim, theirs = opensim_flexor_curve(args.reference / "models" / "arm26.osim", angles)
    except ImportError as err:
        print(f"OpenSim comparison unavailable ({err}); pip install 'brachium[opensim]'")
        return
    print(f"arm26 flexor curve, 131 angles: OpenSim 4.6 {t_osim * 1e3:.1f} ms "
          f"({t_osim / 131 * 1e6:.0f} us/angle); ratio {t_osim / t_ours:.1f}x")
    diff = np.abs(ours - theirs) / np.abs(theirs)
    print(f"  largest relative difference {diff.max():.2%} at {angles[diff.argmax()]:g} deg "
          "(OpenSim's computeMomentArm for BRA near full extension, see README)")


if __name__ == "__main__":
    main()
