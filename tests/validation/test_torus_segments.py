"""Single segments through tori against OpenSim 4.6 run live (bench/opensim_torus_worker.py).

40 tori (tube and centre-circle radii of MoBL-ARMS's wrist and finger tori and around them),
every quadrant, 100 random segments each that run through or past the hole, from one side of the
torus's plane to the other. This checks OpenSim's closest-point search (MINPACK ``lmdif`` on a
residual that may have no root, where lmdif stops at the minimum of |residual|), its stand-in
cylinder and its choices, away from any one model's postures.
"""

import subprocess
from pathlib import Path

import casadi as ca
import numpy as np

from brachium.path.wrap_torus import wrap_torus

WORKER = Path(__file__).resolve().parents[2] / "bench" / "opensim_torus_worker.py"
QUADRANTS = ["all", "x", "-x", "y", "-y", "z", "-z"]
TOL = 1e-4   # m


def _cases(count=40, segments=100, seed=11):
    rng = np.random.default_rng(seed)
    inner, outer, quadrants, p1, p2 = [], [], [], [], []
    for k in range(count):
        r = rng.uniform(0.004, 0.012)
        big = r * rng.uniform(1.2, 2.5)
        lateral = rng.uniform(-1.5 * big, 1.5 * big, (segments, 2, 2))
        height = rng.uniform(0.5 * r, 1.5 * big, (segments, 2))
        a = np.column_stack([lateral[:, 0], height[:, 0]])
        b = np.column_stack([lateral[:, 1], -height[:, 1]])
        inner.append(r)
        outer.append(big)
        quadrants.append(QUADRANTS[k % len(QUADRANTS)])
        p1.append(a)
        p2.append(b)
    return dict(inner=np.array(inner), outer=np.array(outer), quadrant=np.array(quadrants),
                p1=np.array(p1), p2=np.array(p2))


def _ours(inner, outer, quadrant, starts, ends) -> np.ndarray:
    p1, p2 = ca.SX.sym("p1", 3), ca.SX.sym("p2", 3)
    wrap = wrap_torus(p1, p2, inner_radius=float(inner), outer_radius=float(outer),
                      quadrant=str(quadrant), single_wrap=True)
    wrapped = ca.norm_2(p1 - wrap.r1) + wrap.arc_length + ca.norm_2(wrap.r2 - p2)
    length = ca.if_else(wrap.code > 0, wrapped, ca.norm_2(p1 - p2))
    f = ca.Function("length", [p1, p2], [length]).map(len(starts))
    return np.array(f(starts.T, ends.T)).ravel()


def test_segments_match_opensim(opensim_python, tmp_path):
    cases = _cases()
    np.savez(tmp_path / "cases.npz", **cases)
    subprocess.run([opensim_python, str(WORKER), str(tmp_path / "cases.npz"),
                    str(tmp_path / "out.npy")], check=True, capture_output=True)
    theirs = np.load(tmp_path / "out.npy")
    ours = np.array([_ours(*row) for row in zip(cases["inner"], cases["outer"],
                                                cases["quadrant"], cases["p1"], cases["p2"],
                                                strict=True)])
    straight = np.linalg.norm(cases["p1"] - cases["p2"], axis=2)
    wrapped = theirs > straight + 1e-9
    off = np.abs(ours - theirs) > TOL
    constrained = (cases["quadrant"] != "all")[:, None] & np.ones_like(off)
    print(f"OpenSim wraps {wrapped.sum()} of {wrapped.size}; within 0.1 mm: unconstrained "
          f"{1 - off[~constrained].mean():.2%} of {off[~constrained].size}, constrained "
          f"{1 - off[constrained].mean():.2%} of {off[constrained].size}; "
          f"largest {np.abs(ours - theirs).max() * 1e3:.2f} mm")
    assert wrapped.sum() > 0.2 * wrapped.size
    assert not off[~constrained].any()
    assert off[constrained].mean() <= 0.001     # measured 1 of 3,400 (0.21 mm)
