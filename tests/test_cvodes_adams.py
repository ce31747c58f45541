"""simulate(method="adams", jit=True): CVODES Adams driven from C (motion/cvodes_adams.c)."""

import numpy as np
import pandas as pd
import pytest

import brachium
from brachium.motion import cvodes_adams

from .test_dormand_prince import SWING
from .test_dynamics import pendulum

pytestmark = pytest.mark.usefixtures("cvodes_plugin")


def through_casadi(monkeypatch, run):
    """``run()`` with the compiled loop switched off: CasADi's cvodes integrator."""
    with monkeypatch.context() as patch:
        patch.setattr(cvodes_adams, "available", lambda: False)
        patch.delenv("BRACHIUM_REQUIRE_JIT", raising=False)   # switched off on purpose
        return run()


def test_compiled_loop_takes_casadis_cvodes_steps_on_arm26(arm26_bra, monkeypatch):
    """The same solver with the same calls and options: the same states to roundoff over 1 s
    (through BRA's wrap onset), at a loose and at the default tolerance."""
    for rtol, atol in ((1e-4, 1e-6), (1e-6, 1e-8)):
        run = lambda: brachium.simulate(arm26_bra, lambda t: np.full(1, 0.5), t_end=1.0,  # noqa
                                        jit=True, rtol=rtol, atol=atol)  # noqa: B023
        loop, casadi = run(), through_casadi(monkeypatch, run)
        assert loop.success and loop.message.endswith("(compiled loop)")
        assert loop.backend == "compiled-loop" and casadi.backend == "native"
        assert casadi.success and "compiled loop" not in casadi.message
        np.testing.assert_allclose(loop.states.to_numpy(), casadi.states.to_numpy(), rtol=0,
                                   atol=1e-12)


def test_compiled_loop_stops_where_the_controls_bend(monkeypatch):
    """Reserve torques from a table bending at 0.25 s and 0.6 s (not output times): CasADi's
    stop times there, so the same states; and within 1e-8 of a tight run."""
    controls = pd.DataFrame({"shoulder_motor": [0.0, 2.0, -1.0, -1.0],
                             "elbow_motor": [1.0, -0.5, 0.5, 0.0]}, index=[0.0, 0.25, 0.6, 1.0])
    run = lambda **options: brachium.simulate(  # noqa: E731
        pendulum(), controls, t_end=1.0, step=0.1, initial=SWING, jit=True,
        reserves={"shoulder_motor": ("theta1", 2.0), "elbow_motor": ("theta2", 0.5)}, **options)
    loop = run(rtol=1e-10, atol=1e-12)
    casadi = through_casadi(monkeypatch, lambda: run(rtol=1e-10, atol=1e-12))
    assert loop.message.endswith("(compiled loop)") and casadi.success
    assert loop.backend == "compiled-loop"
    np.testing.assert_allclose(loop.states.to_numpy(), casadi.states.to_numpy(), rtol=0,
                               atol=1e-13)
    tight = run(method="RK45", rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(loop.states.to_numpy(), tight.states.to_numpy(), atol=1e-8)


def test_compiled_loop_reports_where_cvodes_failed():
    """A NaN initial state: CVODES's flag and message, no states; ``simulate`` (refusing a NaN
    state, so started where the right-hand side overflows: a speed of 1e200 rad/s) then goes
    the CasADi way and reports the run as failed at t = 0."""
    from brachium.motion.forward import _control_pieces, _native_library

    times = np.linspace(0.0, 0.1, 11)
    grid, pieces = _control_pieces(lambda t: np.zeros(0), np.zeros(0), times)
    states, failure = cvodes_adams.integrate(_native_library(pendulum(), True, ()), grid, pieces,
                                             np.array([np.nan, 0.0, 0.0, 0.0]), 1e-6, 1e-8, 500)
    assert len(states) == 0
    assert failure.startswith("CVODES Adams (compiled loop) stopped at t = 0 s, flag -9")
    assert "right-hand side" in failure or "rhs" in failure.lower()
    result = brachium.simulate(pendulum(), lambda t: np.zeros(0), t_end=0.1, jit=True,
                               initial=dict(q=[0.0, 0.0], qdot=[1e200, 0.0]))
    assert not result.success and len(result.states) == 1
    assert "between t = 0 and 0.01 s" in result.message
