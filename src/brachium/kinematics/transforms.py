"""Rigid transforms as CasADi expressions: rotation matrices and (R, p) pairs.

A transform X_AB = (R, p) takes a point expressed in frame B to frame A: x_A = R x_B + p.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca


@dataclass(frozen=True)
class Transform:
    """Rotation R (3x3) and translation p (3x1): CasADi SX, MX or DM."""

    R: ca.SX
    p: ca.SX

    @staticmethod
    def identity() -> Transform:
        return Transform(ca.DM.eye(3), ca.DM.zeros(3, 1))

    def __matmul__(self, other: Transform) -> Transform:
        return Transform(ca.mtimes(self.R, other.R), ca.mtimes(self.R, other.p) + self.p)

    def inverse(self) -> Transform:
        return Transform(self.R.T, -ca.mtimes(self.R.T, self.p))

    def apply(self, point) -> ca.SX:
        return ca.mtimes(self.R, ca.vec(point)) + self.p


def axis_rotation(axis, angle) -> ca.SX:
    """Rotation by ``angle`` (rad) about the unit vector along ``axis`` (Rodrigues' formula)."""
    u = ca.DM(axis) / float(ca.norm_2(ca.DM(axis)))
    K = ca.skew(u)
    return ca.DM.eye(3) + ca.sin(angle) * K + (1 - ca.cos(angle)) * ca.mtimes(K, K)


def body_fixed_xyz(angles) -> ca.DM:
    """R = Rx(a)·Ry(b)·Rz(c): OpenSim's frame-fixed X-Y-Z orientation sequence (rad)."""
    a, b, c = (float(x) for x in angles)
    R = ca.DM.eye(3)
    for axis, angle in zip(((1, 0, 0), (0, 1, 0), (0, 0, 1)), (a, b, c), strict=True):
        R = ca.mtimes(R, ca.DM(axis_rotation(axis, angle)))
    return R


def offset_transform(translation, orientation) -> Transform:
    """Fixed transform of an offset frame in its parent (translation m, body-fixed XYZ rad)."""
    return Transform(body_fixed_xyz(orientation), ca.DM(translation))
