"""Shared by the single-segment wrap tests: our length of a segment over one surface, and
OpenSim's (bench/opensim_segment_worker.py, run live in its own process)."""

import subprocess
from pathlib import Path

import casadi as ca
import numpy as np

from brachium.path.segment_wrap import WRAPPED

WORKER = Path(__file__).resolve().parents[2] / "bench" / "opensim_segment_worker.py"


def wrapped_length(wrap, p1, p2):
    """Path length p1 -> r1, surface arc, r2 -> p2 where the segment wraps, else straight."""
    over = ca.norm_2(p1 - wrap.r1) + wrap.arc_length + ca.norm_2(wrap.r2 - p2)
    return ca.if_else(wrap.code >= WRAPPED, over, ca.norm_2(p1 - p2))


def our_lengths(surface, starts, ends, extra=lambda wrap: []):
    """(N,) lengths of segments starts -> ends (N, 3) over ``surface(p1, p2)`` (a SegmentWrap),
    followed by any ``extra(wrap)`` outputs, each (N,)."""
    p1, p2 = ca.SX.sym("p1", 3), ca.SX.sym("p2", 3)
    wrap = surface(p1, p2)
    f = ca.Function("length", [p1, p2], [wrapped_length(wrap, p1, p2), *extra(wrap)])
    return [np.array(x).ravel() for x in f.map(len(starts)).call([starts.T, ends.T])]


def opensim_lengths(opensim_python, kind: str, cases: dict, folder: Path) -> np.ndarray:
    """OpenSim's lengths (K, N) of the cases' segments over the surfaces of ``kind``."""
    np.savez(folder / "cases.npz", **cases)
    subprocess.run([opensim_python, str(WORKER), kind, str(folder / "cases.npz"),
                    str(folder / "out.npy")], check=True, capture_output=True)
    return np.load(folder / "out.npy")
