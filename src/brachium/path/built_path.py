"""A muscle's path as built at many postures, in numbers: its nodes in path order and the frames
of its wrap objects, for the checks that need the path's points (:mod:`.crossings`,
:mod:`.torus_searches`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import Model, PathWrap
from .geometry_path import active_wraps, node_layout


@dataclass(frozen=True)
class BuiltPath:
    """F postures of one muscle's built path. ``positions`` (F, K, 3) m, ``active`` (F, K),
    ``segments`` (F, K: the original point each node is or precedes), ``order`` (F, K: node
    indices along the path, inactive ones last) and ``rank`` (its inverse), ``owners`` (K: -1
    or the wrap's index), ``firsts`` (K: a wrap's first tangent point); ``wraps``: the
    muscle's active wraps, ``frames[j]``: (R (F, 3, 3), p (F, 3)) of wrap j's object, all in
    the frame of the path's common root."""

    positions: np.ndarray
    active: np.ndarray
    segments: np.ndarray
    order: np.ndarray
    rank: np.ndarray
    owners: np.ndarray
    firsts: np.ndarray
    wraps: tuple[PathWrap, ...]
    frames: tuple[tuple[np.ndarray, np.ndarray], ...]

    def local(self, j: int, points: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """Points (one per posture, or per posture of ``rows``; (F, 3) m) in the frame of wrap
        j's object."""
        R, p = self.frames[j]
        if rows is not None:
            R, p = R[rows], p[rows]
        return np.einsum("fk,fkl->fl", points - p, R)


def built_path(model: Model, m: int, q: np.ndarray, kept: tuple[int, ...] | None = None,
               variant: Model | None = None) -> BuiltPath:
    """Muscle ``m``'s built path at the postures ``q`` (F, C): with all its active wraps, or only
    ``kept``, in ``variant`` of the model (e.g. quadrants lifted) where given; the wrap objects'
    frames are ``model``'s."""
    from ..compile import wrap_subset_nodes_at

    values = wrap_subset_nodes_at(variant or model, m, kept, q, model if variant else None)
    n_wraps = len(active_wraps(model, model.muscles[m].path)) if kept is None else len(kept)
    owners, firsts = node_layout(len(model.muscles[m].path.points), n_wraps)
    n, k = len(q), len(owners)
    active = values[1] > 0.5
    order = np.argsort(np.where(active, values[2], np.inf), axis=1, kind="stable")
    wraps = tuple(active_wraps(model, model.muscles[m].path))
    frames = tuple((values[4 + 2 * j].reshape(n, 3, 3).transpose(0, 2, 1), values[5 + 2 * j])
                   for j in range(len(wraps)))
    return BuiltPath(values[0].reshape(n, k, 3), active, values[3], order,
                     np.argsort(order, axis=1), np.array(owners), np.array(firsts), wraps, frames)
