"""Glenohumeral stability (seed 001): the joint reaction on the humerus must point into the
glenoid, an elliptic cone from the humeral head centre to the glenoid rim.

A :class:`Glenoid` is given in the body frame of its joint's parent (the scapula side): the
outward normal n of the glenoid face (towards the humeral head), its inferior→superior axis,
half-height a_IS and half-width a_PA of the rim ellipse, and the depth h of the glenoid plane
below the joint centre. :meth:`Glenoid.from_tubercles` builds one from a model's scapula
(MoBL-ARMS: see there). With F the reaction on the child (humerus) and F_g = −F the load on the glenoid,
the line of action through the joint centre meets the glenoid plane at d_IS = h F_g·e_IS / (F·n),
d_PA = h F_g·e_PA / (F·n); the stability ratio is SR = 1 − (d_IS/a_IS)² − (d_PA/a_PA)² (1: aimed
at the centre, 0: at the rim, < 0 outside or pulling away). As a constraint the cone is replaced
by N tangent planes of the cone shrunk by cos(π/N) (a pyramid inside it, so SR >= 0 holds),
linear in the muscle forces because the reaction is (``joint_reaction.reaction_terms``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..model import Model


@dataclass(frozen=True)
class Glenoid:
    """The glenoid of ``joint`` (vectors in the joint's parent body frame; lengths in m)."""

    joint: str
    normal: tuple[float, float, float]
    superior: tuple[float, float, float]
    a_is: float
    a_pa: float
    depth: float
    normals: int = 40

    def __post_init__(self):
        if min(self.a_is, self.a_pa, self.depth) <= 0 or self.normals < 3:
            raise InputError(f"glenoid of '{self.joint}': radii and depth must be > 0 and at "
                             f"least 3 normals, got {self}")

    @classmethod
    def from_tubercles(cls, model: Model, joint: str = "unrothum",
                       supraglenoid: str = "BIClong", infraglenoid: str = "TRIlong",
                       a_is: float = 0.0195, a_pa: float = 0.0145, normals: int = 40
                       ) -> Glenoid:
        """A glenoid from the model's own scapula: the long heads of biceps and triceps arise
        from the supra- and infraglenoid tubercles at the glenoid's superior and inferior
        poles, so their origins give its superior axis and (midway) its centre; the normal
        points from that centre to the joint centre, the depth is their distance along it.
        Rim radii: half the glenoid height (39 mm) and lower width (29 mm) of Iannotti et al.
        (J Bone Joint Surg Am 74:491-500, 1992). Defaults: MoBL-ARMS, whose ``unrothum`` joint
        joins the scapula to the humerus chain at the glenohumeral centre."""
        j = next((x for x in model.joints if x.name == joint), None)
        if j is None:
            raise InputError(f"model '{model.name}' has no joint '{joint}'")
        poles = []
        for name in (supraglenoid, infraglenoid):
            path = model.muscle(name).path
            if not getattr(path, "points", ()):
                raise InputError(f"muscle '{name}' has no path points (a function-based "
                                 "path) to place the glenoid by: take it from the model with "
                                 "the muscle's own path")
            origin = path.points[0]
            if origin.body != j.parent.body:
                raise InputError(f"muscle '{name}' does not arise from '{j.parent.body}', the "
                                 f"parent of joint '{joint}'")
            poles.append(np.asarray(origin.location, float))
        centre = np.asarray(j.parent.translation, float)
        middle = (poles[0] + poles[1]) / 2
        normal = (centre - middle) / np.linalg.norm(centre - middle)
        return cls(joint, tuple(normal), tuple(poles[0] - poles[1]), a_is, a_pa,
                   float((centre - middle) @ normal), normals)

    def axes(self) -> np.ndarray:
        """Rows e_IS, e_PA, n (orthonormal)."""
        n = np.asarray(self.normal, float)
        n = n / np.linalg.norm(n)
        e_is = np.asarray(self.superior, float) - n * np.dot(self.superior, n)
        if np.linalg.norm(e_is) < 1e-9:
            raise InputError(f"glenoid of '{self.joint}': superior axis parallel to the normal")
        e_is /= np.linalg.norm(e_is)
        return np.array([e_is, np.cross(n, e_is), n])

    def cone_rows(self) -> np.ndarray:
        """(N, 3) g_k with g_k · F <= 0 for F (reaction on the child) inside the pyramid."""
        e_is, e_pa, n = self.axes()
        phi = 2 * np.pi * np.arange(self.normals) / self.normals
        shrink = np.cos(np.pi / self.normals)
        return -(np.outer(np.cos(phi), e_is) / self.a_is + np.outer(np.sin(phi), e_pa) / self.a_pa
                 + shrink * n / self.depth)

    def stability_ratio(self, force: np.ndarray) -> np.ndarray:
        """SR per frame for reactions on the child ``force`` (N, 3), parent frame (N)."""
        e_is, e_pa, n = self.axes()
        compression = force @ n
        with np.errstate(divide="ignore", invalid="ignore"):
            d_is = -self.depth * (force @ e_is) / compression
            d_pa = -self.depth * (force @ e_pa) / compression
        ratio = 1 - (d_is / self.a_is) ** 2 - (d_pa / self.a_pa) ** 2
        return np.where(compression > 0, ratio, -np.inf)


def cone_constraints(glenoid: Glenoid, base: np.ndarray, per_force: np.ndarray,
                     scale: np.ndarray, passive: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """G (N, K, n), h (N, K) with G x <= h for the unknowns x (muscles first, then reserves,
    which do not load the joint), from the reaction terms in the parent frame (base (N, 6),
    per_force (N, 6, M): moment rows then force rows)."""
    rows = glenoid.cone_rows()
    per_tension = np.einsum("kj,njm->nkm", rows, per_force[:, 3:, :])     # g_k · D
    M = per_tension.shape[2]
    G = per_tension * scale[:, None, :M]
    h = -(np.einsum("kj,nj->nk", rows, base[:, 3:])
          + np.einsum("nkm,nm->nk", per_tension, passive[:, :M]))
    pad = np.zeros((G.shape[0], G.shape[1], scale.shape[1] - M))
    return np.concatenate([G, pad], axis=2), h
