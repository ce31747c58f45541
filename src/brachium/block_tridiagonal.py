"""Symmetric positive definite block-tridiagonal systems with 3×3 blocks, many at once.

The smooth paths' Newton steps (:mod:`brachium.analysis.smooth_geometry`) solve one such system
per posture: the nodes of a path couple only to their neighbours. Block Cholesky, vectorised
over the systems (axis 0) and looped over the blocks."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BlockCholesky:
    """H = L Lᵀ, kept as the inverses of L's diagonal blocks ``inverse`` (N, n, 3, 3) and L's
    sub-diagonal blocks ``below`` (N, n−1, 3, 3); ``ok`` (N,): False where H is not positive
    definite (those systems' factors are not usable)."""

    inverse: np.ndarray
    below: np.ndarray
    ok: np.ndarray

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """H⁻¹ rhs for rhs (N, n, 3)."""
        n = rhs.shape[1]
        y = np.empty_like(rhs)[..., None]
        r = rhs[..., None]
        for k in range(n):
            right = r[:, k] if k == 0 else r[:, k] - self.below[:, k - 1] @ y[:, k - 1]
            y[:, k] = self.inverse[:, k] @ right
        z = np.empty_like(y)
        for k in reversed(range(n)):
            right = y[:, k] if k == n - 1 else y[:, k] - _t(self.below[:, k]) @ z[:, k + 1]
            z[:, k] = _t(self.inverse[:, k]) @ right
        return z[..., 0]


def cholesky(diagonal: np.ndarray, below: np.ndarray) -> BlockCholesky:
    """Factor the systems whose diagonal blocks are ``diagonal`` (N, n, 3, 3) and sub-diagonal
    blocks H[k+1, k] are ``below`` (N, n−1, 3, 3)."""
    N, n = diagonal.shape[:2]
    inverse = np.empty_like(diagonal)
    C = np.empty_like(below)
    ok = np.ones(N, bool)
    for k in range(n):
        S = diagonal[:, k] if k == 0 else diagonal[:, k] - C[:, k - 1] @ _t(C[:, k - 1])
        L, good = _cholesky3(S)
        ok &= good
        inverse[:, k] = np.linalg.inv(L)
        if k < n - 1:
            C[:, k] = below[:, k] @ _t(inverse[:, k])
    return BlockCholesky(inverse, C, ok)


def _cholesky3(S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower Cholesky factors of (N, 3, 3) matrices; where one is not positive definite, the
    identity and False."""
    try:
        return np.linalg.cholesky(S), np.ones(len(S), bool)
    except np.linalg.LinAlgError:
        pass
    L = np.zeros_like(S)
    with np.errstate(invalid="ignore", divide="ignore"):
        L[:, 0, 0] = np.sqrt(S[:, 0, 0])
        L[:, 1, 0] = S[:, 1, 0] / L[:, 0, 0]
        L[:, 2, 0] = S[:, 2, 0] / L[:, 0, 0]
        L[:, 1, 1] = np.sqrt(S[:, 1, 1] - L[:, 1, 0] ** 2)
        L[:, 2, 1] = (S[:, 2, 1] - L[:, 2, 0] * L[:, 1, 0]) / L[:, 1, 1]
        L[:, 2, 2] = np.sqrt(S[:, 2, 2] - L[:, 2, 0] ** 2 - L[:, 2, 1] ** 2)
    good = np.isfinite(L).all(axis=(1, 2)) & (np.einsum("nii->ni", L) > 0).all(axis=1)
    L[~good] = np.eye(3)
    return L, good


def _t(A):
    return np.swapaxes(A, -1, -2)
