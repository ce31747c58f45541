"""Single segments over ellipsoids against OpenSim 4.6 run live (bench/opensim_segment_worker.py).

60 ellipsoids (prolate along z or x, triaxial, MoBL's thorax), every quadrant, 100 random
segments each with the end points on roughly opposite sides, up to four semi-axes away. This
checks the choices OpenSim's ``WrapEllipsoid`` makes -- wrap plane, which tangent point its
search reaches, far-side wraps -- and its polyline arc, away from any one model's postures.
"""

import numpy as np

from brachium.path.wrap_ellipsoid import wrap_ellipsoid

from .segments import opensim_lengths, our_lengths

QUADRANTS = ["all", "x", "-x", "y", "-y", "z", "-z"]
TOL = 1e-4   # m


def _cases(count=60, segments=100, seed=7):
    rng = np.random.default_rng(seed)
    dimensions, quadrants, p1, p2 = [], [], [], []
    for k in range(count):
        shape = k % 4
        if shape == 0:
            d = np.array([0.01, 0.01, 0.05]) * rng.uniform(0.5, 2)
        elif shape == 1:
            d = rng.uniform(0.01, 0.05, 3)
        elif shape == 2:
            d = np.array([0.03, 0.02, 0.02]) * rng.uniform(0.5, 2)
        else:
            d = np.array([0.1, 0.135, 0.08])
        a = rng.uniform(-4 * d.max(), 4 * d.max(), (segments, 3))
        b = -a + rng.normal(0, d.max(), (segments, 3))
        for p in (a, b):                       # both ends outside the surface
            e = ((p / d) ** 2).sum(axis=1)
            p[e < 1.2] *= (1.2 / e[e < 1.2] ** 0.5)[:, None] * 1.05
        dimensions.append(d)
        quadrants.append(QUADRANTS[k % len(QUADRANTS)])
        p1.append(a)
        p2.append(b)
    return dict(dimensions=np.array(dimensions), quadrant=np.array(quadrants),
                method=np.array(["hybrid"] * count), p1=np.array(p1), p2=np.array(p2))


def test_segments_match_opensim(opensim_python, tmp_path):
    cases = _cases()
    theirs = opensim_lengths(opensim_python, "ellipsoid", cases, tmp_path)
    ours = np.array([our_lengths(lambda p1, p2, d=d, q=q: wrap_ellipsoid(
        p1, p2, dimensions=tuple(d), quadrant=str(q), method="hybrid"), a, b)[0]
        for d, q, a, b in zip(cases["dimensions"], cases["quadrant"], cases["p1"], cases["p2"],
                              strict=True)])
    off = np.abs(ours - theirs) > TOL
    constrained = cases["quadrant"] != "all"
    assert off[~constrained].size >= 800            # measured 900 (9 unconstrained ellipsoids)
    print(f"within 0.1 mm: unconstrained {1 - off[~constrained].mean():.2%} of "
          f"{off[~constrained].size}, constrained {1 - off[constrained].mean():.2%} of "
          f"{off[constrained].size}")
    assert not off[~constrained].any()
    assert off[constrained].mean() <= 0.01      # measured 32 of 5,100 (0.63%)
