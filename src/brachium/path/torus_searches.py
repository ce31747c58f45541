"""Torus closest-point searches that stalled, on a built path.

OpenSim's torus wrap starts with two MINPACK ``lmdif`` searches along the segment
(:mod:`.wrap_torus`); it keeps one and wraps a stand-in cylinder where it stopped. A search that
stops at a root of its residual R, or at a minimum of |R|, meets R dR/du = 0; at 1,000 random
MoBL-ARMS postures the kept search meets it within 1e-10 m at 99 % of the wrapped segments of
every torus, and ECU's, INFSP's and EDCL's searches stall at 1e-8 to 6e-6 m at 20 of them.
A stalled search moves the stand-in and so the path, a little (moment arms up to 1.2 mm, see
:mod:`.implicit`); such pairs are flagged, the path left as OpenSim builds it.
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from ..model import Model, WrapTorus
from .built_path import BuiltPath
from .wrap_torus import chosen_search_condition

STALLED = 1e-8          # m, |R dR/du| of the kept search


def stalled_searches(model: Model, path: BuiltPath) -> np.ndarray:
    """(F,) the torus whose kept search stalled on the segment it wrapped in ``path``, or ""."""
    found = np.full(len(path.order), "", dtype=object)
    for j, wrap in enumerate(path.wraps):
        obj = model.wrap_object(wrap.wrap_object)
        if not isinstance(obj, WrapTorus):
            continue
        first = int(np.nonzero((path.owners == j) & path.firsts)[0][0])
        on = np.nonzero(path.active[:, first])[0]
        if not on.size:
            continue
        before = path.order[on, path.rank[on, first] - 1]      # the wrapped segment's ends
        after = path.order[on, path.rank[on, first + 1] + 1]
        p1 = path.local(j, path.positions[on, before], on)
        p2 = path.local(j, path.positions[on, after], on)
        condition = np.array(_condition(obj).map(on.size)(p1.T, p2.T)).ravel()
        stalled = on[np.abs(condition) > STALLED]
        found[stalled[found[stalled] == ""]] = obj.name
    return found


@functools.lru_cache(maxsize=256)
def _condition(obj: WrapTorus) -> ca.Function:
    """(p1, p2) (torus frame, m) -> R dR/du of the search OpenSim keeps for that segment."""
    p1, p2 = ca.SX.sym("p1", 3), ca.SX.sym("p2", 3)
    return ca.Function("condition", [p1, p2], [chosen_search_condition(
        p1, p2, outer_radius=obj.outer_radius, quadrant=obj.quadrant)])
