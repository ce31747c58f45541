"""Bad input to the motion functions: clear errors that name what is wrong."""

import numpy as np
import pandas as pd
import pytest

import brachium
from brachium.errors import InputError
from brachium.motion.smoothing import butterworth3, differentiate, pad_reflected

from .test_dynamics import pendulum


def test_simulate_refuses_bad_times_and_excitations(arm26):
    with pytest.raises(InputError, match="t_end"):
        brachium.simulate(pendulum(), lambda t: np.zeros(0), t_end=0.0)
    with pytest.raises(InputError, match="method 'rk4'"):
        brachium.simulate(pendulum(), lambda t: np.zeros(0), t_end=0.1, method="rk4")
    table = pd.DataFrame({"BRA": [0.1, 0.1]}, index=[0.0, 1.0])
    with pytest.raises(InputError, match=r"no column for muscle\(s\) or reserve\(s\) \['TRIlong'"):
        brachium.simulate(arm26, table, t_end=0.1)
    with pytest.raises(InputError, match="gave 1 values for 6 muscles and reserves"):
        brachium.simulate(arm26, lambda t: [0.1], t_end=0.1)
    with pytest.raises(InputError, match="'elbow' is not a free coordinate"):
        brachium.simulate(arm26, table, t_end=0.1, reserves={"r": ("elbow", 1.0)})
    with pytest.raises(InputError, match=r"initial\['q'\] has 1 values, expected 2"):
        brachium.simulate(pendulum(), lambda t: np.zeros(0), t_end=0.1, initial={"q": [0.0]})


def test_inverse_kinematics_needs_model_markers(arm26):
    columns = pd.MultiIndex.from_product([["nowhere"], ["x", "y", "z"]])
    markers = pd.DataFrame(np.zeros((2, 3)), columns=columns, index=[0.0, 0.01])
    with pytest.raises(InputError, match="no marker of model"):
        brachium.inverse_kinematics(arm26, markers)


def test_differentiation_refuses_bad_times():
    with pytest.raises(InputError, match="frame 3 .* times must increase"):
        differentiate([0, 1, 2, 2, 4, 5, 6], np.zeros(7))
    with pytest.raises(InputError, match="at least 6"):
        differentiate([0, 1, 2], np.zeros(3))


def test_padding_and_filter_keep_a_line():
    """OpenSim's padding keeps value and slope; its filter passes a straight line unchanged."""
    x = np.linspace(0.0, 1.0, 50)[:, None] * [2.0, -1.0]
    padded = pad_reflected(x, 25)
    steps = np.diff(padded, axis=0)
    np.testing.assert_allclose(steps, np.broadcast_to(steps[0], steps.shape), atol=1e-12)
    assert padded.shape == (100, 2)
    t = np.arange(200) * 0.01
    line = 3 + 0.5 * t
    filtered = butterworth3(pad_reflected(line, 100), 0.01, 6.0)[100:-100]
    np.testing.assert_allclose(filtered, line, atol=1e-9)
    value, speed, acceleration = differentiate(t, np.sin(2 * t), lowpass_hz=None)
    np.testing.assert_allclose(speed[5:-5, 0], 2 * np.cos(2 * t[5:-5]), atol=1e-6)   # natural ends
    np.testing.assert_allclose(acceleration[10:-10, 0], -4 * np.sin(2 * t[10:-10]),
                               atol=2e-5)                                  # measured 3e-6


def test_the_filter_loop_and_scipys_lfilter_agree(monkeypatch):
    """Short signals run OpenSim's recursion as a loop (no SciPy import), long ones SciPy's
    lfilter from the same initial state: the same numbers to roundoff, and the loop equals the
    recursion written out at a few samples."""
    from brachium.motion import smoothing

    x = np.cumsum(np.random.default_rng(0).normal(size=(3000, 3)), axis=0)
    looped = butterworth3(x, 0.01, 6.0)
    monkeypatch.setattr(smoothing, "LOOP_SAMPLES", 10)
    filtered = butterworth3(x, 0.01, 6.0)
    np.testing.assert_allclose(looped, filtered, rtol=0, atol=1e-11 * np.abs(x).max())
    a, b = np.array([1.0, 0.5, 0.25, 0.125]), np.array([1.0, -0.5, 0.2, -0.1])
    y = smoothing._recursion(x[:6], a, b)
    np.testing.assert_array_equal(y[:3], x[:6][:3])
    expected = a @ x[5:1:-1] - b[1:] @ y[4:1:-1]
    np.testing.assert_allclose(y[5], expected, rtol=1e-15)


def test_inverse_kinematics_continues_over_missing_markers(arm26, reference):
    from brachium.io import read_trc

    markers = read_trc(reference / "arm26" / "InverseKinematics" / "arm26_elbow_flex.trc")
    full = brachium.inverse_kinematics(arm26, markers)
    gappy = markers.copy()
    gappy.iloc[10:20, gappy.columns.get_loc(("r_radius_styloid", "x"))] = np.nan
    result = brachium.inverse_kinematics(arm26, gappy)
    assert (result.errors["missing"].iloc[10:20] == "r_radius_styloid").all()
    assert (result.errors["missing"].drop(result.errors.index[10:20]) == "").all()
    assert (result.errors["markers"].iloc[10:20] == full.errors["markers"].iloc[0] - 1).all()
    gap = np.abs(result.coordinates - full.coordinates).to_numpy()
    assert gap[:10].max() < 1e-9 and gap[10:20].max() < np.radians(2.0)


@pytest.mark.parametrize("jit", [False, True])
def test_failed_simulation_keeps_the_states_reached(jit):
    """A reserve torque of 2e8 N·m from t = 0.165 s (a NaN control, the earlier trigger, is now
    refused before the run): CVODES fails, the run goes on one output interval at a time and
    stops in the one that holds the jump, keeping the states up to its start (those of a run
    that ends there)."""
    def control(t):
        return np.array([1e8 if t > 0.165 else 1.0])

    run = lambda t_end, excite: brachium.simulate(  # noqa: E731
        pendulum(), excite, t_end=t_end, initial=dict(q=[0.8, 0.3], qdot=[0.0, 0.0]), jit=jit,
        reserves={"motor": ("theta1", 2.0)}, rtol=1e-10, atol=1e-12)
    failed, clean = run(0.3, control), run(0.16, lambda t: np.ones(1))
    assert not failed.success
    assert failed.backend == ("native" if jit else "vm")      # the restarts, through CasADi
    assert "between t = 0.16 and 0.17 s" in failed.message
    assert failed.states.index[-1] == pytest.approx(0.16)
    # measured 2.7e-9: both runs at rtol 1e-10, apart only by the restarts' step choices
    np.testing.assert_allclose(failed.states.to_numpy(), clean.states.to_numpy(), atol=1e-7)


def test_bdf_falls_back_to_adams_at_a_path_kink(arm26):
    run = brachium.simulate(arm26, lambda t: np.full(6, 0.5), t_end=0.1, method="bdf")
    adams = brachium.simulate(arm26, lambda t: np.full(6, 0.5), t_end=0.1)
    assert run.success and run.message.startswith("CVODES BDF failed")
    np.testing.assert_allclose(run.states.to_numpy(), adams.states.to_numpy())


def test_compiled_simulation_gives_the_same_states_and_tendon_forces(arm26_bra):
    """jit=True: the right-hand side, the output table's tendon forces and the lengths of the
    initial equilibrium as machine code (arm26 with BRA alone)."""
    excite = lambda t: np.full(1, 0.3 + 0.4 * t)  # noqa: E731
    plain = brachium.simulate(arm26_bra, excite, t_end=0.2, jit=False)
    fast = brachium.simulate(arm26_bra, excite, t_end=0.2, jit=True)
    assert plain.success and fast.success
    assert fast.backend != "vm" and plain.backend == "vm"    # the loop, or its restarts
    np.testing.assert_allclose(fast.states.iloc[0], plain.states.iloc[0], rtol=1e-12)
    # measured 0 (states) and 0 (forces) here; kept at the integrator's accuracy (rtol 1e-6):
    # where AVX2/libmvec code differs from the VM in a last bit, CVODES's steps may differ
    np.testing.assert_allclose(fast.states.to_numpy(), plain.states.to_numpy(), atol=1e-6)
    forces = plain.muscles.to_numpy()
    assert forces.min() > 1.0                              # muscles that pull
    np.testing.assert_allclose(fast.muscles.to_numpy(), forces, rtol=1e-5)
