"""Staged geometry (brachium.native.staged_geometry): the branches that skip the wraps where none can
act, and the later passes where OpenSim's loop stops, must give the lengths and Jacobians of the
single expression of all wraps and passes."""

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

import brachium
from brachium.compile import (
    compile_model,
    muscle_length_passes,
    muscle_straight_path,
    sample_postures,
    staged_muscles,
)
from brachium.dynamics import free_coordinates, full_coordinate_vector
from brachium.motion.forward import _native_rhs
from brachium.motion.muscle_ode import muscle_driven_ode
from brachium.native.staged_geometry import FIRST_PASSES, staged_geometry


def _free_postures(model, n, seed):
    names = free_coordinates(model)
    full = sample_postures(model, n, seed)
    return names, full[:, [model.coordinate_index(c) for c in names]]


def _check_staged(model, n):
    names, postures = _free_postures(model, n, seed=3)
    q = ca.SX.sym("q", len(names))
    lengths = compile_model(model).lengths(full_coordinate_vector(model, names, q))
    single = ca.Function("single", [q], [lengths, ca.jacobian(lengths, q)])
    staged = staged_geometry(model, names)
    chosen = staged_muscles(model)
    assert chosen, "no muscle's wrap passes are staged"
    flags = ca.Function("stopped", [q], [ca.vertcat(*[
        muscle_length_passes(model, m, full_coordinate_vector(model, names, q), FIRST_PASSES)[1]
        for m in chosen])])
    stopped = np.array(flags.map(n)(postures.T))
    assert stopped.min() == 0 and stopped.max() == 1, "both branches must be exercised"
    full_q = full_coordinate_vector(model, names, q)
    paths = [muscle_straight_path(model, m, full_q) for m in range(len(model.muscles))]
    clear = ca.Function("clear", [q], [ca.vertcat(*[p[1] for p in paths if p is not None])])
    cleared = np.array(clear.map(n)(postures.T))
    assert 0 < cleared.mean() < 1, "postures with and without a wrap that can act"
    for posture in postures:
        for ours, theirs in zip(staged(posture), single(posture), strict=True):
            np.testing.assert_allclose(np.array(ours), np.array(theirs), rtol=0, atol=1e-12)


def test_staged_passes_equal_all_passes_ejc():
    """ejc's PRT (two interacting cylinders): stops after two passes at ~99.7 % of postures."""
    _check_staged(brachium.load_model("ejc"), 1000)


def test_staged_passes_equal_all_passes_arm26(arm26):
    """arm26's TRIlong (three wraps): stops after two passes at ~72 % of random postures."""
    _check_staged(arm26, 300)


@pytest.mark.usefixtures("c_compiler")
def test_native_rhs_with_staged_passes_equals_vm():
    """The compiled right-hand side (staged) against the VM's (one expression), random states:
    ejc's PRT (two interacting cylinders, whose later passes run where the first two do not
    settle) and BRA, which compile in 27 s (arm26's TRIlong took 57-73 s); half the postures
    where PRT needs the later passes."""
    ejc = brachium.load_model("ejc")
    model = replace(ejc, muscles=(ejc.muscle("PRT"), ejc.muscle("BRA")))
    assert staged_muscles(model) == (0,)
    rhs, native = muscle_driven_ode(model, True, ()).rhs, _native_rhs(model, True, ())
    names, candidates = _free_postures(model, 4000, seed=8)
    q = ca.SX.sym("q", len(names))
    flag = ca.Function("stopped", [q], [muscle_length_passes(
        model, 0, full_coordinate_vector(model, names, q), FIRST_PASSES)[1]])
    stopped = np.array(flag.map(len(candidates))(candidates.T)).ravel() > 0.5
    postures = np.vstack([candidates[~stopped][:25], candidates[stopped][:25]])
    assert len(postures) == 50
    rng = np.random.default_rng(2)
    n, m = len(names), len(model.muscles)
    for q in postures:
        fibre = [mu.optimal_fiber_length * rng.uniform(0.7, 1.2) for mu in model.muscles]
        x = np.concatenate([q, rng.uniform(-2, 2, n), rng.uniform(0.05, 1, m), fibre])
        u = rng.uniform(0, 1, rhs.nnz_in(1))
        # measured 0 here; a margin for another C compiler's contraction (FMA) or libm in the
        # generated code, which the fibre dynamics' Newton steps amplify
        np.testing.assert_allclose(np.array(native(x, u)), np.array(rhs(x, u)), rtol=1e-9,
                                   atol=1e-9)


@pytest.mark.parametrize("which", ["ejc", "arm26"])
def test_staged_jacobian_matches_central_differences(which, request):
    """The staged Jacobian dl/dq against central differences (h = 1e-6 rad) of the staged
    lengths themselves, at 300 random postures: within 2e-9 m (measured 2.4e-10; the
    difference's roundoff alone is ~6e-11)."""
    model = brachium.load_model("ejc") if which == "ejc" else request.getfixturevalue("arm26")
    names, postures = _free_postures(model, 300, seed=3)
    staged = staged_geometry(model, names)
    h, steps = 1e-6, np.eye(len(names))
    for q in postures:
        jacobian = np.array(staged(q)[1])
        central = np.column_stack([(np.array(staged(q + h * e)[0]) - np.array(staged(q - h * e)[0]))
                                   .ravel() / (2 * h) for e in steps])
        np.testing.assert_allclose(jacobian, central, rtol=0, atol=2e-9)
