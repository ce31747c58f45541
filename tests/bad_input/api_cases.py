"""The Python half of the corpus: (case id, call(context), expectation). A call raises a brachium
error naming the culprit (``raises``), or returns a value its check compares with an oracle
(``returns``)."""

from __future__ import annotations

import numpy as np
import pandas as pd

import brachium
from brachium import emg as emg_processing
from brachium.errors import InputError, ModelError, SolverError
from brachium.io import read_storage, read_trc

from . import files as f
from .expect import raises
from .oracles import ID_DROPPED_RMS, clean_id

CASES: list[tuple[str, object, object]] = []


def case(name: str, call, expect) -> None:
    CASES.append((name, call, expect))


class Returns:
    """The call returns; ``check(value, context)`` holds."""

    def __init__(self, check):
        self.check = check


def arm26(c):
    return c.oracles.arm26


def motion(c) -> pd.DataFrame:
    return c.oracles.motion.copy()


def motion_in_radians(c) -> pd.DataFrame:
    table = np.radians(motion(c))
    table.attrs.update(in_degrees=False)
    return table


# -- postures ----------------------------------------------------------------------------------
Q = np.radians([[0.0, 90.0], [45.0, 30.0]])
POSTURE_ERRORS = {
    "string": ("elbow at 90", r"expected numbers, shape \(N, 2\)"),
    "dict": ({"r_elbow_flex": 1.0}, "expected numbers"),
    "wrong_width": (np.zeros((3, 3)), r"must have shape \(N, 2\)"),
    "3d": (np.zeros((2, 2, 2)), "must have shape"),
    "empty": (np.zeros((0, 2)), r"no postures \(0 frames\)"),
    "nan": (np.array([[0.0, np.nan]]), "frame 0, coordinate 'r_elbow_flex' is nan"),
    "inf": (np.array([[np.inf, 0.0]]), "'r_shoulder_elev' is inf"),
    "degrees": (np.array([[0.0, 90.0]]), r"'r_elbow_flex' = 90 rad \(5157°\) is outside its range"),
    "unknown_column": (pd.DataFrame({"elbow": [1.0]}), r"column\(s\) \['elbow'\] are not coordinates"),
    "text_column": (pd.DataFrame({"r_elbow_flex": ["a"]}), "not numbers"),
}
for name, (q, pattern) in POSTURE_ERRORS.items():
    for function in ("muscle_tendon_lengths", "moment_arms", "lengths_and_moment_arms"):
        case(f"{function}/{name}", lambda c, fn=function, q=q: getattr(brachium, fn)(arm26(c), q),
             raises(InputError, pattern))
    case(f"max_isometric_moment/{name}",
         lambda c, q=q: brachium.max_isometric_moment(arm26(c), q, "r_elbow_flex"),
         raises(InputError, pattern))


def _by_name(c):
    """A DataFrame with the columns in the other order gives the same as the array."""
    frame = pd.DataFrame({"r_elbow_flex": Q[:, 1], "r_shoulder_elev": Q[:, 0]})
    return brachium.moment_arms(arm26(c), frame) - brachium.moment_arms(arm26(c), Q)


case("moment_arms/dataframe_by_name", _by_name,
     Returns(lambda value, c: np.testing.assert_array_equal(value, 0.0)))
case("moment_arms/list_of_lists", lambda c: brachium.moment_arms(arm26(c), Q.tolist())
     - brachium.moment_arms(arm26(c), Q), Returns(lambda v, c: np.testing.assert_array_equal(v, 0.0)))
case("max_isometric_moment/activation_shape",
     lambda c: brachium.max_isometric_moment(arm26(c), Q, "r_elbow_flex", activations=[1.0, 0.5]),
     raises(InputError, "activations"))
case("max_isometric_moment/unknown_muscle",
     lambda c: brachium.max_isometric_moment(arm26(c), Q, "r_elbow_flex", activations={"BIC": 1}),
     raises(InputError, r"unknown muscle\(s\) \['BIC'\]"))
case("max_isometric_moment/unknown_coordinate",
     lambda c: brachium.max_isometric_moment(arm26(c), Q, "elbow"), raises(ModelError, "no coordinate 'elbow'"))

# -- motions -------------------------------------------------------------------------------------
MOTION_ERRORS = {
    "ndarray": (lambda c: motion(c).to_numpy(), "expected a pandas DataFrame indexed by time"),
    "dict": (lambda c: {"r_elbow_flex": [0.0]}, "got dict"),
    "none": (lambda c: None, "got NoneType"),
    "missing_path": (lambda c: c.out / "none.mot", "no such file"),
    "folder": (lambda c: c.out.parent, "is a folder"),
    "missing_column": (lambda c: motion(c).drop(columns="r_elbow_flex"), "not taken as 0"),
    "degrees_without_flag": (lambda c: _unlabelled(motion(c)), "cannot be radians"),
    "nan": (lambda c: _with_nan(motion(c), 9), "'r_shoulder_elev' is nan at t = 0.075 s"),
    "unsorted": (lambda c: motion(c).iloc[::-1], "times must increase"),
    "empty": (lambda c: motion(c).iloc[:0], "0 frame"),
    "text_index": (lambda c: motion(c).set_axis([f"t{k}" for k in range(121)]), "times must be numbers"),
    "outside": (lambda c: motion(c).assign(r_elbow_flex=motion(c)["r_elbow_flex"] + 50), r"frame 96 \(t = 0.8 s\), coordinate 'r_elbow_flex' = 2.2973 rad \(131.6°\) is outside"),
}


def _with_nan(table, frame):
    table.iloc[frame, 0] = np.nan
    return table


def _unlabelled(table):
    """The table without its in_degrees flag: degree values read as radians."""
    table.attrs.clear()
    return table


for name, (make, pattern) in MOTION_ERRORS.items():
    case(f"inverse_dynamics/{name}", lambda c, make=make: brachium.inverse_dynamics(arm26(c), make(c)),
         raises(InputError, pattern))
    case(f"static_optimization/{name}",
         lambda c, make=make: brachium.static_optimization(arm26(c), make(c)), raises(InputError, pattern))
LOWPASS = {"negative": (-1.0, "cut-off -1 Hz"), "zero": (0.0, "cut-off 0 Hz"),
           "nyquist": (60.0, "cut-off 60 Hz"), "above": (1000.0, "Nyquist frequency 60 Hz"),
           "text": ("six", "must be a number of hertz"), "nan": (float("nan"), "cut-off nan Hz")}
for name, (value, pattern) in LOWPASS.items():
    case(f"inverse_dynamics/lowpass_{name}",
         lambda c, v=value: brachium.inverse_dynamics(arm26(c), motion(c), lowpass_hz=v),
         raises(InputError, pattern))


def _dropped(c):
    keep = [k for k in range(121) if k % 5 != 4]
    ours = brachium.inverse_dynamics(arm26(c), motion(c).iloc[keep])
    return ours, clean_id(c).iloc[keep]


def _within_dropped_rms(value, c):
    ours, full = value
    rms = np.sqrt(((ours.to_numpy() - full.to_numpy()) ** 2).mean(axis=0))
    assert (rms < ID_DROPPED_RMS).all(), rms


case("inverse_dynamics/every_5th_frame_dropped", _dropped, Returns(_within_dropped_rms))
case("inverse_dynamics/radians_table", lambda c: brachium.inverse_dynamics(arm26(c), motion_in_radians(c))
     - clean_id(c), Returns(lambda v, c: np.testing.assert_allclose(v.to_numpy(), 0.0, atol=1e-9)))
case("inverse_dynamics/path", lambda c: brachium.inverse_dynamics(arm26(c), str(c.files["mot"]))
     - clean_id(c), Returns(lambda v, c: np.testing.assert_allclose(v.to_numpy(), 0.0, atol=1e-12)))
case("inverse_dynamics/outside_allowed",
     lambda c: brachium.inverse_dynamics(arm26(c), motion(c).assign(r_elbow_flex=motion(c)["r_elbow_flex"]
                                                                   + 30), check_range=False),
     Returns(lambda v, c: np.testing.assert_array_less(np.abs(v.to_numpy()), 100.0)))
case("static_optimization/stability_mode",
     lambda c: brachium.static_optimization(arm26(c), motion(c), stability_mode="firm"),
     raises(InputError, "stability_mode 'firm'"))
case("static_optimization/epsilon_text",
     lambda c: brachium.static_optimization(arm26(c), motion(c), emg=_emg(c), epsilon="tight"),
     raises(InputError, "epsilon must be a number >= 0 or 'auto'"))
case("static_optimization/emg_sd_alone",
     lambda c: brachium.static_optimization(arm26(c), motion(c), emg_sd=_emg(c)),
     raises(InputError, "emg_sd needs emg"))


def _emg(c, **changes) -> pd.DataFrame:
    t = np.arange(0.0, 1.005, 0.01)
    table = pd.DataFrame({"BIClong": f.smooth_emg(t)}, index=pd.Index(t, name="time"))
    for name, value in changes.items():
        table[name] = value
    return table


EMG_ERRORS = {
    "above_one": (lambda c: _emg(c, BIClong=1.2), "'BIClong' is 1.2 at t = 0 s", ),
    "below_zero": (lambda c: _emg(c, BIClong=-0.5), "below 0"),
    "unknown": (lambda c: _emg(c).rename(columns={"BIClong": "BIC"}), r"\['BIC'\] name no muscle"),
    "third": (lambda c: _emg(c).iloc[:34], "covers 0 to 0.33 s"),
    "later": (lambda c: _emg(c).set_axis(_emg(c).index + 10), "do not overlap"),
    "ndarray": (lambda c: _emg(c).to_numpy(), "expected a pandas DataFrame"),
    "string_values": (lambda c: _emg(c).astype(str), r"column\(s\) \['BIClong'\] are not numbers"),
}
for name, (make, pattern) in EMG_ERRORS.items():
    case(f"static_optimization/emg_{name}",
         lambda c, make=make: brachium.static_optimization(arm26(c), motion(c), emg=make(c)),
         raises(InputError, pattern))


def _on_frames(c, **changes) -> pd.DataFrame:
    """EMG on the tutorial motion's frames (as emg_driven_forces takes it)."""
    t = motion(c).index.to_numpy()
    table = pd.DataFrame({"BIClong": f.smooth_emg(t)}, index=pd.Index(t, name="time"))
    for name, value in changes.items():
        table[name] = value
    return table


DRIVEN_ERRORS = {
    "above_one": (lambda c: _on_frames(c, BIClong=1.2), "'BIClong' is 1.2 at t = 0 s"),
    "below_zero": (lambda c: _on_frames(c, BIClong=-0.5), "below 0"),
    "unknown": (lambda c: _on_frames(c).rename(columns={"BIClong": "BIC"}), r"\['BIC'\] name no muscle"),
    "nan": (lambda c: _on_frames(c, BIClong=np.nan), "fewer than two finite samples"),
    "third": (lambda c: _on_frames(c).iloc[:40], "must be given on the motion's frames"),
    "later": (lambda c: _on_frames(c).set_axis(_on_frames(c).index + 0.001), "motion's frames"),
    "ndarray": (lambda c: _on_frames(c).to_numpy(), "expected a pandas DataFrame"),
    "string_values": (lambda c: _on_frames(c).astype(str), r"column\(s\) \['BIClong'\] are not numbers"),
}
for name, (make, pattern) in DRIVEN_ERRORS.items():
    case(f"emg_driven_forces/{name}", lambda c, make=make: brachium.emg_driven_forces(
        arm26(c), motion(c), make(c)), raises(InputError, pattern))

# -- raw EMG processing ----------------------------------------------------------------------------
RAW_T = np.arange(0.0, 1.0, 1 / 1500)


def _raw(**changes):
    table = pd.DataFrame({"BIClong": np.sin(2 * np.pi * 80 * RAW_T) * (1 + RAW_T)},
                         index=pd.Index(RAW_T, name="time"))
    for name, value in changes.items():
        table[name] = value
    return table


def _with_gap():
    table = _raw()
    table.iloc[100:110, 0] = np.nan
    return table


RAW_ERRORS = {
    "gap": (lambda: emg_processing.process_emg(_with_gap()), r"channel 'BIClong' is nan at t = 0.0666667 s \(frame 100\) \(10 such samples\)"),
    "ndarray": (lambda: emg_processing.process_emg(_raw().to_numpy()), "expected a pandas DataFrame"),
    "pipeline": (lambda: emg_processing.process_emg(_raw(), pipeline="fast"), "pipeline 'fast'"),
    "mvc_missing": (lambda: emg_processing.process_emg(_raw(), mvc={"TRI": 1.0}), r"no MVC value for EMG channel"),
    "mvc_zero": (lambda: emg_processing.process_emg(_raw(), mvc={"BIClong": 0.0}), "zero in the MVC trials"),
    "no_mvc_trials": (lambda: emg_processing.mvc_values([]), "no MVC trials"),
    "times_outside": (lambda: emg_processing.process_emg(_raw(), times=[0.5, 2.0]), "covers 0 to 0.999"),
    "times_unsorted": (lambda: emg_processing.process_emg(_raw(), times=[0.5, 0.2]), "times must increase"),
    "trial_statistics_one": (lambda: emg_processing.trial_statistics([_raw()], [0.1]), "at least 2"),
}
for name, (call, pattern) in RAW_ERRORS.items():
    case(f"process_emg/{name}", lambda c, call=call: call(), raises(InputError, pattern))
case("process_emg/above_mvc_warns",
     lambda c: emg_processing.process_emg(_raw(), mvc={"BIClong": 0.1}).max().item(),
     Returns(lambda v, c: np.testing.assert_array_less(1.0, v)))

# -- forward simulation ---------------------------------------------------------------------------------
EXCITE = lambda t: np.full(6, 0.2)  # noqa: E731
FORWARD_ERRORS = {
    "five": (dict(excitations=lambda t: np.full(6, 5.0), t_end=0.1), "excitation of muscle 'TRIlong' is 5"),
    "nan": (dict(excitations=lambda t: np.full(6, np.nan), t_end=0.1), "is nan"),
    "count": (dict(excitations=lambda t: np.full(5, 0.2), t_end=0.1), "gave 5 values for 6"),
    "text": (dict(excitations=lambda t: "high", t_end=0.1), "did not give numbers"),
    "t_end_nan": (dict(excitations=EXCITE, t_end=float("nan")), "t_end must be a finite number"),
    "rtol": (dict(excitations=EXCITE, t_end=0.1, rtol=0.0), "rtol must be a positive number"),
    "initial_q_outside": (dict(excitations=EXCITE, t_end=0.1, initial={"q": [0.0, 4.0]}),
                          r"initial\['q'\].*'r_elbow_flex' = 4 rad"),
    "initial_nan": (dict(excitations=EXCITE, t_end=0.1, initial={"qdot": [0.0, np.nan]}), "must be finite"),
    "initial_activation": (dict(excitations=EXCITE, t_end=0.1, initial={"activation": [2.0] * 6}),
                           "activations lie in 0..1"),
    "initial_fibre": (dict(excitations=EXCITE, t_end=0.1, initial={"fiber_length": [-0.1] * 6}), "must be > 0"),
    "initial_key": (dict(excitations=EXCITE, t_end=0.1, initial={"angles": [0.0, 0.0]}), "unknown key"),
    "table_short": (dict(excitations="controls", t_end=1.5), "covers 0.03 to 0.99 s"),
    "table_before": (dict(excitations="controls", t_end=0.5, t_start=0.0), "covers 0.03 to 0.99 s"),
    "reserve_unknown": (dict(excitations=EXCITE, t_end=0.1, reserves={"m": ("elbow", 1.0)}),
                        "not a free coordinate"),
}


def _simulate(c, options):
    options = dict(options)
    if options.get("excitations") == "controls":
        options["excitations"] = read_storage(c.files["controls"])
    return brachium.simulate(arm26(c), options.pop("excitations"), **options)


for name, (options, pattern) in FORWARD_ERRORS.items():
    case(f"simulate/{name}", lambda c, o=options: _simulate(c, o), raises(InputError, pattern))
case("simulate/table_exact_span", lambda c: _simulate(c, dict(excitations="controls", t_start=0.03,
                                                             t_end=0.13)),
     Returns(lambda r, c: (r.success and len(r.states) == 11) or pytest_fail(r.message)))


def pytest_fail(message):
    raise AssertionError(message)


# -- inverse kinematics --------------------------------------------------------------------------------
def _markers(c):
    return read_trc(c.files["trc"])


IK_ERRORS = {
    "ndarray": (lambda c: _markers(c).to_numpy(), {}, "expected a pandas DataFrame"),
    "flat_columns": (lambda c: _markers(c).set_axis([f"m{k}" for k in range(9)], axis=1), {},
                     r"columns must be \(marker, axis\) pairs"),
    "inf": (lambda c: _markers(c).replace(_markers(c).iloc[3, 0], np.inf), {}, "is infinite at t = 0.025 s"),
    "all_missing": (lambda c: _markers(c) * np.nan, {}, "fewer than 3 marker coordinates"),
    "weight_negative": (_markers, {"r_acromion": -1.0}, "must be a finite number >= 0"),
    "weight_unknown": (_markers, {"acromion": 1.0}, r"unknown marker\(s\) \['acromion'\]"),
}
for name, (make, weights, pattern) in IK_ERRORS.items():
    case(f"inverse_kinematics/{name}", lambda c, make=make, w=weights: brachium.inverse_kinematics(
        arm26(c), make(c), weights=w), raises(InputError, pattern))

# -- model files and the disabled muscle ------------------------------------------------------------------
case("load_model/folder", lambda c: brachium.load_model(c.out.parent), raises(ModelError, "is a folder"))
case("load_model/bad_flag", lambda c: brachium.load_model(c.files["arm26_bad_flag"]),
     raises(brachium.OsimError, r"arm26_bad_flag.osim:\d+: <Thelen2003Muscle", "appliesForce"))


def _disabled_strength(c):
    """BIClong disabled: the flexors' moment is the full model's less BIClong's own."""
    q = np.radians(np.column_stack([np.zeros(14), np.arange(0, 140, 10)]))
    disabled = brachium.load_model(c.files["arm26_no_biclong"])
    full = brachium.max_isometric_moment(arm26(c), q, "r_elbow_flex")
    less = brachium.max_isometric_moment(disabled, q, "r_elbow_flex")
    j = full.muscle_names.index("BIClong")
    expected = full.group_moment["flexors"] - full.moment[:, j]
    return disabled, less.group_moment["flexors"] - expected


case("disabled_muscle/strength", _disabled_strength, Returns(lambda v, c: (
    v[0].disabled_forces == ("BIClong",) and "BIClong" not in v[0].muscle_names
    and np.testing.assert_allclose(v[1], 0.0, atol=1e-9) is None) or pytest_fail(str(v))))
case("disabled_muscle/lookup", lambda c: brachium.load_model(c.files["arm26_no_biclong"]).muscle("BIClong"),
     raises(ModelError, "disabled in the model"))
case("disabled_muscle/so", lambda c: brachium.static_optimization(
    brachium.load_model(c.files["arm26_no_biclong"]), motion(c)).forces.columns.tolist(),
    Returns(lambda v, c: "BIClong" not in v or pytest_fail(str(v))))
case("solver_error_type", lambda c: SolverError, Returns(lambda v, c: (
    issubclass(v, RuntimeError) and not issubclass(v, InputError)) or pytest_fail("SolverError")))
