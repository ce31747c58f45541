"""The corpus's input files by name: (builder, suffix), see ``files.py``."""

from __future__ import annotations

import shutil

import numpy as np

from . import files as f


def copy(relative: str):
    def build(ref, path):
        shutil.copy(ref / relative, path)
    return build


def _emg(values, start=0.0, end=1.0):
    return f.emg_builder(values, start, end)


def _with(column_values):
    """EMG builder: BIClong smooth, with a change applied by ``column_values(t, v)``."""
    def values(t):
        v = f.smooth_emg(t)
        return {"BIClong": column_values(t, v.copy())}
    return values


def _gap(length_s: float):
    def edit(t, v):
        v[(t > 0.3) & (t < 0.3 + length_s)] = np.nan
        return v
    return edit


MOT = ".mot"
BUILDERS = {
    # motions ------------------------------------------------------------------------------
    "mot": (copy(f.IK_MOT), MOT),
    "mot_crlf": (f.crlf_motion, MOT),
    "mot_no_elbow": (f.motion_variant(f.drop_column("r_elbow_flex")), MOT),
    "mot_no_shoulder": (f.motion_variant(f.drop_column("r_shoulder_elev")), MOT),
    "mot_extra_column": (f.motion_variant(f.extra_column("r_wrist_flex")), MOT),
    "mot_extra_marker": (f.motion_variant(f.extra_column("r_acromion_tx")), MOT),
    "mot_no_degrees": (f.motion_variant(f.header_without("inDegrees")), MOT),
    "mot_degrees_no": (f.motion_variant(lambda h, cols, r: (
        [x.replace("inDegrees=yes", "inDegrees=no") for x in h], cols, r)), MOT),
    "mot_old_format": (f.motion_variant(f.old_format), MOT),
    "mot_nan_elbow": (f.motion_variant(f.set_cell(40, "r_elbow_flex", "nan")), MOT),
    "mot_nan_shoulder": (f.motion_variant(f.set_cell(7, "r_shoulder_elev", "NaN")), MOT),
    "mot_inf": (f.motion_variant(f.set_cell(12, "r_elbow_flex", "inf")), MOT),
    "mot_text": (f.motion_variant(f.set_cell(30, "r_elbow_flex", "abc")), MOT),
    "mot_comma_decimal": (f.motion_variant(f.set_cell(30, "r_elbow_flex", "12,5")), MOT),
    "mot_short_row": (f.motion_variant(lambda h, cols, r: (h, cols, [x[:2] if k == 50 else x
                                                               for k, x in enumerate(r)])), MOT),
    "mot_long_row": (f.motion_variant(lambda h, cols, r: (h, cols, [x + ["1"] if k == 50 else x
                                                              for k, x in enumerate(r)])), MOT),
    "mot_nan_time": (f.motion_variant(f.set_cell(20, "time", "nan")), MOT),
    "mot_swapped": (f.motion_variant(f.swap_rows(60, 61)), MOT),
    "mot_repeated_time": (f.motion_variant(lambda h, cols, r: (
        h, cols, [r[k - 1][:1] + x[1:] if k == 70 else x for k, x in enumerate(r)])), MOT),
    "mot_reversed": (f.motion_variant(lambda h, cols, r: (h, cols, r[::-1])), MOT),
    "mot_every_5th_dropped": (f.motion_variant(f.keep_rows(lambda k, n: k % 5 != 4)), MOT),
    "mot_every_3rd_dropped": (f.motion_variant(f.keep_rows(lambda k, n: k % 3 != 2)), MOT),
    "mot_random_dropped": (f.motion_variant(f.keep_rows(
        lambda k, n: k in (0, n - 1) or np.random.default_rng(k).random() > 0.15)), MOT),
    "mot_gap_dropped": (f.motion_variant(f.keep_rows(lambda k, n: not 40 <= k < 46)), MOT),
    "mot_jitter": (f.motion_variant(f.jitter_times(1e-9)), MOT),
    "mot_first_half": (f.motion_variant(f.keep_rows(lambda k, n: k < n // 2)), MOT),
    "mot_5_frames": (f.motion_variant(f.keep_rows(lambda k, n: k < 5)), MOT),
    "mot_1_frame": (f.motion_variant(f.keep_rows(lambda k, n: k == 0)), MOT),
    "mot_no_rows": (f.motion_variant(f.keep_rows(lambda k, n: False)), MOT),
    "mot_reordered": (f.motion_variant(f.reorder_columns), MOT),
    "mot_time_last": (f.motion_variant(f.time_last), MOT),
    "mot_duplicate_label": (f.motion_variant(f.duplicate_label), MOT),
    "mot_no_time": (f.motion_variant(lambda h, cols, r: (h, ["frame"] + cols[1:], r)), MOT),
    "mot_no_endheader": (f.write_text("Coordinates\nversion=1\ntime\tr_elbow_flex\n0\t1\n"), MOT),
    "mot_only_header": (f.write_text("Coordinates\nversion=1\ninDegrees=yes\nendheader\n"), MOT),
    "mot_empty": (f.write_text(""), MOT),
    "mot_binary": (f.write_bytes(bytes(range(256)) * 8), MOT),
    "mot_folder": (f.make_folder, ""),
    "mot_elbow_plus_50": (f.motion_variant(f.scaled("r_elbow_flex", 50.0, range(100, 121))), MOT),
    "mot_elbow_minus_5": (f.motion_variant(f.scaled("r_elbow_flex", -5.0, range(0, 3))), MOT),
    "mot_shoulder_200": (f.motion_variant(f.scaled("r_shoulder_elev", 200.0, range(60, 61))), MOT),
    "mot_elbow_half_degree_below": (f.motion_variant(f.scaled("r_elbow_flex", -0.4, [0])), MOT),
    "mot_degrees_in_radians": (f.motion_variant(lambda h, cols, r: (
        [x.replace("inDegrees=yes", "inDegrees=no") for x in h], cols,
        [[x[0], x[1], repr(float(x[2]) + 100.0)] for x in r])), MOT),
    "mot_spaces": (f.spaced_motion, MOT),
    # EMG ----------------------------------------------------------------------------------
    "emg": (_emg(lambda t: {"BIClong": f.smooth_emg(t), "TRIlong": f.smooth_emg(t) / 2}), ".sto"),
    "emg_above_one": (_emg(_with(lambda t, v: np.where(t > 0.5, 1.4, v))), ".sto"),
    "emg_negative": (_emg(_with(lambda t, v: np.where(t > 0.2, -0.1, v))), ".sto"),
    "emg_third": (_emg(lambda t: {"BIClong": f.smooth_emg(t)}, 0.0, 0.33), ".sto"),
    "emg_later": (_emg(lambda t: {"BIClong": f.smooth_emg(t)}, 0.2, 1.0), ".sto"),
    "emg_elsewhere": (_emg(lambda t: {"BIClong": f.smooth_emg(t)}, 5.0, 6.0), ".sto"),
    "emg_unknown": (_emg(lambda t: {"BICEPS": f.smooth_emg(t)}), ".sto"),
    "emg_short_gap": (_emg(_with(_gap(0.05))), ".sto"),
    "emg_long_gap": (_emg(_with(_gap(0.3))), ".sto"),
    "emg_all_nan": (_emg(_with(lambda t, v: v * np.nan)), ".sto"),
    "emg_text": (f.write_text("emg\nversion=1\nendheader\ntime\tBIClong\n0\tlow\n1\thigh\n"), ".sto"),
    "emg_sd": (_emg(lambda t: {"BIClong": 0.02 + 0 * t, "TRIlong": 0.01 + 0 * t}), ".sto"),
    "emg_sd_negative": (_emg(lambda t: {"BIClong": -0.02 + 0 * t}), ".sto"),
    "emg_percent": (_emg(lambda t: {"BIClong": 100 * f.smooth_emg(t)}), ".sto"),
    # raw EMG --------------------------------------------------------------------------------
    "raw": (f.raw_emg(), ".sto"),
    "raw_two": (f.raw_emg(channels=("BIClong", "TRIlong")), ".sto"),
    "raw_gap": (f.raw_emg(gap=slice(300, 330)), ".sto"),
    "raw_slow": (f.raw_emg(rate=300.0), ".sto"),
    "raw_short": (f.raw_emg(rate=10.0), ".sto"),
    "raw_flat": (f.write_text("raw\nversion=1\nendheader\ntime\tBIClong\n"
                              + "".join(f"{k / 1500!r}\t0\n" for k in range(1500))), ".sto"),
    "raw_uneven": (f.write_text("raw\nversion=1\nendheader\ntime\tBIClong\n" + "".join(
        f"{(k + (0.5 if k > 700 else 0)) / 1500!r}\t{float(np.sin(k))!r}\n" for k in range(1500))), ".sto"),
    "mvc_trilong_only": (f.raw_emg(channels=("TRIlong",)), ".sto"),
    # controls -----------------------------------------------------------------------------
    "controls": (copy(f.CONTROLS), ".sto"),
    "controls_five": (f.controls_variant(lambda h, cols, r: (
        h, cols, [[x[0], "5.0", *x[2:]] if k > 100 else x for k, x in enumerate(r)])), ".sto"),
    "controls_negative": (f.controls_variant(lambda h, cols, r: (
        h, cols, [[x[0], x[1], "-0.2", *x[3:]] if k == 10 else x for k, x in enumerate(r)])), ".sto"),
    "controls_nan": (f.controls_variant(lambda h, cols, r: (
        h, cols, [[x[0], x[1], x[2], "nan", *x[4:]] if k == 200 else x for k, x in enumerate(r)])),
        ".sto"),
    "controls_no_bra": (f.controls_variant(lambda h, cols, r: (
        h, [c for c in cols if c != "BRA"], [x[:6] + x[7:] for x in r])), ".sto"),
    "controls_empty": (f.controls_variant(lambda h, cols, r: (h, cols, [])), ".sto"),
    "controls_one_row": (f.controls_variant(lambda h, cols, r: (h, cols, r[:1])), ".sto"),
    # models -------------------------------------------------------------------------------
    "arm26": (copy(f.ARM26), ".osim"),
    "arm26_no_biclong": (f.model_variant(f.disable_muscle("BIClong")), ".osim"),
    "arm26_no_muscles": (f.model_variant(f.without_muscles), ".osim"),
    "arm26_default_outside": (f.model_variant(f.default_outside_range), ".osim"),
    "arm26_broken_xml": (f.model_variant(lambda t: t[:len(t) // 2]), ".osim"),
    "arm26_bad_flag": (f.model_variant(lambda t: t.replace("<appliesForce>true",
                                                           "<appliesForce>maybe", 1)), ".osim"),
    "arm26_bad_number": (f.model_variant(lambda t: t.replace(
        "<max_isometric_force>798.51999999999998", "<max_isometric_force>lots", 1)), ".osim"),
    "not_osim": (f.write_text("this is not a model\n"), ".osim"),
    "osim_binary": (f.write_bytes(bytes(range(256)) * 4), ".osim"),
    "model_folder": (f.make_folder, ""),
    # markers ------------------------------------------------------------------------------
    "trc": (copy(f.TRC), ".trc"),
    "trc_renamed": (f.trc_variant(f.rename_markers), ".trc"),
    "trc_blank_frame": (f.trc_variant(f.blank_frame), ".trc"),
    "trc_not": (f.write_text("frame,time,x\n1,0,0\n"), ".trc"),
    "trc_bad_units": (f.trc_variant(lambda lines: [*lines[:2], lines[2].replace("\tmm\t", "\tfurlong\t"),
                                                   *lines[3:]]), ".trc"),
    "trc_text": (f.trc_variant(lambda lines: [*lines[:8], lines[8].replace("\t", "\tx", 3), *lines[9:]]),
                 ".trc"),
    "trc_binary": (f.write_bytes(bytes(range(256)) * 4), ".trc"),
    # postures and torque data -------------------------------------------------------------
    "postures": (f.write_text("r_shoulder_elev,r_elbow_flex\n0,0\n0,90\n45,30\n"), ".csv"),
    "postures_reordered": (f.write_text("r_elbow_flex,r_shoulder_elev\n0,0\n90,0\n30,45\n"), ".csv"),
    "postures_unknown": (f.write_text("r_shoulder_elev,elbow\n0,0\n"), ".csv"),
    "postures_text": (f.write_text("r_shoulder_elev,r_elbow_flex\n0,ninety\n"), ".csv"),
    "postures_empty": (f.write_text(""), ".csv"),
    "postures_header_only": (f.write_text("r_shoulder_elev,r_elbow_flex\n"), ".csv"),
    "postures_outside": (f.write_text("r_shoulder_elev,r_elbow_flex\n0,170\n"), ".csv"),
    "postures_binary": (f.write_bytes(bytes(range(256)) * 4), ".csv"),
    "torques": (f.torque_csv(["protocol,angle_deg,torque_Nm", "r_elbow_flex+,30,40",
                              "r_elbow_flex+,60,45", "r_elbow_flex+,90,42"]), ".csv"),
    "torques_no_torque": (f.torque_csv(["protocol,angle_deg", "r_elbow_flex+,30"]), ".csv"),
    "torques_text": (f.torque_csv(["protocol,angle_deg,torque_Nm", "r_elbow_flex+,30,strong"]),
                     ".csv"),
    "torques_unknown_protocol": (f.torque_csv(["protocol,angle_deg,torque_Nm", "wrist+,30,4"]),
                                 ".csv"),
    "torques_bad_fixed": (f.torque_csv(["protocol,angle_deg,torque_Nm",
                                        "r_elbow_flex+@r_shoulder_elev=up,30,4"]), ".csv"),
    "torques_outside": (f.torque_csv(["protocol,angle_deg,torque_Nm", "r_elbow_flex+,170,4"]),
                        ".csv"),
    "torques_empty": (f.torque_csv(["protocol,angle_deg,torque_Nm"]), ".csv"),
    # glenoid ------------------------------------------------------------------------------
    "glenoid_bad_json": (f.write_text("{not json"), ".json"),
    "glenoid_wrong_fields": (f.glenoid_json({"size": 3}), ".json"),
    # an existing file, for outputs that must be folders ---------------------------------------
    "a_file": (f.write_text("I am a file\n"), ".txt"),
}
