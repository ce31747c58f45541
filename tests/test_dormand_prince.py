"""simulate(method="RK45", jit=True): SciPy's RK45 in machine code (motion/dormand_prince.c)."""

import re

import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp

import brachium
from brachium.motion.forward import _native_rhs

from .test_dynamics import pendulum

SWING = dict(q=[0.8, 0.3], qdot=[0.0, 0.0])


def right_hand_sides(result) -> int:
    return int(re.search(r"(\d+) right-hand sides", result.message).group(1))


def scipy_rk45(rhs, result, controls, **tolerances):
    """SciPy's RK45 on the same right-hand side, from the same state, at the same times."""
    times = result.states.index.to_numpy()
    return solve_ivp(lambda t, x: np.array(rhs(x, controls)).ravel(), (times[0], times[-1]),
                     result.states.iloc[0].to_numpy(), method="RK45", t_eval=times,
                     **tolerances)


def test_compiled_rk45_takes_scipys_steps_on_the_pendulum():
    """Same steps, step sizes and continuous extension as SciPy's RK45 (solving the virtual
    machine's right-hand side): same number of right-hand sides, same states to roundoff."""
    model, none = pendulum(), lambda t: np.zeros(0)
    compiled = brachium.simulate(model, none, t_end=1.0, initial=SWING, step=0.03, jit=True,
                                 method="RK45", rtol=1e-6, atol=1e-9)
    assert compiled.success and compiled.message.startswith("RK45 (compiled): reached t = 0.99")
    assert compiled.backend == "compiled-loop"
    reference = scipy_rk45(_native_rhs(model, True, ()), compiled, np.zeros(0), rtol=1e-6,
                           atol=1e-9)
    assert right_hand_sides(compiled) == reference.nfev
    np.testing.assert_allclose(compiled.states.to_numpy(), reference.y.T, rtol=0, atol=1e-12)
    plain = brachium.simulate(model, none, t_end=1.0, initial=SWING, step=0.03, method="RK45",
                              rtol=1e-6, atol=1e-9, jit=False)
    np.testing.assert_allclose(compiled.states.to_numpy(), plain.states.to_numpy(), atol=1e-12)


def test_compiled_rk45_takes_scipys_steps_on_arm26(arm26_bra):
    """arm26 (BRA alone) at constant excitation, before its path's first kink (where roundoff
    picks the branch of a stage): SciPy's steps, to roundoff."""
    excite = lambda t: np.full(1, 0.5)  # noqa: E731
    compiled = brachium.simulate(arm26_bra, excite, t_end=0.07, jit=True, method="RK45",
                                 rtol=1e-4, atol=1e-6)
    reference = scipy_rk45(_native_rhs(arm26_bra, True, ()), compiled, np.full(1, 0.5),
                           rtol=1e-4, atol=1e-6)
    assert compiled.success and right_hand_sides(compiled) == reference.nfev
    assert compiled.backend == "compiled-loop"
    # measured 3e-12 relative; roundoff-chaotic near the kink (a stage's branch), so looser
    np.testing.assert_allclose(compiled.states.to_numpy(), reference.y.T, rtol=1e-9, atol=1e-12)


def test_compiled_rk45_ends_steps_where_the_controls_bend():
    """Reserve torques from a table that bends at 0.25 s and 0.6 s (not output times): steps end
    there, as CVODES's do, so both tight runs agree (CVODES at rtol 1e-11 as the reference)."""
    controls = pd.DataFrame({"shoulder_motor": [0.0, 2.0, -1.0, -1.0],
                             "elbow_motor": [1.0, -0.5, 0.5, 0.0]}, index=[0.0, 0.25, 0.6, 1.0])
    run = lambda step=0.1, **options: brachium.simulate(  # noqa: E731
        pendulum(), controls, t_end=1.0, step=step, initial=SWING,
        reserves={"shoulder_motor": ("theta1", 2.0), "elbow_motor": ("theta2", 0.5)}, **options)
    compiled = run(jit=True, method="RK45", rtol=1e-10, atol=1e-12)
    reference = run(rtol=1e-11, atol=1e-13, jit=False)
    assert compiled.success and reference.success
    np.testing.assert_allclose(compiled.states.to_numpy(), reference.states.to_numpy(),
                               atol=1e-8)
    coarse = run(jit=True, method="RK45", rtol=1e-10, atol=1e-12, step=0.5)
    np.testing.assert_allclose(coarse.states.to_numpy(), reference.states.iloc[::5].to_numpy(),
                               atol=1e-8)


def test_compiled_rk45_reports_a_state_it_cannot_start_from():
    """A speed of 1e200 rad/s (a NaN state is refused before the run): the right-hand side
    overflows at the initial state."""
    result = brachium.simulate(pendulum(), lambda t: np.zeros(0), t_end=0.1, jit=True,
                               method="RK45", initial=dict(q=[0.0, 0.0], qdot=[1e200, 0.0]))
    assert not result.success and len(result.states) == 1
    assert "stopped at t = 0 s: the right-hand side failed or was not finite at the initial" \
        in result.message
