"""Isometric equilibrium: force balance over random (activation, length) pairs, bounds, rigid."""

import dataclasses

import numpy as np
import pytest

from brachium.model import GeometryPath, Muscle, PathPoint, Thelen2003Curves
from brachium.muscle import solve_isometric_equilibrium, thelen2003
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
