"""Straight segments of a built path that run through one of the muscle's own wrap surfaces.

A segment crosses a surface where both its ends lie outside it, the segment ends at an original
point within the wrap's range, and some point of it lies more than ``DEPTH`` inside the surface
on the side its quadrant makes active: the wrap, which should have taken the segment, left it
unwrapped (OpenSim's MoBL-ARMS TMIN through its TMIN ellipsoid). Ellipsoids, spheres and
cylinders are tested; a torus is not (OpenSim wraps over a stand-in, not its surface). The arc
between a wrap's two tangent points lies on the surface and is not a segment.
"""

from __future__ import annotations

import numpy as np

from ..model import Model, WrapCylinder, WrapEllipsoid, WrapSphere
from .built_path import BuiltPath, built_path
from .geometry_path import _range

DEPTH = 1e-3            # m inside a surface


def crossed_surfaces(model: Model, m: int, q: np.ndarray, kept: tuple[int, ...] | None = None,
                     variant: Model | None = None) -> np.ndarray:
    """(F,) the name of a wrap surface of muscle ``m`` that its built path runs through at each
    posture of ``q`` (F, C), "" where none; ``kept``: only these of its active wraps take part
    (all if None), in ``variant`` of the model (e.g. quadrants lifted) where given."""
    return crossings(model, m, built_path(model, m, q, kept, variant))


def crossings(model: Model, m: int, path: BuiltPath) -> np.ndarray:
    """(F,) the surface muscle ``m``'s built ``path`` runs through at each posture, or ""."""
    found = np.full(len(path.order), "", dtype=object)
    for j, wrap in enumerate(path.wraps):
        obj = model.wrap_object(wrap.wrap_object)
        if isinstance(obj, WrapEllipsoid | WrapSphere | WrapCylinder):
            hit = _crossing(obj, j, _range(model.muscles[m].path, wrap), path)
            found[(found == "") & hit] = obj.name
    return found


def _crossing(obj, j: int, bounds, path: BuiltPath) -> np.ndarray:
    """(F,) whether a straight segment of the path crosses wrap j's ``obj``."""
    first, last = bounds
    order, rows = path.order, np.arange(len(path.order))
    hit = np.zeros(len(order), bool)
    for s in range(order.shape[1] - 1):
        a, b = order[:, s], order[:, s + 1]
        arc = path.firsts[a] & (path.owners[a] == path.owners[b]) & (path.owners[a] >= 0)
        end = path.segments[rows, b]
        valid = (path.active[rows, a] & path.active[rows, b] & ~arc & (end >= first + 1)
                 & (end <= last))
        if not valid.any():
            continue
        start = path.local(j, path.positions[rows, a])
        step = path.local(j, path.positions[rows, b]) - start
        outside = ~_inside(obj, start, 0.0) & ~_inside(obj, start + step, 0.0)
        hit |= valid & outside & _dips(obj, start, step)
    return hit


def _dips(obj, start: np.ndarray, step: np.ndarray) -> np.ndarray:
    """(F,) whether the segment start + t step, 0 <= t <= 1 (wrap frame), comes more than
    DEPTH inside the surface on its active side: every condition is an interval of t (a
    quadratic or a linear inequality), so the segment dips where they meet."""
    low, high = np.zeros(len(start)), np.ones(len(start))
    if isinstance(obj, WrapEllipsoid):
        d = np.array(obj.dimensions)
        low, high = _quadratic(start / d, step / d, (1 - DEPTH / d.min()) ** 2, low, high)
    elif isinstance(obj, WrapSphere):
        low, high = _quadratic(start, step, (obj.radius - DEPTH) ** 2, low, high)
    else:
        low, high = _quadratic(start[:, :2], step[:, :2], (obj.radius - DEPTH) ** 2, low, high)
        low, high = _linear(start[:, 2], step[:, 2], obj.length / 2 - DEPTH, low, high)
        low, high = _linear(-start[:, 2], -step[:, 2], obj.length / 2 - DEPTH, low, high)
    quadrant = obj.quadrant.lower()
    if quadrant != "all":
        sign = -1.0 if quadrant.startswith("-") else 1.0
        axis = "xyz".index(quadrant[-1])
        low, high = _linear(-sign * start[:, axis], -sign * step[:, axis], 0.0, low, high)
    return low < high


def _quadratic(start, step, bound, low, high):
    """(low, high) narrowed to the t where |start + t step|^2 < bound."""
    a = (step ** 2).sum(axis=1)
    b = 2 * (start * step).sum(axis=1)
    c = (start ** 2).sum(axis=1) - bound
    disc = b ** 2 - 4 * a * c
    root = np.sqrt(np.maximum(disc, 0.0))
    safe = np.where(a > 0, 2 * a, 1.0)
    t1, t2 = (-b - root) / safe, (-b + root) / safe
    inside = (disc > 0) & (a > 0)
    return np.where(inside, np.maximum(low, t1), low), np.where(inside, np.minimum(high, t2), low)


def _linear(start, step, bound, low, high):
    """(low, high) narrowed to the t where start + t step < bound."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (bound - start) / step
    rising, falling = step > 0, step < 0
    high = np.where(rising, np.minimum(high, t), high)
    low = np.where(falling, np.maximum(low, t), low)
    never = (step == 0) & (start >= bound)
    return low, np.where(never, low, high)


def _inside(obj, local: np.ndarray, margin: float) -> np.ndarray:
    """Per point (wrap frame, m): more than ``margin`` inside the surface."""
    if isinstance(obj, WrapEllipsoid):
        d = np.array(obj.dimensions)
        return np.linalg.norm(local / d, axis=-1) < 1 - margin / d.min()
    if isinstance(obj, WrapSphere):
        return np.linalg.norm(local, axis=-1) < obj.radius - margin
    radial = np.hypot(local[..., 0], local[..., 1])
    return (radial < obj.radius - margin) & (np.abs(local[..., 2]) < obj.length / 2 - margin)


def _active_side(obj, local: np.ndarray) -> np.ndarray:
    """Per point: on the side of the surface its quadrant makes active."""
    quadrant = obj.quadrant.lower()
    if quadrant == "all":
        return np.ones(local.shape[:-1], bool)
    sign = -1 if quadrant.startswith("-") else 1
    return sign * local[..., "xyz".index(quadrant[-1])] > 0
