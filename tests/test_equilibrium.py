"""Isometric equilibrium: force balance over random (activation, length) pairs, bounds, rigid,
Millard's fibre floor, families mixed in one call."""

import dataclasses

import numpy as np
import pytest

from brachium.model import (
    ActiveForceLengthCurve,
    GeometryPath,
    Millard2012Curves,
    Muscle,
    PathPoint,
    Thelen2003Curves,
)
from brachium.muscle import millard2012, solve_isometric_equilibrium, thelen2003
from brachium.muscle.pennation import pennation_angle

PATH = GeometryPath((PathPoint("o", "ground", (0, 0, 0)), PathPoint("i", "ground", (0, 1, 0))))
CURVES = Thelen2003Curves(FmaxTendonStrain=0.033, KshapeActive=0.5, KshapePassive=4, Af=0.3,
                          Flen=1.8)
PENNATED = Muscle("TRIlong", PATH, 798.52, 0.134, 0.143, 0.20943951, curves=CURVES)
PARALLEL = Muscle("BRA", PATH, 987.26, 0.0858, 0.0535, 0.0, curves=CURVES)


@pytest.mark.parametrize("muscle", [PENNATED, PARALLEL])
def test_force_balance_at_random_states(muscle):
    rng = np.random.default_rng(1)
    n = 2000
    lmt = muscle.tendon_slack_length + muscle.optimal_fiber_length * rng.uniform(0.3, 1.9, n)
    a = rng.uniform(0.0, 1.0, n)
    s = solve_isometric_equilibrium([muscle], lmt[:, None], a[:, None])
    assert s.converged.all()
    assert np.isfinite(s.tendon_force).all()
    a_used = np.maximum(a, muscle.minimum_activation)
    lceN = s.normalized_fiber_length[:, 0]
    fibre = (a_used * thelen2003.active_force_length(lceN, CURVES)
             + thelen2003.passive_force_length(lceN, CURVES))
    along = fibre * np.cos(s.pennation_angle[:, 0]) * muscle.max_isometric_force
    ok = ~s.at_lower_bound[:, 0]
    assert ok.sum() >= 1900                         # measured: all 2000 (none slack here)
    np.testing.assert_allclose(along[ok], s.tendon_force[ok, 0],
                               atol=2e-8 * muscle.max_isometric_force)
    # geometry closes: l^MT = l^M cos(alpha) + l^T
    closed = s.fiber_length[:, 0] * np.cos(s.pennation_angle[:, 0]) + s.tendon_length[:, 0]
    np.testing.assert_allclose(closed, lmt, atol=1e-12)


def test_constant_thickness_pennation():
    s = solve_isometric_equilibrium([PENNATED], [[0.28]], [[1.0]])
    width = PENNATED.fiber_width
    assert s.fiber_length[0, 0] * np.sin(s.pennation_angle[0, 0]) == pytest.approx(width)
    assert pennation_angle(PENNATED.optimal_fiber_length, width) == pytest.approx(0.20943951)


def test_slack_musculotendon_sits_at_minimum_fibre_length_without_nan():
    s = solve_isometric_equilibrium([PENNATED], [[0.05], [0.0]], [[1.0], [0.5]])
    assert np.isfinite(s.fiber_length).all()
    assert s.at_lower_bound.all()
    assert (s.tendon_force == 0).all()


def test_rigid_tendon_option():
    rigid = dataclasses.replace(PARALLEL, ignore_tendon_compliance=True)
    lmt = 0.0535 + 0.0858 * 1.1
    s = solve_isometric_equilibrium([rigid], [[lmt]], [[1.0]])
    assert s.tendon_length[0, 0] == pytest.approx(rigid.tendon_slack_length)
    assert s.normalized_fiber_length[0, 0] == pytest.approx(1.1)
    expected = (thelen2003.active_force_length(1.1, CURVES)
                + thelen2003.passive_force_length(1.1, CURVES)) * rigid.max_isometric_force
    assert s.tendon_force[0, 0] == pytest.approx(expected)


MILLARD = Muscle("BIClong", PATH, 485.8, 0.1157, 0.2723, 0.0, minimum_activation=0.0,
                 curves=Millard2012Curves(ActiveForceLengthCurve(0.4327, 0.728, 1.595, 0.4613,
                                                                 0.0)))


def test_millard_fibre_stops_at_the_start_of_its_active_curve():
    lmt = MILLARD.tendon_slack_length + MILLARD.optimal_fiber_length * np.array([0.2, 0.43, 0.6])
    s = solve_isometric_equilibrium([MILLARD], lmt[:, None], [[1.0]])
    np.testing.assert_allclose(s.normalized_fiber_length[:2, 0], 0.4327)
    assert s.at_lower_bound[:2, 0].all() and not s.at_lower_bound[2, 0]
    assert (s.tendon_force[:2, 0] == 0).all()             # the tendon is slack there


def test_millard_rigid_tendon_pushed_below_the_floor_carries_no_force():
    rigid = dataclasses.replace(MILLARD, ignore_tendon_compliance=True)
    lmt = rigid.tendon_slack_length + rigid.optimal_fiber_length * np.array([0.3, 0.9])
    s = solve_isometric_equilibrium([rigid], lmt[:, None], [[1.0]])
    assert s.tendon_force[0, 0] == 0 and s.at_lower_bound[0, 0]
    expected = (millard2012.active_force_length(0.9, rigid.curves)
                + millard2012.passive_force_length(0.9, rigid.curves))
    assert s.tendon_force[1, 0] == pytest.approx(expected * rigid.max_isometric_force)


def test_families_mixed_in_one_call_match_separate_calls():
    muscles = [PENNATED, MILLARD, PARALLEL]
    rng = np.random.default_rng(4)
    lmt = np.array([m.tendon_slack_length + m.optimal_fiber_length for m in muscles])
    lmt = lmt * rng.uniform(0.9, 1.1, (30, 3))
    together = solve_isometric_equilibrium(muscles, lmt, 0.8)
    for j, m in enumerate(muscles):
        alone = solve_isometric_equilibrium([m], lmt[:, [j]], 0.8)
        np.testing.assert_array_equal(together.tendon_force[:, j], alone.tendon_force[:, 0])


def test_compiled_single_frame_solve_equals_numpy():
    """``compiled=True``: one frame's force balance by a CasADi function (Thelen, De Groote,
    OpenSim 3.x Thelen), the same fibre lengths and flags as NumPy's, also at the lower bound and
    with a rigid tendon; Millard (not FAST_SYMBOLIC) stays with NumPy."""
    from brachium.model import DeGrooteFregly2016Curves, Thelen2003DeprecatedCurves

    degroote = dataclasses.replace(PENNATED, name="dg", curves=DeGrooteFregly2016Curves())
    old = dataclasses.replace(PARALLEL, name="old", curves=Thelen2003DeprecatedCurves(),
                              minimum_activation=0.0)
    rigid = dataclasses.replace(PARALLEL, name="rigid", ignore_tendon_compliance=True)
    groups = [[PENNATED, PARALLEL, rigid], [degroote], [old], [MILLARD, PENNATED]]
    rng = np.random.default_rng(5)
    for muscles in groups:
        rest = np.array([m.tendon_slack_length + m.optimal_fiber_length for m in muscles])
        for scale in (0.3, 0.95, 1.0, 1.2, 1.6):          # 0.3: slack, at the lower bound
            lmt, a = scale * rest[None, :], rng.uniform(0, 1, (1, len(muscles)))
            numpy = solve_isometric_equilibrium(muscles, lmt, a)
            compiled = solve_isometric_equilibrium(muscles, lmt, a, compiled=True)
            np.testing.assert_allclose(compiled.fiber_length, numpy.fiber_length, rtol=1e-12,
                                       atol=1e-15)
            np.testing.assert_array_equal(compiled.converged, numpy.converged)
            np.testing.assert_array_equal(compiled.at_lower_bound, numpy.at_lower_bound)
            assert compiled.converged.all()
