"""brachium.path.lmdif against MINPACK itself (scipy.optimize.leastsq wraps lmdif)."""

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import leastsq

from brachium.path.lmdif import lmdif_1d

SETTINGS = dict(ftol=1e-4, xtol=1e-4, factor=0.2)     # OpenSim's WrapTorus
FULL = dict(trials=16, lmpar_iterations=3)             # enough for MINPACK's own stop


def _minpack(function, x0, ftol, xtol, factor):
    return leastsq(lambda x: [function(x[0])], [x0], ftol=ftol, xtol=xtol, gtol=0.0,
                   maxfev=500, epsfcn=0.0, factor=factor)[0][0]


def _torus_residual(p1, p2, radius):
    """OpenSim's closest-point residual along p1->p2 (with its factor-2 slip); numbers or SX."""
    n = (p2 - p1) / ca.norm_2(p2 - p1)
    c2, c3 = 2 * ca.dot(p1, n), p1[0] * n[0] + p1[1] * n[1]
    c4, c5 = n[0] ** 2 + n[1] ** 2, p1[0] ** 2 + p1[1] ** 2
    return lambda u: c2 + 2 * u - 2 * radius * (2 * c4 * u + 2 * c3) / ca.sqrt(
        u * u * c4 + 2 * c3 * u + c5)


def _ours(function, x0, **settings):
    return float(ca.evalf(lmdif_1d(function, x0, **FULL, **settings)))


def test_torus_searches_match_minpack():
    """Lines through and past a torus's hole, both search directions: where the residual has a
    root and where lmdif stalls at a minimum of |residual|."""
    rng = np.random.default_rng(3)
    radius = rng.uniform(0.005, 0.02, 300)
    a = np.column_stack([rng.uniform(-1.5, 1.5, (300, 2)), rng.uniform(0.3, 1.5, 300)])
    b = np.column_stack([rng.uniform(-1.5, 1.5, (300, 2)), -rng.uniform(0.3, 1.5, 300)])
    a, b = a * radius[:, None], b * radius[:, None]
    start, end, r = ca.SX.sym("start", 3), ca.SX.sym("end", 3), ca.SX.sym("r")
    residual = _torus_residual(start, end, r)
    search = ca.Function("search", [start, end, r],
                         [lmdif_1d(residual, 0.0, **SETTINGS, **FULL),
                          lmdif_1d(residual, 0.0, **SETTINGS)])        # the torus's default
    ours, short = (np.array(v).ravel() for v in search.map(300)(a.T, b.T, radius))
    theirs = np.zeros(300)
    stalled = 0
    for k in range(300):
        g = _torus_residual(a[k], b[k], radius[k])
        theirs[k] = _minpack(lambda u, g=g: float(g(u)), 0.0, **SETTINGS)
        stalled += abs(float(g(theirs[k]))) > 1e-8
    assert stalled > 10           # the hard case is sampled
    assert np.abs(ours - theirs).max() < 1e-9
    assert (np.abs(short - theirs) < 1e-6).mean() >= 0.99


@pytest.mark.parametrize("function, x0", [
    (lambda x: x**3 - 2 * x + 2, 0.0),          # no root reachable: stalls near x = 0.8
    (lambda x: x**3 - 2 * x + 2, 1.5),
    (lambda x: np.tanh(x - 3) if isinstance(x, float) else ca.tanh(x - 3), 0.0),
    (lambda x: (x - 1) ** 2 + 0.1, 4.0),        # minimum without root
    (lambda x: 5 * x - 2, 0.0),
])
def test_other_functions_match_minpack(function, x0):
    for ftol, xtol, factor in ((1e-4, 1e-4, 0.2), (1e-8, 1e-8, 100.0)):
        theirs = _minpack(function, x0, ftol, xtol, factor)
        ours = _ours(function, x0, ftol=ftol, xtol=xtol, factor=factor)
        assert ours == pytest.approx(theirs, abs=1e-8, rel=1e-8)   # 16 trials cap the tight case
