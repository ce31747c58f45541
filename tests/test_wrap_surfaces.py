"""Wrap surfaces against analytic cases: a planar wrap round a cylinder, a helix (unrolled
cylinder), a great-circle wrap round a sphere; and the no-wrap / inside codes."""

import casadi as ca
import numpy as np
import pytest

from brachium.path.segment_wrap import INSIDE_RADIUS, MANDATORY_WRAP, NO_WRAP
from brachium.path.wrap_cylinder import wrap_cylinder
from brachium.path.wrap_ellipsoid import wrap_ellipsoid


def _evaluate(result, p1, p2):
    code, r1, r2, arc = (np.array(ca.evalf(v)).ravel()
                         for v in (result.code, result.r1, result.r2, result.arc_length))
    total = np.linalg.norm(p1 - r1) + arc[0] + np.linalg.norm(r2 - p2)
    return int(code[0]), r1, r2, total


def _round_wrap(p1, p2, radius):
    """Tangent lengths plus the arc between the tangent points, about the origin, in the plane."""
    d1, d2 = np.linalg.norm(p1), np.linalg.norm(p2)
    between = np.arccos(p1 @ p2 / (d1 * d2))
    arc = radius * (between - np.arccos(radius / d1) - np.arccos(radius / d2))
    return np.sqrt(d1**2 - radius**2) + arc + np.sqrt(d2**2 - radius**2)


@pytest.mark.parametrize("single", [True, False])
def test_cylinder_planar_wrap(single):
    r = 0.02
    p1, p2 = np.array([-0.1, -0.005, 0.0]), np.array([0.08, -0.012, 0.0])
    code, r1, r2, total = _evaluate(
        wrap_cylinder(ca.DM(p1), ca.DM(p2), radius=r, length=0.2, quadrant="all",
                      single_wrap=single), p1, p2)
    assert code == MANDATORY_WRAP
    assert np.hypot(*r1[:2]) == pytest.approx(r) and np.hypot(*r2[:2]) == pytest.approx(r)
    assert r1[1] < 0 and r2[1] < 0           # round the side the straight line passes
    assert total == pytest.approx(_round_wrap(p1[:2], p2[:2], r), rel=1e-12)


def test_cylinder_helix_is_a_straight_line_unrolled():
    r = 0.02
    p1, p2 = np.array([-0.1, -0.005, -0.01]), np.array([0.08, -0.012, 0.015])
    code, _, _, total = _evaluate(
        wrap_cylinder(ca.DM(p1), ca.DM(p2), radius=r, length=0.2, quadrant="all",
                      single_wrap=False), p1, p2)
    planar = _round_wrap(p1[:2], p2[:2], r)
    assert code == MANDATORY_WRAP
    assert total == pytest.approx(np.hypot(planar, p2[2] - p1[2]), rel=1e-12)   # measured 0


def test_cylinder_codes():
    r = 0.02
    miss = wrap_cylinder(ca.DM([-0.1, 0.03, 0]), ca.DM([0.1, 0.03, 0]), radius=r, length=0.2,
                         quadrant="all", single_wrap=True)
    inside = wrap_cylinder(ca.DM([0.0, 0.01, 0]), ca.DM([0.1, 0.03, 0]), radius=r, length=0.2,
                           quadrant="all", single_wrap=True)
    assert float(ca.evalf(miss.code)) == NO_WRAP
    assert float(ca.evalf(inside.code)) == INSIDE_RADIUS


@pytest.mark.parametrize("method", ["hybrid", "midpoint", "axial"])
def test_sphere_great_circle_wrap(method):
    R = 0.02
    p1, p2 = np.array([-0.06, -0.004, 0.01]), np.array([0.05, -0.006, -0.012])
    code, r1, r2, total = _evaluate(
        wrap_ellipsoid(ca.DM(p1), ca.DM(p2), dimensions=(R, R, R), quadrant="all",
                       method=method), p1, p2)
    assert code == MANDATORY_WRAP
    assert np.linalg.norm(r1) == pytest.approx(R, rel=1e-12)          # measured 1.7e-16
    # the wrap plane contains the centre: a great circle
    normal = np.cross(p1, p2)
    assert abs(r1 @ normal) < 1e-18 and abs(r2 @ normal) < 1e-18     # 1.7e-21 (|normal| 3e-3)
    # OpenSim's arc: int(chord / 1 mm) equal-angle chords of the great circle
    d1, d2 = np.linalg.norm(p1), np.linalg.norm(p2)
    angle = np.arccos(p1 @ p2 / (d1 * d2)) - np.arccos(R / d1) - np.arccos(R / d2)
    n = np.floor(2 * R * np.sin(angle / 2) / 1e-3)
    polyline = n * 2 * R * np.sin(angle / (2 * n))
    tangents = np.sqrt(d1**2 - R**2) + np.sqrt(d2**2 - R**2)
    assert total == pytest.approx(tangents + polyline, rel=3e-9)      # measured 3.2e-10
    assert total == pytest.approx(_round_wrap(p1, p2, R), rel=2e-5)   # and close to the true arc


def test_ellipsoid_codes():
    dims = (0.035, 0.02, 0.02)
    miss = wrap_ellipsoid(ca.DM([-0.1, 0.05, 0]), ca.DM([0.1, 0.05, 0]), dimensions=dims,
                          quadrant="all", method="hybrid")
    inside = wrap_ellipsoid(ca.DM([0.0, 0.0, 0.0]), ca.DM([0.1, 0.05, 0]), dimensions=dims,
                            quadrant="all", method="hybrid")
    assert float(ca.evalf(miss.code)) == NO_WRAP
    assert float(ca.evalf(inside.code)) == INSIDE_RADIUS


@pytest.mark.parametrize("quadrant", ["all", "x", "-y", "+z"])
def test_cheap_wrap_tests_never_miss_a_wrap(quadrant):
    """Where the cheap test a compiled path branches on (``*_may_wrap``, ellipsoid code) says a
    segment cannot wrap, the full wrap gives no wrap, at 2,000 random segments near each surface
    (both answers occur)."""
    from brachium.path.wrap_cylinder import cylinder_may_wrap
    from brachium.path.wrap_ellipsoid import ellipsoid_code
    from brachium.path.wrap_sphere import sphere_may_wrap, wrap_sphere

    p1, p2 = ca.SX.sym("p1", 3), ca.SX.sym("p2", 3)
    shapes = {
        "cylinder": (cylinder_may_wrap(p1, p2, radius=0.02, length=0.06, quadrant=quadrant),
                     wrap_cylinder(p1, p2, radius=0.02, length=0.06, quadrant=quadrant,
                                   single_wrap=False).code),
        "sphere": (sphere_may_wrap(p1, p2, radius=0.02),
                   wrap_sphere(p1, p2, radius=0.02, quadrant=quadrant).code),
        "ellipsoid": (ellipsoid_code(p1, p2, dimensions=(0.03, 0.02, 0.025)) >= 2,
                      wrap_ellipsoid(p1, p2, dimensions=(0.03, 0.02, 0.025),
                                     quadrant=quadrant, method="hybrid").code),
    }
    rng = np.random.default_rng(5)
    ends = rng.uniform(-0.06, 0.06, (6, 2000))
    for name, (may, code) in shapes.items():
        may_wrap, codes = (np.array(ca.Function("f", [p1, p2], [v]).map(2000)(
            ends[:3], ends[3:])).ravel() for v in (may, code))
        assert 0 < may_wrap.mean() < 1, name
        assert np.all(codes[may_wrap == 0] < 2), f"{name}: a wrap the cheap test missed"


def test_ellipsoid_tangent_search_emulation_pieces():
    """The emulated Levenberg-Marquardt step's pieces against their direct forms: the residual
    along the step from its polynomial (``_ray_ssq``) equals the residual evaluated at each
    trial point, and the Cholesky solve equals NumPy's."""
    from brachium.path import wrap_ellipsoid as we

    a = [1.2, 0.96, 0.84]
    rng = np.random.default_rng(3)
    for _ in range(50):
        r, dr, p, n = (rng.normal(size=3) for _ in range(4))
        d, dd, h = rng.normal(size=3)
        _, e = we._residual_ssq(ca.DM(r), d, ca.DM(p), ca.DM(n), h, a)
        distances = [1, 3, 7, 255]
        along = we._ray_ssq(e, ca.DM(r), ca.DM(dr), dd, ca.DM(p), ca.DM(n), a, distances)
        for s, value in zip(distances, along, strict=True):
            direct = we._residual_ssq(ca.DM(r + s * dr), d + s * dd, ca.DM(p), ca.DM(n), h, a)[0]
            assert float(value) == pytest.approx(float(direct), rel=1e-12)
        m = rng.normal(size=(4, 4))
        m = m @ m.T + 0.1 * np.eye(4)
        b = rng.normal(size=4)
        np.testing.assert_allclose(np.array(we._spd_solve(ca.DM(m), ca.DM(b))).ravel(),
                                   np.linalg.solve(m, b), rtol=1e-12)   # measured 3.8e-14
