"""EMG-driven muscle forces along a measured motion against the coupled forward simulation:
the same excitations, replayed along the motion that ``simulate`` produced, give back
``simulate``'s tendon forces (two code paths: prescribed l^MT(t) per muscle vs. the coupled
musculoskeletal ODE, which is itself checked against OpenSim 4.6)."""

import numpy as np
import pandas as pd
import pytest

from brachium import simulate
from brachium.errors import InputError
from brachium.muscle.driven import emg_driven_forces
from brachium.muscle.equilibrium import solve_isometric_equilibrium


def test_replayed_excitations_give_the_simulated_tendon_forces(arm26, reference):
    controls = (reference / "arm26" / "OutputReference" / "ForwardDynamics" /
                "PhysiologicalResults" / "arm26_controls.sto")
    run = simulate(arm26, controls, t_end=0.5, step=0.002, rtol=1e-9, atol=1e-11)
    assert run.success
    from brachium.motion.forward import _excitation_function

    excite, _ = _excitation_function(arm26, controls)
    times = run.states.index.to_numpy()
    excitations = pd.DataFrame(np.array([excite(t) for t in times]), index=times,
                               columns=arm26.muscle_names)
    motion = run.states[["r_shoulder_elev", "r_elbow_flex"]]
    ours = emg_driven_forces(arm26, motion, excitations, rtol=1e-9, atol=1e-11)
    theirs = run.muscles.to_numpy()
    assert np.ptp(theirs, axis=0).min() > 5.0                 # forces really change
    np.testing.assert_allclose(ours.to_numpy(), theirs, rtol=0, atol=0.05)   # measured 0.012 N


def test_constant_length_and_excitation_stay_in_isometric_equilibrium(arm26):
    times = np.linspace(0.0, 0.3, 31)
    motion = pd.DataFrame({"r_shoulder_elev": 0.2, "r_elbow_flex": 1.0}, index=times)
    excitations = pd.DataFrame({"BIClong": 0.6, "TRIlat": 0.3}, index=times)
    out = emg_driven_forces(arm26, motion, excitations)
    from brachium.compile import compile_model

    lengths = np.array(compile_model(arm26).lengths([0.2, 1.0])).ravel()
    for name, a in (("BIClong", 0.6), ("TRIlat", 0.3)):
        j = arm26.muscle_names.index(name)
        expected = solve_isometric_equilibrium([arm26.muscles[j]], [[lengths[j]]], [[a]])
        np.testing.assert_allclose(out[name], expected.tendon_force[0, 0], rtol=1e-6)


def test_bad_input(arm26):
    times = np.linspace(0.0, 0.1, 11)
    motion = pd.DataFrame({"r_elbow_flex": 1.0}, index=times)
    with pytest.raises(InputError, match=r"\['BIC'\] are not muscles"):
        emg_driven_forces(arm26, motion, pd.DataFrame({"BIC": 0.5}, index=times))
    with pytest.raises(InputError, match="motion's frames"):
        emg_driven_forces(arm26, motion, pd.DataFrame({"BRA": 0.5}, index=times + 0.001))
