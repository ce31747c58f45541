"""Single segments through tori against OpenSim 4.6 run live (bench/opensim_segment_worker.py).

40 tori (tube and centre-circle radii of MoBL-ARMS's wrist and finger tori and around them),
every quadrant, 100 random segments each that run through or past the hole, from one side of the
torus's plane to the other. This checks OpenSim's closest-point search (MINPACK ``lmdif`` on a
residual that may have no root, where lmdif stops at the minimum of |residual|), its stand-in
cylinder and its choices, away from any one model's postures.
"""

import numpy as np

from brachium.path.wrap_torus import wrap_torus

from .segments import opensim_lengths, our_lengths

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


def test_segments_match_opensim(opensim_python, tmp_path):
    cases = _cases()
    theirs = opensim_lengths(opensim_python, "torus", cases, tmp_path)
    ours = np.array([our_lengths(lambda p1, p2, r=r, big=big, q=q: wrap_torus(
        p1, p2, inner_radius=float(r), outer_radius=float(big), quadrant=str(q),
        single_wrap=True), a, b)[0]
        for r, big, q, a, b in zip(cases["inner"], cases["outer"], cases["quadrant"],
                                   cases["p1"], cases["p2"], strict=True)])
    straight = np.linalg.norm(cases["p1"] - cases["p2"], axis=2)
    wrapped = theirs > straight + 1e-9
    off = np.abs(ours - theirs) > TOL
    constrained = (cases["quadrant"] != "all")[:, None] & np.ones_like(off)
    print(f"OpenSim wraps {wrapped.sum()} of {wrapped.size}; within 0.1 mm: unconstrained "
          f"{1 - off[~constrained].mean():.2%} of {off[~constrained].size}, constrained "
          f"{1 - off[constrained].mean():.2%} of {off[constrained].size}; "
          f"largest {np.abs(ours - theirs).max() * 1e3:.2f} mm")
    assert wrapped.sum() > 0.2 * wrapped.size
    assert off[~constrained].size >= 500            # measured 600
    assert not off[~constrained].any()
    assert np.abs(ours - theirs)[~constrained].max() < 2e-5     # measured 4.9e-6
    assert off[constrained].mean() <= 0.001     # measured 1 of 3,400 (0.21 mm)
