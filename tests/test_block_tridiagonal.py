"""Batched block-tridiagonal Cholesky (brachium.block_tridiagonal) against NumPy's dense solve."""

import numpy as np

from brachium.block_tridiagonal import cholesky


def _systems(rng, count: int, blocks: int) -> np.ndarray:
    """Symmetric positive definite block-tridiagonal matrices (count, 3 blocks, 3 blocks)."""
    n = 3 * blocks
    band = np.abs(np.subtract.outer(np.arange(n) // 3, np.arange(n) // 3)) <= 1
    out = np.empty((count, n, n))
    for i in range(count):
        a = rng.normal(size=(n, n))
        out[i] = (a @ a.T) * band + 4 * n * np.eye(n)
    return out


def _blocks(H, blocks: int):
    diagonal = np.stack([H[:, 3 * k:3 * k + 3, 3 * k:3 * k + 3] for k in range(blocks)], axis=1)
    below = np.stack([H[:, 3 * k + 3:3 * k + 6, 3 * k:3 * k + 3] for k in range(blocks - 1)],
                     axis=1)
    return diagonal, below


def test_solves_like_a_dense_solve():
    rng = np.random.default_rng(7)
    H = _systems(rng, 6, 9)
    rhs = rng.normal(size=(6, 9, 3))
    factors = cholesky(*_blocks(H, 9))
    assert factors.ok.all()
    dense = np.linalg.solve(H, rhs.reshape(6, -1, 1))[..., 0]
    np.testing.assert_allclose(factors.solve(rhs).reshape(6, -1), dense, rtol=0, atol=1e-13)


def test_flags_the_systems_that_are_not_positive_definite():
    rng = np.random.default_rng(8)
    H = _systems(rng, 4, 5)
    H[2] -= 100 * 15 * np.eye(15)
    factors = cholesky(*_blocks(H, 5))
    assert factors.ok.tolist() == [True, True, False, True]
    rhs = rng.normal(size=(4, 5, 3))
    good = np.linalg.solve(H[[0, 1, 3]], rhs[[0, 1, 3]].reshape(3, -1, 1))[..., 0]
    np.testing.assert_allclose(factors.solve(rhs)[[0, 1, 3]].reshape(3, -1), good, atol=1e-13)
