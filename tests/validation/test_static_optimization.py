"""Static optimization on OpenSim's arm26 tutorial motion against independent oracles:

- the exact solution of OpenSim's problem (Σ a², a·strength reproducing inverse dynamics,
  0.01 <= a <= 1), found by enumerating all 3⁶ active sets (as the reference's own
  ``scripts/so_qp_check.py`` does) from OpenSim 4.6's strengths (its force / activation), the
  reference inverse dynamics and our moment arms (checked against OpenSim elsewhere);
- OpenSim 4.6's StaticOptimization output, and the older reference output (floor 0);
- OpenSim 4.6's rigid-tendon strength at full activation (``arm26_so_strength_probe.csv``).
"""

import itertools

import numpy as np
import pandas as pd
import pytest

from brachium.compile import compile_model
from brachium.io.storage import read_storage
from brachium.load_sharing.static_optimization import static_optimization


@pytest.fixture(scope="module")
def ik(reference):
    return read_storage(reference / "arm26" / "OutputReference" / "InverseKinematics" /
                        "arm26_InverseKinematics.mot")


@pytest.fixture(scope="module")
def opensim_so(reference, arm26):
    folder = reference / "opensim" / "so_physiological"
    names = arm26.muscle_names
    a = read_storage(folder / "arm26_StaticOptimization_activation.sto")[names].to_numpy()
    f = read_storage(folder / "arm26_StaticOptimization_force.sto")[names].to_numpy()
    return a, f


def _exact(M, tau, lower, upper=1.0):
    """min Σ a² s.t. M a = tau, lower <= a <= upper, by enumerating active sets."""
    n = M.shape[1]
    best, best_cost = None, np.inf
    for pattern in itertools.product((0, 1, 2), repeat=n):
        pattern = np.array(pattern)
        a = np.where(pattern == 1, lower, np.where(pattern == 2, upper, 0.0))
        free = pattern == 0
        rhs = tau - M[:, ~free] @ a[~free]
        if free.any():
            Mf = M[:, free]
            solution, *_ = np.linalg.lstsq(Mf, rhs, rcond=None)
            if np.abs(Mf @ solution - rhs).max() > 1e-9:
                continue
            if (solution < lower - 1e-12).any() or (solution > upper + 1e-12).any():
                continue
            a[free] = solution
        elif np.abs(rhs).max() > 1e-9:
            continue
        if a @ a < best_cost:
            best, best_cost = a.copy(), a @ a
    return best


@pytest.mark.parametrize("jit", [False, True], ids=["vm", "jit"])
def test_opensim_formulation_gives_the_exact_solution(arm26, ik, reference, opensim_so, jit,
                                                      request, measured):
    if jit:
        request.getfixturevalue("simd")
    result = static_optimization(arm26, ik, cost="activation", jit=jit)
    assert not result.failures and result.success
    assert result.backend == ("simd" if jit else "vm")
    ours = result.activations[arm26.muscle_names].to_numpy()
    osim_a, osim_f = opensim_so
    strength = osim_f / osim_a
    tau = read_storage(reference / "arm26" / "OutputReference" / "InverseDynamics" /
                       "FilteredResults" / "arm26_InverseDynamics.sto")
    tau = tau[["r_shoulder_elev_moment", "r_elbow_flex_moment"]].to_numpy()
    R = result.problem.moment_arms
    exact = np.array([_exact(R[k] * strength[k], tau[k], 0.01) for k in range(len(tau))])
    np.testing.assert_allclose(ours, exact, rtol=0, atol=4e-5)        # measured 7.8e-6
    measured("arm26 tutorial: static optimization (OpenSim's formulation), activations",
             f"{np.abs(ours - exact).max():.1e}", oracle="the exact solution of OpenSim's "
             "problem (all 3⁶ active sets, OpenSim 4.6's strengths)", tolerance="4e-5")
    # joint moments reproduced exactly (our own inverse dynamics); roundoff, with a margin
    assert np.abs(result.residuals.to_numpy()).max() < 1e-11          # measured 1.3e-14 N·m
    moments = np.einsum("kcn,kn->kc", R, result.forces.to_numpy())
    np.testing.assert_allclose(moments, result.generalized_forces.to_numpy(),
                               atol=1e-11)                              # measured 1.3e-14
    # The oracle is OpenSim's problem: OpenSim 4.6's own answer lies within its optimizer's
    # tolerance of it (measured 4.3e-3). (``arm26_so_qp_check.csv`` solved it with
    # computeMomentArm, which on arm26 is not −dL/dq: 4.2 mm off for TRIlong about the
    # shoulder, ``arm26_momentarm_fdcheck.csv``; OpenSim applies the true path forces.)
    assert np.abs(osim_a - exact).max() < 5e-3


def test_floor_zero_matches_the_older_reference(arm26, ik, reference):
    """The older OpenSim's non-physiological SO (strength = F_o, no activation floor). Its
    physiological variant used another strength (the probe's ref_F_over_a differs from 4.6's by
    up to 5 %), which no formulation of 4.6's reproduces within 5e-3."""
    old = read_storage(reference / "arm26" / "OutputReference" / "StaticOptimization" /
                       "NonphysiologicalResults" / "arm26_StaticOptimization_activation.sto")
    result = static_optimization(arm26, ik, cost="activation", strength="max_isometric",
                                 activation_floor=0.0)
    ours = result.activations[arm26.muscle_names].to_numpy()
    assert len(old) == len(ours)
    np.testing.assert_allclose(ours, old[arm26.muscle_names].to_numpy(), atol=5e-3)  # 4.75e-3


def test_stress_cost_is_the_non_physiological_problem(arm26, ik):
    """Seed 001's Σ (f/PCSA)² with f <= K·PCSA and a uniform K is OpenSim's non-physiological
    problem without the floor: the same forces."""
    stress = static_optimization(arm26, ik)
    opensim_like = static_optimization(arm26, ik, cost="activation", strength="max_isometric",
                                       activation_floor=0.0)
    np.testing.assert_allclose(stress.forces.to_numpy(), opensim_like.forces.to_numpy(),
                               atol=1e-9)           # measured 0: the same QP scaled by K


@pytest.mark.parametrize("jit", [False, True], ids=["vm", "jit"])
def test_rigid_tendon_strength_matches_opensim(arm26, ik, reference, jit, request):
    """F_o f_L f_V cos α at full activation, as OpenSim's calcInextensibleTendonActiveFiberForce.
    BRA wraps over a cylinder; there OpenSim's lengthening speed is not the time derivative of
    its own length (it misses the wrap's share, 0.4-0.8 %), so its strength differs by up to
    7e-4; ours uses the exact speed −r·q̇. ``jit``: geometry, dynamics and strengths as
    machine code."""
    if jit:
        request.getfixturevalue("simd")
    result = static_optimization(arm26, ik, cost="activation", jit=jit)
    assert result.backend == ("simd" if jit else "vm")
    probe = pd.read_csv(reference / "opensim" / "arm26_so_strength_probe.csv")
    times = result.problem.times
    frames = [int(np.argmin(np.abs(times - max(t, 0.0)))) for t in probe.time]
    columns = [arm26.muscle_names.index(m) for m in probe.muscle]
    ours = result.problem.scale[frames, columns]
    relative = np.abs(ours / probe.C_rigid_with_speed.to_numpy() - 1)
    wrapped = (probe.muscle == "BRA").to_numpy()
    assert wrapped.sum() >= 20 and (~wrapped).sum() >= 100     # the probe: 25 and 125 rows
    assert relative[~wrapped].max() < 2e-5          # measured 7.7e-6 (OpenSim's fv to 1e-6)
    assert relative[wrapped].max() < 1e-3           # measured 7.3e-4


def test_exact_speed_is_the_derivative_of_length(arm26):
    """The speed the strengths use is dl/dt: r·q̇ against central differences of l(q(t))."""
    q0, qdot = np.array([0.2, 0.4]), np.array([0.5, 2.0])
    lengths = compile_model(arm26).lengths
    h = 1e-6
    numeric = (np.array(lengths(q0 + h * qdot)) - np.array(lengths(q0 - h * qdot))).ravel() / (2 * h)
    _, arms = compile_model(arm26).geometry(q0)
    # measured 2.9e-11: the central difference's roundoff (eps l / h ~ 6e-11)
    np.testing.assert_allclose(-np.array(arms) @ qdot, numeric, atol=3e-10)


def test_compliant_tendon_strength_matches_opensim_equilibrium(arm26, ik, reference):
    """strength="compliant_tendon" with passive force: at each probed frame strength + passive
    is OpenSim's tendon force after equilibrateMuscles at activation 1 with zero speeds."""
    result = static_optimization(arm26, ik, cost="activation", strength="compliant_tendon",
                                 passive=True, activation_floor=0.0)
    assert not result.failures
    probe = pd.read_csv(reference / "opensim" / "arm26_so_strength_probe.csv")
    times = result.problem.times
    frames = [int(np.argmin(np.abs(times - max(t, 0.0)))) for t in probe.time]
    columns = [arm26.muscle_names.index(m) for m in probe.muscle]
    p = result.problem
    total = (p.scale + p.passive)[frames, columns]
    # measured 2.6e-7: OpenSim's equilibrateMuscles stops there
    np.testing.assert_allclose(total, probe.A_compliant_isometric.to_numpy(), rtol=2e-6)
