"""OpenSim 2.x's Thelen muscle (3.x ``Thelen2003Muscle_Deprecated``): its curves and fibre
velocity against the equations of that implementation evaluated by hand, continuity at its
branch points, and its activation dynamics."""

import math

import casadi as ca
import numpy as np
import pytest

from brachium.errors import ModelError
from brachium.model import Muscle, Thelen2003DeprecatedCurves
from brachium.muscle import thelen2003_deprecated as old
from brachium.muscle.activation import activation_rate
from brachium.muscle.replace import deprecated_thelen_muscles

P = Thelen2003DeprecatedCurves()         # OpenSim 3.x defaults (arm26's values)


def test_tendon_curve_constants():
    e0 = P.FmaxTendonStrain
    # linear region: 1.712/e0 (e - 0.609 e0) + 0.333333, plus 0.001 (1 + e)
    assert old.tendon_force_length(e0, P) == pytest.approx(1.712 * 0.391 + 0.333333 + 0.001033,
                                                           abs=1e-12)
    toe = 0.333333 * (math.exp(3 * 0.01 / (0.609 * e0)) - 1) / (math.exp(3) - 1) + 0.00101
    assert old.tendon_force_length(0.01, P) == pytest.approx(toe, abs=1e-12)
    assert old.tendon_force_length(0.0, P) == pytest.approx(0.001, abs=1e-15)
    assert old.tendon_force_length(-0.1, P) == pytest.approx(0.0009, abs=1e-15)   # never slack
    h = 1e-7
    for strain in (-0.01, 0.01, 0.03):
        fd = (old.tendon_force_length(strain + h, P) - old.tendon_force_length(strain - h, P)) / 2 / h
        # measured 3.4e-10: the central difference's roundoff (eps / h ~ 2e-9)
        assert old.tendon_force_length_derivative(strain, P) == pytest.approx(fd, rel=1e-8)


def test_passive_curve_is_not_shifted_to_zero():
    assert old.passive_force_length(1.0, P) == pytest.approx(math.exp(-4.0), abs=1e-15)
    assert old.passive_force_length(1.6, P) == pytest.approx(1.0, abs=1e-12)
    assert old.passive_force_length(1.7, P) == pytest.approx(1 + 4 / 0.6 * 0.1, abs=1e-12)
    assert old.passive_force_length(0.7, P) == pytest.approx(math.exp(4 * -0.3 / 0.6 - 4))


def test_fiber_velocity_branches():
    a, fal = 0.5, 1.0
    afl, scale = a * fal, (5 + a * 5) / 10          # Vmax(a) = Vmax0 + a (Vmax - Vmax0)
    v = lambda f: float(old.fiber_velocity(a, fal, f, P))   # noqa: E731
    assert v(afl) == pytest.approx(0.0, abs=1e-15)
    assert v(0.25) == pytest.approx(-0.25 / (0.5 + 0.25 / 0.3 + 0.05) * scale, rel=1e-12)
    b = (2 + 2 / 0.3) * (afl * 1.8 - 0.7) / 0.8
    assert v(0.7) == pytest.approx(0.2 / (b + 0.05) * scale, rel=1e-12)
    top = 0.95 * afl * 1.8
    for point in (0.0, top):                         # continuous where the branches meet
        assert v(point + 1e-9) == pytest.approx(v(point - 1e-9), abs=1e-7)   # measured 2.3e-8
    assert v(-0.1) < v(0.0) < v(afl) < v(top) < v(top + 0.1)
    # at zero activation (floored at 1e-6 here only) any force is beyond 0.95 Flen a f_L:
    # linear there, finite thanks to the damping, at Vmax0
    idle = [float(old.fiber_velocity(0.0, 1.0, f, P)) for f in (0.1, 0.2, 0.3)]
    assert idle[2] - idle[1] == pytest.approx(idle[1] - idle[0], rel=1e-12)   # 6.7e-16
    assert 0 < idle[0] < idle[1] and np.isfinite(idle).all()


def test_symbolic_equals_numeric():
    f = ca.SX.sym("f")
    expression = old.fiber_velocity(0.3, 0.9, f, P)
    fn = ca.Function("v", [f], [expression])
    for value in (-0.2, 0.1, 0.27, 0.4, 0.6):
        assert float(fn(value)) == pytest.approx(float(old.fiber_velocity(0.3, 0.9, value, P)),
                                                 rel=1e-14)


def _muscle(**kw):
    return Muscle("m", None, 500.0, 0.1, 0.2, curves=P, minimum_activation=0.0, **kw)


def test_activation_has_no_factor_and_no_floor():
    m = _muscle(activation_time_constant=0.01, deactivation_time_constant=0.04)
    assert activation_rate(m, 0.8, 0.3) == pytest.approx(0.5 / 0.01)
    assert activation_rate(m, 0.0, 0.3) == pytest.approx(-0.3 / 0.04)
    assert activation_rate(m, 0.0, 1e-5) == pytest.approx(-1e-5 / 0.04)   # decays below 0.01


def test_replacement_keeps_parameters(arm26):
    model = deprecated_thelen_muscles(arm26)
    for before, after in zip(arm26.muscles, model.muscles, strict=True):
        assert after.curves == Thelen2003DeprecatedCurves(
            before.curves.FmaxTendonStrain, before.curves.FmaxMuscleStrain,
            before.curves.KshapeActive, before.curves.KshapePassive, before.curves.Af,
            before.curves.Flen, 0.05, before.max_contraction_velocity,
            before.max_contraction_velocity / 2)
        assert (after.max_isometric_force, after.tendon_slack_length) == (
            before.max_isometric_force, before.tendon_slack_length)
        assert after.minimum_activation == 0.0
    with pytest.raises(ModelError, match="only Thelen2003 muscles"):
        deprecated_thelen_muscles(deprecated_thelen_muscles(arm26))


def test_osim_element_reads_as_the_replacement(arm26, reference, tmp_path):
    """An arm26 whose muscles are ``Thelen2003Muscle_Deprecated`` elements (Vmax, Vmax0,
    damping, no max_contraction_velocity) loads as ``deprecated_thelen_muscles(arm26)``."""
    import brachium

    text = (reference / "models" / "arm26.osim").read_text()
    text = text.replace("<Thelen2003Muscle ", "<Thelen2003Muscle_Deprecated ").replace(
        "</Thelen2003Muscle>", "</Thelen2003Muscle_Deprecated>").replace(
        "<max_contraction_velocity>10</max_contraction_velocity>",
        "<Vmax>10</Vmax><Vmax0>5</Vmax0><damping>0.05</damping>")
    (tmp_path / "arm26_old.osim").write_text(text)
    loaded = brachium.load_model(tmp_path / "arm26_old.osim")
    assert loaded.muscles == deprecated_thelen_muscles(arm26).muscles
    assert np.all([isinstance(m.curves, Thelen2003DeprecatedCurves) for m in loaded.muscles])
