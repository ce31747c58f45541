"""The arm26 tutorial pipeline against OpenSim: markers -> inverse kinematics -> inverse dynamics,
and muscle-driven forward simulation.

IK and ID are checked against OpenSim's reference outputs in ../shared/reference/arm26 (OpenSim
4.6 reproduces them to all printed digits). The forward-dynamics references there come from
OpenSim 2.x, whose Thelen muscle differs from 4.6's (``muscle.thelen2003_deprecated``): OpenSim
4.6 itself, driven by the same controls from the same initial state, ends 7.8 deg (shoulder) and
24 deg (elbow) away from them. So forward simulation is checked twice: with the OpenSim 2.x
muscles against the reference states, and with arm26 as it is against OpenSim 4.6 run live
(bench/opensim_forward_worker.py) on the same controls. At equal states our tendon forces and
fibre velocities equal OpenSim's to 1e-11 N and 1e-12 m/s; the accelerations differ where an
ellipsoid wrap is active, because OpenSim applies path tension there with its
``computeMomentArm``-like geometry, which is not -dL/dq (see README, 'Where OpenSim is wrong').
And OpenSim 4.6 does not clamp excitation at the activation floor (its activation state drifts
below it); ``simulate(..., excitation_floor=False)`` does the same. So the comparison runs on
arm26 as it is (our default and OpenSim's activation semantics) and with its ellipsoid wraps
deactivated in both.
"""

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from brachium.io.storage import read_storage
from brachium.io.trc import read_trc
from brachium.model import WrapEllipsoid
from brachium.motion.forward import simulate
from brachium.motion.inverse_dynamics import inverse_dynamics
from brachium.motion.inverse_kinematics import inverse_kinematics
from brachium.muscle.replace import deprecated_thelen_muscles

WORKER = Path(__file__).resolve().parents[2] / "bench" / "opensim_forward_worker.py"
COORDINATES = ["r_shoulder_elev", "r_elbow_flex"]


@pytest.fixture(scope="module")
def tutorial(reference):
    return reference / "arm26"


@pytest.mark.parametrize("jit", [False, True], ids=["vm", "jit"])
def test_inverse_kinematics_matches_opensim(arm26, tutorial, jit, request, measured):
    if jit:
        request.getfixturevalue("simd")
    markers = read_trc(tutorial / "InverseKinematics" / "arm26_elbow_flex.trc")
    result = inverse_kinematics(arm26, markers, jit=jit)
    assert result.backend == ("simd" if jit else "vm") and result.success
    theirs = read_storage(tutorial / "OutputReference" / "InverseKinematics"
                          / "arm26_InverseKinematics.mot")
    error = np.degrees(result.coordinates[COORDINATES].to_numpy()) - theirs[COORDINATES].to_numpy()
    rms = np.sqrt((error**2).mean(axis=0))
    print(f"IK RMS vs OpenSim (deg): {rms}; marker RMS up to {result.errors['rms'].max() * 1e3:.2f} mm")
    assert (rms < 0.1).all()                       # issue target; measured 3e-4, 1.2e-3 deg
    assert (rms < 0.01).all()
    assert result.errors["rms"].max() < 1.5e-3     # OpenSim's ~0.6 mm
    assert (result.errors["markers"] == 3).all()
    measured("arm26 tutorial: inverse kinematics, 121 frames (shoulder, elbow)",
             f"{rms[0]:.1e}°, {rms[1]:.1e}° RMS", oracle="OpenSim 4.6's IK of the same trial",
             tolerance="0.1° RMS")


@pytest.mark.parametrize("folder, lowpass, tolerance", [
    ("FilteredResults", 6.0, 2e-4),      # issue target 1e-2 N m; measured 4e-5
    ("UnfilteredResults", None, 2e-8),   # same quintic spline, no filter; measured 3e-9
])
@pytest.mark.parametrize("jit", [False, True], ids=["vm", "jit"])
def test_inverse_dynamics_matches_opensim(arm26, tutorial, folder, lowpass, tolerance, jit,
                                          request, measured):
    if jit:
        request.getfixturevalue("simd")
    out = tutorial / "OutputReference"
    motion = read_storage(out / "InverseKinematics" / "arm26_InverseKinematics.mot")
    ours = inverse_dynamics(arm26, motion, lowpass_hz=lowpass, jit=jit)
    assert ours.attrs["backend"] == ("simd" if jit else "vm")
    theirs = read_storage(out / "InverseDynamics" / folder / "arm26_InverseDynamics.sto")
    assert list(ours.columns) == list(theirs.columns)
    rms = np.sqrt(((ours.to_numpy() - theirs.to_numpy()) ** 2).mean(axis=0))
    print(f"ID {folder} RMS vs OpenSim (N m): {rms}")
    assert (rms < tolerance).all()
    measured(f"arm26 tutorial: inverse dynamics, {'6 Hz low-pass' if lowpass else 'no filter'}",
             f"{rms.max():.1e} N·m RMS", oracle=f"OpenSim 4.6's InverseDynamics/{folder}",
             tolerance=f"{tolerance:g} N·m RMS")
    assert np.abs(theirs.to_numpy()).max() > 2.0              # a real load


def test_spline_smoothing_option_is_close(arm26, tutorial):
    out = tutorial / "OutputReference"
    motion = read_storage(out / "InverseKinematics" / "arm26_InverseKinematics.mot")
    ours = inverse_dynamics(arm26, motion, smoothing="spline")
    theirs = read_storage(out / "InverseDynamics" / "FilteredResults" / "arm26_InverseDynamics.sto")
    inner = slice(10, -10)            # a cubic smoothing spline differs most at the ends
    rms = np.sqrt(((ours.to_numpy() - theirs.to_numpy())[inner] ** 2).mean(axis=0))
    print(f"ID with a GCV smoothing spline, RMS vs OpenSim's filter (N m): {rms}")
    assert (rms < 0.05).all()


def _initial(states, muscles):
    row = states.iloc[0]
    return dict(coordinates={c: row[c] for c in COORDINATES},
                speeds={c: row[f"{c}_u"] for c in COORDINATES},
                activation={m: row[f"{m}.activation"] for m in muscles},
                fiber_length={m: row[f"{m}.fiber_length"] for m in muscles})


@pytest.mark.parametrize("ellipsoids, floor, tolerance", [
    (True, True, 0.6),      # measured 0.23-0.55 deg
    (True, False, 0.6),     # OpenSim's non-conservative ellipsoid path forces
    (False, False, 0.15),   # measured 0.04-0.13 deg
])
@pytest.mark.parametrize("variant", ["Physiological", "Nonphysiological", "ModifiedPhysiological"])
def test_forward_simulation_matches_opensim(arm26, tutorial, opensim_python, tmp_path, variant,
                                            ellipsoids, floor, tolerance, measured):
    model = arm26 if ellipsoids else arm26.without_wraps(WrapEllipsoid)
    folder = tutorial / "OutputReference" / "ForwardDynamics" / f"{variant}Results"
    old = read_storage(folder / "arm26_states.sto")
    controls = folder / "arm26_controls.sto"
    start = _initial(old, arm26.muscle_names)
    (tmp_path / "initial.json").write_text(json.dumps(start))
    t0, t1 = old.index[0], old.index[-1]
    worker = subprocess.Popen([opensim_python, str(WORKER), str(tutorial.parent / "models" /
                               "arm26.osim"), str(controls), str(tmp_path / "initial.json"),
                               str(t0), str(t1), "0.01", str(tmp_path / "os.npz"),
                               *([] if ellipsoids else ["--without-ellipsoids"])],
                              cwd=WORKER.parent, stderr=subprocess.PIPE)
    result = simulate(model, controls, t_start=t0, t_end=t1, step=0.01, rtol=1e-8, atol=1e-10,
                      excitation_floor=floor,
                      initial=dict(q=[start["coordinates"][c] for c in COORDINATES],
                                   qdot=[start["speeds"][c] for c in COORDINATES],
                                   activation=[start["activation"][m] for m in arm26.muscle_names],
                                   fiber_length=[start["fiber_length"][m]
                                                 for m in arm26.muscle_names]))
    assert worker.wait(timeout=300) == 0, worker.stderr.read().decode()
    assert result.success, result.message
    theirs = np.load(tmp_path / "os.npz")
    names = list(theirs["names"])
    gaps = []
    for c, joint in zip(COORDINATES, ("r_shoulder", "r_elbow"), strict=True):
        opensim = theirs["states"][:, names.index(f"/jointset/{joint}/{c}/value")]
        ours = result.states[c].to_numpy()
        assert len(ours) == len(opensim)
        gap = np.degrees(np.abs(ours - opensim)).max()
        drift = [np.degrees(np.abs(v - np.interp(theirs["time"], old.index, old[c]))).max()
                 for v in (ours, opensim)]
        setting = ("" if ellipsoids else ", no ellipsoid wraps") + ("" if floor else
                                                                   ", OpenSim's activation")
        print(f"{variant} {c}{setting}: ours vs OpenSim 4.6 "
              f"{gap:.3f} deg; vs the old reference: ours {drift[0]:.2f}, OpenSim 4.6 "
              f"{drift[1]:.2f} deg")
        assert gap < tolerance
        assert np.ptp(np.degrees(opensim)) > 1.0      # it moves
        gaps.append(gap)
    setting = ("" if ellipsoids else ", ellipsoid wraps off") + ("" if floor else
                                                                ", OpenSim's activation")
    measured(f"arm26: forward simulation from the {variant} controls{setting}",
             f"{max(gaps):.2f}°", oracle="OpenSim 4.6's Manager on the same model, run live",
             tolerance=f"{tolerance:g}° (coordinates, whole run)")


@pytest.mark.parametrize("variant, tolerance", [
    ("Physiological", 0.5),            # measured 0.29 (shoulder), 0.48 deg (elbow)
    ("Nonphysiological", 0.5),         # 0.28, 0.46
    ("ModifiedPhysiological", 0.65),   # 0.38, 0.62: OpenSim's ellipsoid path forces, see below
])
def test_forward_with_opensim2_muscles_reproduces_the_reference_states(arm26, tutorial, variant,
                                                                       tolerance):
    """arm26 with OpenSim 2.x's Thelen muscles, from the reference's first state and driven by
    its controls, against the reference states over the whole run. What remains is geometry:
    with OpenSim 4.6's ``computeMomentArm`` in place of -dl/dq (where arm26's ellipsoid wraps
    act) the elbow gap falls to 0.05 deg (measured, README 'Where OpenSim is wrong'); and in the
    Physiological and Modified runs the reference's TRIlong fibre length jumps by 8 mm for
    10 ms, at postures where OpenSim 4.6 too puts TRIlong 8.5 mm longer than we do (its
    implausible TRIlongglen wrap, README)."""
    model = deprecated_thelen_muscles(arm26)
    folder = tutorial / "OutputReference" / "ForwardDynamics" / f"{variant}Results"
    old = read_storage(folder / "arm26_states.sto")
    start = _initial(old, arm26.muscle_names)
    result = simulate(model, folder / "arm26_controls.sto", t_start=old.index[0],
                      t_end=old.index[-1], step=0.01, rtol=1e-8, atol=1e-10,
                      initial=dict(q=[start["coordinates"][c] for c in COORDINATES],
                                   qdot=[start["speeds"][c] for c in COORDINATES],
                                   activation=list(start["activation"].values()),
                                   fiber_length=list(start["fiber_length"].values())))
    assert result.success, result.message
    times = result.states.index
    for c in COORDINATES:
        gap = np.degrees(np.abs(result.states[c] - np.interp(times, old.index, old[c]))).max()
        print(f"{variant} {c}: {gap:.3f} deg from the reference")
        assert gap < tolerance
    for m in arm26.muscle_names:
        reference = np.interp(times, old.index, old[f"{m}.activation"])
        assert np.abs(result.states[f"{m}.activation"] - reference).max() < 1e-3  # 4e-5-3.5e-4
