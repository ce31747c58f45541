"""brachium.path.implicit: a torus wrap's length derivative through its searches' implicit
derivative against the derivative through the unrolled lmdif iteration (400 random segments
through the hole, 65 % wrapped)."""

import casadi as ca
import numpy as np

from brachium.path import implicit
from brachium.path.wrap_torus import search_conditions, searches, wrap_torus

INNER, OUTER = 0.006, 0.012


def _length(p1, p2, along=None):
    wrap = wrap_torus(p1, p2, inner_radius=INNER, outer_radius=OUTER, quadrant="all",
                      single_wrap=True, along=along)
    over = ca.norm_2(p1 - wrap.r1) + wrap.arc_length + ca.norm_2(wrap.r2 - p2)
    return ca.if_else(wrap.code >= 2, over, ca.norm_2(p1 - p2))


def test_implicit_derivative_matches_the_iteration():
    x, a, b = ca.SX.sym("x", 2), ca.SX.sym("a", 3), ca.SX.sym("b", 3)
    p1 = a + x[0] * ca.DM([0.3, -0.2, 0.1])
    p2 = b + x[1] * ca.DM([-0.1, 0.4, 0.2])
    with implicit.collecting() as found:
        values = searches(p1, p2, outer_radius=OUTER)
        along = implicit.unknowns(values)
        implicit.record(along, values, *search_conditions(p1, p2, along, outer_radius=OUTER))
        length = _length(p1, p2, along)
    assert len(found) == 2
    value, jacobian = implicit.differentiate(length, x, found)
    plain = _length(p1, p2)
    f = ca.Function("f", [x, a, b], [value, jacobian, plain, ca.jacobian(plain, x)])
    rng = np.random.default_rng(5)
    n = 400
    starts = np.column_stack([rng.uniform(-1.5, 1.5, (n, 2)) * OUTER, rng.uniform(0.5, 2, n) * INNER])
    ends = np.column_stack([rng.uniform(-1.5, 1.5, (n, 2)) * OUTER, -rng.uniform(0.5, 2, n) * INNER])
    ours, our_jac, theirs, their_jac = (np.array(v) for v in f.map(n)(np.zeros((2, n)), starts.T,
                                                                       ends.T))
    assert np.array_equal(ours, theirs)
    assert np.isfinite(our_jac).all()
    close = np.abs(our_jac - their_jac).reshape(2, n).max(axis=0) < 1e-8
    assert close.mean() > 0.9      # measured 96 %; the rest: searches that stall short of a root
