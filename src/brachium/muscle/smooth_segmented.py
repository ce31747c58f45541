"""Smooth segmented curves: quintic Bézier "corners" joined end to end, straight lines outside.

The curve family of Millard, Uchida, Seth & Delp (2013), "Flexing computational muscle: modeling
and simulation of musculotendon dynamics", J Biomech Eng 135(2):021005, Appendix; OpenSim
calls it ``SmoothSegmentedFunction``. Each segment s is a pair of quintic Bézier polynomials
x_s(u), y_s(u), u in [0, 1], whose six control points come from :func:`corner`. Segments share
end points and end slopes, so the curve y(x) is continuous with a continuous first derivative.

Evaluating y at a given x means inverting x_s(u) = x for u (x_s is monotonic on a corner), then
y = y_s(u) and dy/dx = y_s'(u) / x_s'(u). Below the first and above the last control point the
curve continues as the straight line through its end point with its end slope.

Control points may carry leading axes (one curve per muscle, shape (K, S, 6)); numeric
evaluation then broadcasts x of shape (..., K) against them. A single curve also evaluates on
CasADi symbols (a fixed number of bisection and Newton steps per segment).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import mathops as mo
from ..errors import ModelError

# tangent lines whose slopes differ by less than this are treated as parallel (as OpenSim)
PARALLEL_SLOPES = math.sqrt(np.finfo(float).eps)
MAX_ITERATIONS = 100          # safeguarded Newton on u, numeric evaluation
SYMBOLIC_BISECTIONS = 8       # symbolic evaluation: bisections, then Newton steps on u
SYMBOLIC_NEWTON_STEPS = 5
_BINOMIAL5 = (1.0, 5.0, 10.0, 10.0, 5.0, 1.0)
_BINOMIAL4 = (1.0, 4.0, 6.0, 4.0, 1.0)


def corner(x0, y0, dydx0, x1, y1, dydx1, curviness):
    """Control points (x, y), six each, of the Bézier corner from (x0, y0) leaving with slope
    dydx0 to (x1, y1) arriving with slope dydx1.

    The two tangent lines meet at the corner point C; the inner control points sit at the
    fraction ``curviness`` (in [0, 1]; 0 is a sharp corner, 1 a wide bend) of the way from each
    end point towards C, doubled: (P0, A, A, B, B, P1). Raises ModelError if the end points and
    slopes do not make a C-shaped corner (C must be nearer to each end than the ends are to each
    other), which would give an S-shaped, non-monotonic segment."""
    if not 0.0 <= curviness <= 1.0:
        raise ModelError(f"corner curviness must be in [0, 1], got {curviness}")
    if abs(dydx0 - dydx1) > PARALLEL_SLOPES:
        xc = (y1 - y0 - x1 * dydx1 + x0 * dydx0) / (dydx0 - dydx1)
    else:
        xc = 0.5 * (x0 + x1)
    yc = (xc - x1) * dydx1 + y1
    to_start = (xc - x0) ** 2 + (yc - y0) ** 2
    to_end = (xc - x1) ** 2 + (yc - y1) ** 2
    span = (x1 - x0) ** 2 + (y1 - y0) ** 2
    if not (span > to_start and span > to_end):
        raise ModelError(f"the points ({x0}, {y0}) with slope {dydx0} and ({x1}, {y1}) with "
                         f"slope {dydx1} do not form a C-shaped corner")
    ax, ay = x0 + curviness * (xc - x0), y0 + curviness * (yc - y0)
    bx, by = x1 + curviness * (xc - x1), y1 + curviness * (yc - y1)
    return (x0, ax, ax, bx, bx, x1), (y0, ay, ay, by, by, y1)


def bezier(u, p):
    """Quintic Bézier polynomial with control values p[..., 0:6] at u (Bernstein form)."""
    v = 1.0 - u
    return sum(c * u**k * v ** (5 - k) * p[k] for k, c in enumerate(_BINOMIAL5))


def bezier_derivative(u, p):
    """d/du of :func:`bezier`: 5 Σ (p[k+1] - p[k]) B_{k,4}(u)."""
    v = 1.0 - u
    return 5.0 * sum(c * u**k * v ** (4 - k) * (p[k + 1] - p[k]) for k, c in enumerate(_BINOMIAL4))


@dataclass(frozen=True, eq=False)
class SmoothSegmentedFunction:
    """y(x) from Bézier segments, extended linearly.

    x_points, y_points: control points, shape (..., S, 6) for S segments in increasing x;
    x0, x1: the domain (the first and last control x); y0, y1: values there; dydx0, dydx1:
    slopes of the straight extensions below x0 and above x1. Leading axes (one curve per muscle)
    are shared by all fields."""

    x_points: np.ndarray
    y_points: np.ndarray
    x0: np.ndarray
    x1: np.ndarray
    y0: np.ndarray
    y1: np.ndarray
    dydx0: np.ndarray
    dydx1: np.ndarray

    @staticmethod
    def from_corners(corners, y0, y1, dydx0, dydx1) -> SmoothSegmentedFunction:
        """A curve from a list of :func:`corner` results, spanning their x range."""
        xs = np.array([c[0] for c in corners], float)
        ys = np.array([c[1] for c in corners], float)
        return SmoothSegmentedFunction(xs, ys, *(np.array(v, float) for v in (
            xs[0, 0], xs[-1, 5], y0, y1, dydx0, dydx1)))

    @staticmethod
    def stack(curves: list[SmoothSegmentedFunction]) -> SmoothSegmentedFunction:
        """Curves with the same number of segments as one curve with a leading axis (K,)."""
        return SmoothSegmentedFunction(*(np.stack([getattr(c, name) for c in curves])
                                         for name in _FIELDS))

    @property
    def n_segments(self) -> int:
        return self.x_points.shape[-2]

    def __call__(self, x):
        return self.value_and_derivative(x)[0]

    def derivative(self, x):
        return self.value_and_derivative(x)[1]

    def value_and_derivative(self, x):
        """y(x) and dy/dx; NumPy arrays (broadcast against leading axes) or CasADi symbols."""
        if mo.is_symbolic(x):
            return self._symbolic(x)
        return self._numeric(np.asarray(x, float))

    # -- numeric: pick each point's segment, then safeguarded Newton on u ----------------------
    def _numeric(self, x):
        px, py = self.x_points, self.y_points
        starts = px[..., 1:, 0]
        segment = np.sum(x[..., None] >= starts, axis=-1)
        shape = np.broadcast_shapes(segment.shape, px.shape[:-2])
        segment = np.broadcast_to(segment, shape)[..., None, None]
        take = lambda p: np.moveaxis(np.take_along_axis(  # noqa: E731
            np.broadcast_to(p, shape + p.shape[-2:]), segment, axis=-2)[..., 0, :], -1, 0)
        bx, by = take(px), take(py)
        xc = np.clip(np.broadcast_to(x, shape), bx[0], bx[5])
        u = _invert(xc, bx)
        value = bezier(u, by)
        slope = bezier_derivative(u, by) / bezier_derivative(u, bx)
        below, above = x < self.x0, x > self.x1
        value = np.where(below, self.y0 + self.dydx0 * (x - self.x0),
                         np.where(above, self.y1 + self.dydx1 * (x - self.x1), value))
        slope = np.where(below, self.dydx0, np.where(above, self.dydx1, slope))
        return value, slope

    # -- symbolic: every segment, fixed iteration counts, chosen by where ----------------------
    def _symbolic(self, x):
        if self.x_points.ndim != 2:
            raise ValueError("symbolic evaluation needs a single curve, not a stack")
        x0, x1, y0, y1 = (float(v) for v in (self.x0, self.x1, self.y0, self.y1))
        d0, d1 = float(self.dydx0), float(self.dydx1)
        value = mo.where(x < x0, y0 + d0 * (x - x0), y1 + d1 * (x - x1))
        slope = mo.where(x < x0, d0 + 0.0 * x, d1 + 0.0 * x)
        for s in reversed(range(self.n_segments)):
            bx, by = [float(v) for v in self.x_points[s]], [float(v) for v in self.y_points[s]]
            u = _invert_fixed(x, mo.clip(x, bx[0], bx[5]), bx)
            inside = (x >= bx[0]) * ((x < bx[5]) if s < self.n_segments - 1 else (x <= bx[5]))
            value = mo.where(inside, bezier(u, by), value)
            slope = mo.where(inside, bezier_derivative(u, by) / bezier_derivative(u, bx), slope)
        return value, slope


_FIELDS = ("x_points", "y_points", "x0", "x1", "y0", "y1", "dydx0", "dydx1")


def _invert(x, p):
    """u in [0, 1] with bezier(u, p) = x, x_s increasing: Newton steps kept inside a bisection
    bracket, until the residual is at rounding level. p: (6, ...) control x values."""
    lo, hi = np.zeros_like(x), np.ones_like(x)
    width = p[5] - p[0]
    u = np.clip((x - p[0]) / np.where(width > 0, width, 1.0), 0.0, 1.0)
    tolerance = 4 * np.finfo(float).eps * np.maximum(np.abs(x), 1.0)
    for _ in range(MAX_ITERATIONS):
        f = bezier(u, p) - x
        active = (np.abs(f) > tolerance) & (hi - lo > 4 * np.finfo(float).eps)
        if not active.any():
            break
        hi, lo = np.where(f > 0, u, hi), np.where(f < 0, u, lo)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = u - f / bezier_derivative(u, p)
        step = np.where((step > lo) & (step < hi), step, 0.5 * (lo + hi))
        u = np.where(active, step, u)
    return u


def _invert_fixed(x, x_clipped, p):
    """:func:`_invert` with fixed step counts, for CasADi symbols (p: six floats). A last,
    unclipped Newton step on the raw x makes the symbolic derivative du/dx = 1 / x_s'(u) exact
    (the clipped steps before it have derivative 0 wherever a clip is active)."""
    lo, hi = 0.0 * x, 0.0 * x + 1.0
    for _ in range(SYMBOLIC_BISECTIONS):
        mid = 0.5 * (lo + hi)
        above = bezier(mid, p) > x_clipped
        lo, hi = mo.where(above, lo, mid), mo.where(above, mid, hi)
    u = 0.5 * (lo + hi)
    for _ in range(SYMBOLIC_NEWTON_STEPS):
        u = mo.clip(u - (bezier(u, p) - x_clipped) / bezier_derivative(u, p), lo, hi)
    return u - (bezier(u, p) - x) / bezier_derivative(u, p)
