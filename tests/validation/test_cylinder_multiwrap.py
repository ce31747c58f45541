"""A segment over a cylinder in a path with several wraps, against OpenSim 4.6 run live
(bench/opensim_segment_worker.py): 1,600 random segments over 8 cylinders (radius 5-25 mm,
constrained quadrants and one unconstrained).

With several wraps OpenSim slides the tangent points along the axis until the muscle line is
tangent to the helix. Where it wraps the long way round (its ``long_wrap``) that iteration runs
off: its length is then longer than the tangent path, by up to two orders of magnitude. We put
the tangent points at the exact tangency (``wrap_cylinder``), which is where OpenSim's iteration
ends whenever it converges. Measured, and asserted, on both sides.
"""

import casadi as ca
import numpy as np

from brachium.path.segment_wrap import WRAPPED
from brachium.path.wrap_cylinder import wrap_cylinder

from .segments import opensim_lengths, our_lengths

QUADRANTS = ["x", "-x", "y", "-y", "x", "-y", "all", "y"]
SEGMENTS = 200
TOL = 1e-4   # m


def _cases(seed=5):
    rng = np.random.default_rng(seed)
    count = len(QUADRANTS)
    radius = rng.uniform(0.005, 0.025, count)
    ends = [rng.uniform(-0.08, 0.08, (count, SEGMENTS, 3)) for _ in range(2)]
    for p in ends:
        p[..., 2] *= 0.3
        for k in range(count):                 # both ends outside the cylinder
            rho = np.hypot(p[k, :, 0], p[k, :, 1])
            near = rho < 1.3 * radius[k]
            p[k, near, :2] *= (1.3 * radius[k] / rho[near])[:, None]
    return dict(radius=radius, length=np.full(count, 0.3), quadrant=np.array(QUADRANTS),
                p1=ends[0], p2=ends[1])


def _ours(radius, length, quadrant, starts, ends):
    """Lengths and 0/1 long-way wrap per segment."""
    def surface(p1, p2):
        return wrap_cylinder(p1, p2, radius=radius, length=length, quadrant=str(quadrant),
                             single_wrap=False)
    return our_lengths(surface, starts, ends,
                       lambda wrap: [wrap.long_wrap * (wrap.code >= WRAPPED)])


def test_long_way_wraps_are_tangent(tmp_path):
    """Analytic check of our side: with the helix angle fixed, moving either tangent point along
    the axis does not shorten the path (P1-r1 straight, helix, r2-P2 straight) to first order."""
    cases = _cases()
    a, b = ca.SX.sym("a", 3), ca.SX.sym("b", 3)
    gradients = []
    for radius, length, quadrant, starts, ends in zip(cases["radius"], cases["length"],
                                                      cases["quadrant"], cases["p1"],
                                                      cases["p2"], strict=True):
        wrap = wrap_cylinder(a, b, radius=radius, length=length, quadrant=str(quadrant),
                             single_wrap=False)
        turn = ca.sqrt(ca.fmax(wrap.arc_length**2 - (wrap.r2[2] - wrap.r1[2]) ** 2, 0))
        z1, z2 = ca.SX.sym("z1"), ca.SX.sym("z2")
        moved1 = ca.vertcat(wrap.r1[0], wrap.r1[1], z1)
        moved2 = ca.vertcat(wrap.r2[0], wrap.r2[1], z2)
        path = ca.norm_2(a - moved1) + ca.sqrt(turn**2 + (z2 - z1) ** 2) + ca.norm_2(moved2 - b)
        grad = ca.substitute(ca.gradient(path, ca.vertcat(z1, z2)), ca.vertcat(z1, z2),
                             ca.vertcat(wrap.r1[2], wrap.r2[2]))
        keep = wrap.long_wrap * (wrap.code >= WRAPPED)
        f = ca.Function("grad", [a, b], [ca.norm_inf(grad) * keep, keep]).map(len(starts))
        g, k = (np.array(x).ravel() for x in f(starts.T, ends.T))
        gradients.append(g[k == 1])
    gradients = np.concatenate(gradients)
    assert len(gradients) > 100
    assert gradients.max() < 1e-12                  # measured 2.6e-16 (roundoff)


def test_multiwrap_cylinder_against_opensim(opensim_python, tmp_path):
    cases = _cases()
    theirs = opensim_lengths(opensim_python, "cylinder", cases, tmp_path).ravel()
    ours, long_way = (np.concatenate(x) for x in zip(*[
        _ours(r, n, q, a, b) for r, n, q, a, b in zip(
            cases["radius"], cases["length"], cases["quadrant"], cases["p1"], cases["p2"],
            strict=True)], strict=True))
    long_way = long_way == 1
    off = np.abs(ours - theirs) > TOL
    ratio = theirs[off] / ours[off]
    print(f"short way: {(~off[~long_way]).sum()} of {(~long_way).sum()} within 0.1 mm; long way: "
          f"OpenSim off at {off[long_way].sum()} of {long_way.sum()}, longer by "
          f"{ratio.min():.2f}x to {ratio.max():.0f}x")
    assert (~long_way).sum() >= 1000                # measured 1,379 of 1,600
    assert not off[~long_way].any()
    assert np.abs(ours - theirs)[~long_way].max() < 3e-6       # measured 4.7e-7
    assert long_way.sum() > 100 and off[long_way].sum() > 50       # measured 109 of 221
    assert (ratio > 1).all()                                       # OpenSim always longer
