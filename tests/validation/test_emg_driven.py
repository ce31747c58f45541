"""EMG-driven muscle forces along a measured motion: against the coupled forward simulation (the
same excitations, replayed along the motion that ``simulate`` produced, give back ``simulate``'s
tendon forces: prescribed l^MT(t) per muscle vs. the coupled musculoskeletal ODE, which is itself
checked against OpenSim 4.6), and against OpenSim 2.x's computed muscle control (its
excitations along its kinematics give back its actuator forces)."""

import numpy as np
import pandas as pd
import pytest

from brachium import simulate
from brachium.errors import InputError
from brachium.io import read_storage
from brachium.muscle.driven import emg_driven_forces
from brachium.muscle.equilibrium import solve_isometric_equilibrium
from brachium.muscle.replace import deprecated_thelen_muscles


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
        # measured 3.4e-10: the ODE's tolerances (default), so a margin for its steps
        np.testing.assert_allclose(out[name], expected.tendon_force[0, 0], rtol=1e-8)


def test_bad_input(arm26):
    times = np.linspace(0.0, 0.1, 11)
    motion = pd.DataFrame({"r_shoulder_elev": 0.0, "r_elbow_flex": 1.0}, index=times)
    with pytest.raises(InputError, match=r"no column for coordinate\(s\) \['r_shoulder_elev'\]"):
        emg_driven_forces(arm26, motion[["r_elbow_flex"]], pd.DataFrame({"BRA": 0.5}, index=times))
    with pytest.raises(InputError, match=r"\['BIC'\] name no muscle"):
        emg_driven_forces(arm26, motion, pd.DataFrame({"BIC": 0.5}, index=times))
    with pytest.raises(InputError, match="motion's frames"):
        emg_driven_forces(arm26, motion, pd.DataFrame({"BRA": 0.5}, index=times + 0.001))


def test_cmc_excitations_along_cmc_kinematics_give_cmc_forces(arm26, reference):
    """The reference CMC run (OpenSim 2.x): its excitations (controls) along its kinematics give
    its actuator forces within 3 % of each muscle's peak with OpenSim 2.x's Thelen muscles
    (measured 0.8-2.0 %, BRA most: the old cylinder wrap leaves BRA up to 22 um shorter).
    OpenSim 4.6's Thelen muscle gives other forces (BICshort and BRA off by 30-36 %)."""
    cmc = reference / "arm26" / "OutputReference" / "ComputedMuscleControl" / "Results"
    motion = read_storage(cmc / "arm26_Kinematics_q.sto")[["r_shoulder_elev", "r_elbow_flex"]]
    controls, actuation = (read_storage(cmc / f"arm26_{n}.sto")
                           for n in ("controls", "Actuation_force"))
    names = arm26.muscle_names
    excitations = pd.DataFrame({n: np.interp(motion.index, controls.index, controls[n])
                                for n in names}, index=motion.index)
    reported = pd.DataFrame({n: np.interp(motion.index, actuation.index, actuation[n])
                             for n in names}, index=motion.index)

    def error(model):
        forces = emg_driven_forces(model, motion, excitations, rtol=1e-8, atol=1e-10)
        return ((forces - reported).abs().max() / reported.abs().max()).to_numpy()

    assert error(deprecated_thelen_muscles(arm26)).max() < 0.03
    assert error(arm26).max() > 0.2
