"""Benchmark: the per-frame QP solver of static optimization. The arm26 tutorial's 121 QPs
(OpenSim's formulation: 6 activations, 2 joint-moment equations, bounds 0.01..1), and the same
with the 40-plane stability cone of ``tests/validation/test_stability.py``, solved by brachium's
``load_sharing.qp.solve_frames`` (all frames in one mapped DAQP call, and its frame-by-frame DAQP
loop, warm-started across frames) and by each solver that ``qpsolvers`` offers here, frame by
frame. Prints time per frame, the largest difference from brachium's solution and the largest
equation residual.

Run:  python bench/qp_solvers.py [--reference ../shared/reference]   (needs the bench extra)
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

import numpy as np
import qpsolvers
from results import publish
from timing import timed

import brachium
from brachium.load_sharing.joint_reaction import reaction_terms
from brachium.load_sharing.qp import solve_frames
from brachium.load_sharing.stability import Glenoid, cone_constraints

REPO = Path(__file__).resolve().parents[1]
SOLVERS = ("daqp", "quadprog", "proxqp", "osqp", "clarabel")


def per_frame(solver, A, b, lower, upper, G=None, h=None):
    n = A.shape[2]
    x = np.full(A.shape[::2], np.nan)
    for k in range(len(b)):
        extra = {} if G is None else {"G": G[k], "h": h[k]}
        solution = qpsolvers.solve_qp(np.eye(n), np.zeros(n), A=A[k], b=b[k], lb=lower[k],
                                      ub=upper[k], solver=solver, **extra)
        if solution is not None:
            x[k] = solution
    return x


def report(title, A, b, lower, upper, G=None, h=None) -> list[list[str]]:
    """Rows (problem, solver, µs per frame, largest |Δx| from ours, residual)."""
    N = len(b)
    t, ours = timed(lambda: solve_frames(np.ones(lower.shape), A, b, lower, upper, G, h), 5)
    t_loop, loop = timed(lambda: solve_frames(np.ones(lower.shape), A, b, lower, upper, G,
                                                  h, mapped=False), 5)
    problem = f"{title} ({N} frames)"
    rows = []
    for name, spent, x in (("brachium (DAQP, mapped)", t, ours.x),
                           ("brachium (DAQP loop, warm)", t_loop, loop.x)):
        rows.append([problem, name, f"{1e6 * spent / N:.1f}", f"{np.abs(x - ours.x).max():.1e}",
                     f"{np.abs(np.einsum('kcn,kn->kc', A, x) - b).max():.1e}"])
    for solver in SOLVERS:
        if solver not in qpsolvers.available_solvers:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t, x = timed(lambda s=solver: per_frame(s, A, b, lower, upper, G, h), 2)
        solved = np.isfinite(x).all(axis=1)
        if not solved.any():
            rows.append([problem, f"qpsolvers {solver}", f"{1e6 * t / N:.1f}", "no frame solved",
                         "—"])
            continue
        residual = np.abs(np.einsum("kcn,kn->kc", A[solved], x[solved]) - b[solved]).max()
        rows.append([problem, f"qpsolvers {solver}" + ("" if solved.all() else
                                                        f" ({(~solved).sum()} frames unsolved)"),
                     f"{1e6 * t / N:.1f}", f"{np.abs(x[solved] - ours.x[solved]).max():.1e}",
                     f"{residual:.1e}"])
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference", type=Path, default=REPO.parent / "shared" / "reference")
    args = parser.parse_args()
    model = brachium.load_model(args.reference / "models" / "arm26.osim")
    motion = (args.reference / "arm26" / "OutputReference" / "InverseKinematics" /
              "arm26_InverseKinematics.mot")
    result = brachium.static_optimization(model, motion, cost="activation")
    p = result.problem
    rows = report("box and equations", p.A, p.b, p.lower, p.upper)
    free = brachium.static_optimization(model, motion)
    base, per_force, _ = reaction_terms(model, "r_shoulder", free.states, "parent")
    force = base[:, 3:] + np.einsum("nkm,nm->nk", per_force[:, 3:],
                                    free.forces[model.muscle_names].to_numpy())
    normal = (force / np.linalg.norm(force, axis=1)[:, None]).mean(axis=0)
    glenoid = Glenoid("r_shoulder", tuple(normal), (0.0, 1.0, 0.0), 0.010, 0.008, 0.025)
    q = free.problem
    G, h = cone_constraints(glenoid, base, per_force, q.scale, q.passive)
    rows += report("with the 40-plane stability cone", q.A, q.b, q.lower, q.upper, G, h)
    publish("qp_solvers", "Static optimization's per-frame QPs (arm26 tutorial): DAQP against "
            "the solvers of qpsolvers", ["problem", "solver", "µs per frame", "largest |Δx|",
                                         "residual"], rows)


if __name__ == "__main__":
    main()
