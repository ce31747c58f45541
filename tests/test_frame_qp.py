"""The per-frame QPs (load_sharing.qp) and frame-wise evaluation (batch.map_frames).

Random small problems with known structure: the mapped DAQP solve must equal DAQP frame by frame
(its own Python interface), frames it cannot solve must fall back to that loop and report
DAQP's status, and map_frames must equal calling the function frame by frame."""

import casadi as ca
import daqp
import numpy as np
import pytest

from brachium.load_sharing import qp
from brachium.native.batch import map_frames


def _problems(frames=40, n=6, rows=2, seed=0):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(frames, rows, n))
    x_true = rng.uniform(0.1, 0.9, (frames, n))
    b = np.einsum("krn,kn->kr", A, x_true)
    lower, upper = np.full((frames, n), 0.05), np.ones((frames, n))
    weights = rng.uniform(0.5, 2.0, (frames, n))
    return weights, A, b, lower, upper


def _loop(weights, A, b, lower, upper):
    """DAQP frame by frame, nothing shared with the mapped path."""
    N, C, n = A.shape
    x = np.full((N, n), np.nan)
    status = np.zeros(N, int)
    sense = np.r_[np.zeros(n), np.full(C, qp.EQUALITY)].astype(np.int32)
    for k in range(N):
        solution, _, flag, _ = daqp.solve(np.diag(weights[k]), np.zeros(n), A[k],
                                          np.r_[upper[k], b[k]], np.r_[lower[k], b[k]],
                                          sense.copy(), primal_tol=1e-10)
        status[k] = flag
        if flag == 1:
            x[k] = solution
    return x, status


def test_mapped_solve_equals_daqp_frame_by_frame():
    args = _problems()
    ours = qp.solve_frames(*args)
    x, status = _loop(*args)
    assert (status == 1).all() and (ours.status == 1).all()
    assert np.abs(ours.x - x).max() < 1e-12                         # measured 3.5e-15
    weights, A, b, lower, upper = args
    assert np.abs(np.einsum("krn,kn->kr", A, ours.x) - b).max() < 1e-12   # measured 1e-15
    # the multipliers are the derivatives of the optimal cost with respect to b
    step = 1e-6
    moved = qp.solve_frames(weights, A, b + [step, 0.0], lower, upper)
    cost = lambda s: 0.5 * (weights * s.x**2).sum(axis=1)  # noqa: E731
    slope = (cost(moved) - cost(ours)) / step
    # measured 1.5e-6: the one-sided difference's own error (O(step))
    assert np.abs(slope - ours.equality_multipliers[:, 0]).max() < 1e-5


def test_frames_that_fail_the_check_are_solved_again_with_their_status():
    weights, A, b, lower, upper = _problems()
    upper[7:10] = 0.06                       # too weak: no x within the bounds meets A x = b
    ours = qp.solve_frames(weights, A, b, lower, upper)
    _, status = _loop(weights, A, b, lower, upper)
    assert list(np.flatnonzero(~ours.solved)) == [7, 8, 9]
    assert (ours.status[7:10] == status[7:10]).all() and (status[7:10] < 0).all()
    assert np.isnan(ours.x[7:10]).all() and np.isfinite(ours.x[10:]).all()


def test_optimality_check_rejects_a_wrong_answer():
    weights, A, b, lower, upper = _problems(frames=5)
    rows = A
    lower_all, upper_all = np.hstack([lower, b]), np.hstack([upper, b])
    x, lam = qp._mapped_solve(weights, rows, lower_all, upper_all, 1e-10)
    assert qp._optimal(weights, rows, lower_all, upper_all, x, lam, 2).all()
    wrong = x.copy()
    wrong[2] += 1e-4                          # breaks the equations and stationarity
    flipped = lam.copy()
    flipped[3, :6] = np.where(flipped[3, :6] != 0, -flipped[3, :6], 0.0)
    assert list(np.flatnonzero(~qp._optimal(weights, rows, lower_all, upper_all, wrong, lam,
                                            2))) == [2]
    assert (lam[3, :6] != 0).any(), "frame 3 should have an active bound"
    assert not qp._optimal(weights, rows, lower_all, upper_all, x, flipped, 2)[3]


def test_map_frames_equals_frame_by_frame_calls():
    v, M = ca.SX.sym("v", 3), ca.SX.sym("M", 2, 3)
    fn = ca.Function("f", [v, M], [M @ v, ca.jacobian(ca.sin(M @ v), v), ca.sparsify(ca.diag(v))])
    rng = np.random.default_rng(1)
    vs, Ms = rng.normal(size=(7, 3)), rng.normal(size=(7, 2, 3))
    out = map_frames(fn, vs, Ms)
    for k in range(7):
        expected = [np.array(o) for o in fn(vs[k], Ms[k])]
        for got, want in zip(out, expected, strict=True):
            assert np.abs(got[k] - want).max() < 1e-14
    shared = map_frames(fn, vs, Ms[0])        # an input without a frame axis is shared
    assert np.abs(shared[0][:, :, 0] - vs @ Ms[0].T).max() < 1e-14
    with pytest.raises(ValueError, match="input 'i1'"):
        map_frames(fn, vs, rng.normal(size=(7, 3, 2)).reshape(7, 6)[:, :5])
