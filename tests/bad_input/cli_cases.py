"""The command-line half of the corpus: (case id, argument list, expectation).

``{name}`` in an argument is an input file from ``builders.BUILDERS``, ``{out}`` this case's
own (not yet existing) output folder, ``{ref}`` the reference folder.
"""

from __future__ import annotations

from .expect import fails, works
from .oracles import (
    ID_DROPPED_RMS,
    at_most_warnings,
    clean_id,
    files_written,
    id_matches,
    mode_follows_umask,
    nothing_written,
    opensim_filtered,
    opensim_unfiltered,
    output_has,
)

INPUT, PARTIAL, FILES = 2, 1, 4
ID = ["id", "{arm26}"]
ID_OUT = ["--output", "{out}/id.sto"]
SO_OUT = ["--output", "{out}/so"]

CASES: list[tuple[str, list[str], object]] = []


def case(name: str, args: list[str], expect) -> None:
    CASES.append((name, args, expect))


# -- motions: the same mutation through id and so ---------------------------------------------
MOTION_ERRORS = {
    "mot_no_elbow": (r"no column for coordinate\(s\) \['r_elbow_flex'\]", "not taken as 0"),
    "mot_no_shoulder": (r"\['r_shoulder_elev'\]", "not taken as 0"),
    "mot_extra_column": (r"column\(s\) \['r_wrist_flex'\] are not coordinates",),
    "mot_extra_marker": (r"\['r_acromion_tx'\]",),
    "mot_no_degrees": ("r_elbow_flex", "cannot be radians", "inDegrees=yes"),
    "mot_degrees_no": ("cannot be radians", "inDegrees=yes"),
    "mot_degrees_in_radians": ("r_elbow_flex", "cannot be radians"),
    "mot_nan_elbow": ("'r_elbow_flex' is nan", r"line 52\)", "finite"),
    "mot_nan_shoulder": ("'r_shoulder_elev' is nan", r"line 19\)"),
    "mot_inf": ("'r_elbow_flex' is inf", r"line 24\)"),
    "mot_text": ("line 42", "not a number", "abc"),
    "mot_comma_decimal": ("line 42", "not a number", "12,5"),
    "mot_short_row": ("line 62", "2 values for 3 columns"),
    "mot_long_row": ("line 62", "4 values for 3 columns"),
    "mot_nan_time": ("frame 20", "finite"),
    "mot_swapped": ("frame 61", "does not come after frame 60", "times must increase"),
    "mot_repeated_time": ("frame 70", "times must increase"),
    "mot_reversed": ("frame 1", "times must increase"),
    "mot_5_frames": ("5 frame", "at least 6"),
    "mot_1_frame": ("1 frame", "at least 6"),
    "mot_no_rows": ("0 frame",),
    "mot_duplicate_label": ("line 11", r"label\(s\) \['r_shoulder_elev'\] used twice",),
    "mot_no_time": ("no 'time' column",),
    "mot_no_endheader": ("no 'endheader' line",),
    "mot_only_header": ("no column labels after 'endheader'",),
    "mot_empty": ("no 'endheader' line",),
    "mot_binary": ("not a text file",),
    "mot_folder": ("is a folder",),
    "mot_elbow_plus_50": ("frame 100", "'r_elbow_flex'", "outside its range 0 .. 130°",
                          "allow-outside-range"),
    "mot_elbow_minus_5": ("frame 0", "'r_elbow_flex'", r"\(-5.054°\)", "outside its range"),
    "mot_shoulder_200": ("frame 60", "'r_shoulder_elev'", "outside its range -90 .. 180°"),
}
for variant, patterns in MOTION_ERRORS.items():
    case(f"id/{variant}", [*ID, f"{{{variant}}}", *ID_OUT], fails(INPUT, *patterns))
    case(f"so/{variant}", ["so", "{arm26}", f"{{{variant}}}", *SO_OUT], fails(INPUT, *patterns))
    case(f"so-eals/{variant}", ["so", "{arm26}", f"{{{variant}}}", "--emg", "{emg}", *SO_OUT],
         fails(INPUT, *patterns))

case("id/missing_file", [*ID, "{out}/nowhere.mot", *ID_OUT], fails(INPUT, "nowhere.mot", "no such file"))
case("so/missing_file", ["so", "{arm26}", "{out}/nowhere.mot", *SO_OUT],
     fails(INPUT, "nowhere.mot", "no such file"))

# right answers on awkward but valid motions
DROPPED = {"mot_every_5th_dropped": lambda n: [k for k in range(n) if k % 5 != 4],
           "mot_every_3rd_dropped": lambda n: [k for k in range(n) if k % 3 != 2],
           "mot_gap_dropped": lambda n: [k for k in range(n) if not 40 <= k < 46]}
for variant, rows in DROPPED.items():
    case(f"id/{variant}", [*ID, f"{{{variant}}}", *ID_OUT],
         works(id_matches(clean_id, ID_DROPPED_RMS, rows=rows), warns=("resampled onto a uniform",)))
case("id/mot_random_dropped", [*ID, "{mot_random_dropped}", *ID_OUT],
     works(id_matches(clean_id, ID_DROPPED_RMS), warns=("frames missing",)))
for variant in ("mot_crlf", "mot_reordered", "mot_time_last", "mot_old_format", "mot_spaces"):
    case(f"id/{variant}", [*ID, f"{{{variant}}}", *ID_OUT], works(id_matches(clean_id, 1e-6)))
case("id/mot_jitter", [*ID, "{mot_jitter}", *ID_OUT],          # times moved by up to 1e-9 s
     works(id_matches(clean_id, 1e-4)))                        # measured 9e-6 N·m
case("id/mot_elbow_half_degree_below", [*ID, "{mot_elbow_half_degree_below}", *ID_OUT],
     works(id_matches(clean_id, 0.5)))
case("id/allow_outside_range", [*ID, "{mot_elbow_plus_50}", *ID_OUT, "--allow-outside-range"],
     works(files_written("id.sto")))
case("id/first_half", [*ID, "{mot_first_half}", *ID_OUT], works(files_written("id.sto")))
case("id/opensim_filtered", [*ID, "{mot}", *ID_OUT], works(id_matches(opensim_filtered, 1e-3)))
case("id/lowpass_none", [*ID, "{mot}", *ID_OUT, "--lowpass", "none"],
     works(id_matches(opensim_unfiltered, 1e-6)))
case("id/lowpass_None", [*ID, "{mot}", *ID_OUT, "--lowpass", "None"],
     works(id_matches(opensim_unfiltered, 1e-6)))
case("id/umask", [*ID, "{mot}", *ID_OUT], works(mode_follows_umask("id.sto")))
case("id/smoothing_spline", [*ID, "{mot}", *ID_OUT, "--smoothing", "spline"],
     works(id_matches(opensim_filtered, 0.2)))

# filter settings
LOWPASS = {"0": "cut-off 0 Hz must be between 0 and the Nyquist frequency 60 Hz",
           "-1": "cut-off -1 Hz", "-6": "cut-off -6 Hz", "60": "cut-off 60 Hz",
           "100": "cut-off 100 Hz", "1e9": "cut-off 1e\\+09 Hz", "inf": "cut-off inf Hz",
           "nan": "cut-off nan Hz", "abc": "--lowpass 'abc': expected a cut-off in Hz or 'none'",
           "": "--lowpass '': expected"}
for value, pattern in LOWPASS.items():
    case(f"id/lowpass={value}", [*ID, "{mot}", *ID_OUT, "--lowpass", value], fails(INPUT, pattern))
    case(f"so/lowpass={value}", ["so", "{arm26}", "{mot}", *SO_OUT, "--lowpass", value],
         fails(INPUT, pattern))
case("id/lowpass_dropped_nyquist", [*ID, "{mot_every_5th_dropped}", *ID_OUT, "--lowpass", "70"],
     fails(INPUT, "Nyquist frequency 60 Hz"))
case("id/smoothing_unknown", [*ID, "{mot}", *ID_OUT, "--smoothing", "kalman"],
     fails(INPUT, "smoothing 'kalman'"))

# -- models ---------------------------------------------------------------------------------
MODEL_ERRORS = {
    "model_folder": ("is a folder, not an .osim file",),
    "not_osim": ("not_osim.osim",),
    "osim_binary": ("osim_binary.osim",),
    "arm26_broken_xml": ("arm26_broken_xml.osim",),
    "arm26_bad_flag": ("appliesForce", "must be true or false", "maybe"),
    "arm26_bad_number": ("max_isometric_force", "lots"),
}
for variant, patterns in MODEL_ERRORS.items():
    for command, rest in (("info", []), ("id", ["{mot}", *ID_OUT]),
                          ("moment-arms", ["--coordinate", "r_elbow_flex", "-o", "{out}/ma.csv"]),
                          ("so", ["{mot}", *SO_OUT])):
        case(f"{command}/{variant}", [command, f"{{{variant}}}", *rest], fails(INPUT, *patterns))
case("info/unknown_builtin", ["info", "elbow2000"], fails(INPUT, "neither an .osim file nor a built-in"))
case("info/missing", ["info", "{out}/no.osim"], fails(INPUT, "no such model file"))
for command, rest in (("moment-arms", ["--coordinate", "r_elbow_flex", "-o", "{out}/ma.csv"]),
                      ("strength", ["--coordinate", "r_elbow_flex", "-o", "{out}/s.csv"]),
                      ("so", ["{mot}", *SO_OUT])):
    case(f"{command}/no_muscles", [command, "{arm26_no_muscles}", *rest],
         fails(INPUT, "has no muscles"))
case("info/disabled_muscle", ["info", "{arm26_no_biclong}"],
     works(output_has("5 muscles", "disabled (appliesForce=false): BIClong")))
case("so-eals/disabled_muscle_emg", ["so", "{arm26_no_biclong}", "{mot}", "--emg", "{emg}", *SO_OUT],
     fails(INPUT, "BIClong", "disables", "appliesForce=false"))
case("forward/default_outside_range", ["forward", "{arm26_default_outside}", "{controls}",
                                       "--t-end", "0.2", *SO_OUT],
     fails(INPUT, "default_value", "r_elbow_flex", r"171.9°", "outside its range"))

# -- EMG-assisted load sharing ------------------------------------------------------------------
EALS = ["so", "{arm26}", "{mot}", *SO_OUT, "--emg"]
EMG_ERRORS = {
    "emg_above_one": ("'BIClong' is 1.4", r"t = 0.51 s", "above 1", "MVC"),
    "emg_negative": ("'BIClong' is -0.1", "below 0"),
    "emg_percent": ("'BIClong' is 20", "above 1"),
    "emg_third": ("covers 0 to 0.33 s", "the motion 0 to 1 s", "not extrapolated"),
    "emg_later": ("covers 0.2 to 1 s",),
    "emg_elsewhere": ("do not overlap", "same clock"),
    "emg_unknown": (r"channel\(s\) \['BICEPS'\] name no muscle",),
    "emg_all_nan": ("fewer than two finite samples",),
    "emg_text": ("not a number",),
    "mot_folder": ("is a folder",),
}
for variant, patterns in EMG_ERRORS.items():
    case(f"so-eals/emg={variant}", [*EALS, f"{{{variant}}}"], fails(INPUT, *patterns))
case("so-eals/emg_missing", [*EALS, "{out}/no_emg.sto"], fails(INPUT, "--emg", "no such file"))
case("so-eals/emg_sd_negative", [*EALS, "{emg}", "--emg-sd", "{emg_sd_negative}"],
     fails(INPUT, "emg_sd_negative.sto", "channel 'BIClong' is -0.02", "below 0"))
case("so-eals/emg_sd_without_emg", ["so", "{arm26}", "{mot}", *SO_OUT, "--emg-sd", "{emg_sd}"],
     fails(INPUT, "emg_sd needs emg"))
case("so-eals/short_gap", [*EALS, "{emg_short_gap}"], works(files_written("so/forces.sto")))
case("so-eals/long_gap", [*EALS, "{emg_long_gap}"],        # 35 frames released: 4 lines
     works(files_written("so/forces.sto"), at_most_warnings(4),
           warns=("EMG of BIClong missing for longer than 0.1 s", r"32 more like")))
for value, pattern in {"-0.1": "epsilon must be a number >= 0", "abc": "--epsilon 'abc'",
                       "inf": "epsilon must be a number >= 0", "nan": "epsilon must be"}.items():
    case(f"so-eals/epsilon={value}", [*EALS, "{emg}", "--epsilon", value], fails(INPUT, pattern))

# -- static optimization options -------------------------------------------------------------
SO = ["so", "{arm26}", "{mot}", *SO_OUT]
SO_OPTIONS = {
    ("--cost", "energy"): "cost 'energy'",
    ("--strength", "huge"): "strength 'huge'",
    ("--floor", "1.5"): "activation floor must lie in 0..1",
    ("--floor", "-0.1"): "activation floor",
    ("--reserves", "-1"): "must be positive",
    ("--reserves", "0"): "must be positive",
    ("--reserves", "inf"): "must be positive",
    ("--joint", "r_wrist"): r"--joint \['r_wrist'\]: model 'arm26' has joints",
    ("--glenoid", "{glenoid_bad_json}"): "not a Glenoid description",
    ("--glenoid", "{glenoid_wrong_fields}"): "not a Glenoid description",
    ("--glenoid", "{out}/none.json"): "no such file",
}
for (option, value), pattern in SO_OPTIONS.items():
    case(f"so/{option}={value}", [*SO, option, value], fails(INPUT, pattern))
case("so/joint_checked_before_work", [*SO, "--joint", "r_wrist"], works(nothing_written, code=INPUT))
case("so/output_is_a_file", ["so", "{arm26}", "{mot}", "--output", "{a_file}"],
     fails(INPUT, "a_file.txt: is a file; give a folder"))
case("so/output_under_a_file", ["so", "{arm26}", "{mot}", "--output", "{a_file}/so"],
     fails(INPUT, "is a file, not a folder"))
case("so/old_out_spelling", ["so", "{arm26}", "{mot}", "--out", "{out}/so"],
     works(files_written("so/forces.sto", "so/summary.json")))
case("so/out_equals", ["so", "{arm26}", "{mot}", "--out={out}/so"], works(files_written("so/forces.csv")))
case("so/short_o", ["so", "{arm26}", "{mot}", "-o", "{out}/so"], works(files_written("so/residuals.sto")))
case("so/reserves_ok", [*SO, "--reserves", "1"], works(files_written("so/forces.sto")))

# -- forward simulation --------------------------------------------------------------------------
FORWARD = ["forward", "{arm26}"]
FWD_OUT = ["--output", "{out}/fwd"]
FORWARD_ERRORS = {
    ("controls_five", "0.5"): ("excitation of muscle 'TRIlong' is 5", "0..1"),
    ("controls_negative", "0.5"): ("'TRIlat' is -0.2", "0..1"),
    ("controls_nan", "0.5"): ("'TRImed' is nan",),
    ("controls_no_bra", "0.5"): (r"no column for muscle\(s\) or reserve\(s\) \['BRA'\]",),
    ("controls", "2.0"): ("covers 0.03 to 0.99 s", "the simulation 0.03 to 2 s", "--t-end"),
    ("controls_one_row", "0.5"): ("covers 0.03 to 0.03 s",),
    ("controls_empty", "0.5"): ("no rows of controls",),
    ("mot_binary", "0.5"): ("not a text file",),
    ("mot_folder", "0.5"): ("is a folder",),
}
for (variant, t_end), patterns in FORWARD_ERRORS.items():
    case(f"forward/{variant}/t_end={t_end}", [*FORWARD, f"{{{variant}}}", "--t-end", t_end, *FWD_OUT],
         fails(INPUT, *patterns))
FORWARD_OPTIONS = {
    ("--step", "0"): "step must be > 0 s",
    ("--step", "-0.01"): "step must be > 0 s",
    ("--step", "5"): "step 5 s is longer than the simulation",
    ("--step", "nan"): "step must be a finite number",
    ("--step", "1e-9"): "makes 170,000,001 output times",
    ("--method", "euler"): "method 'euler'",
    ("--t-start", "0.0"): "covers 0.03 to 0.99 s",
    ("--t-start", "0.5"): r"t_end \(0.2 s\) must be after t_start \(0.5 s\)",
}
for (option, value), pattern in FORWARD_OPTIONS.items():
    case(f"forward/{option}={value}", [*FORWARD, "{controls}", "--t-end", "0.2", *FWD_OUT, option, value],
         fails(INPUT, pattern))
case("forward/t_end_before_start", [*FORWARD, "{controls}", "--t-end", "0.01", *FWD_OUT],
     fails(INPUT, "t_end", "must be after t_start"))
case("forward/output_is_a_file", [*FORWARD, "{controls}", "--t-end", "0.2", "-o", "{a_file}"],
     fails(INPUT, "is a file; give a folder"))
case("forward/runs", [*FORWARD, "{controls}", "--t-end", "0.1", *FWD_OUT],
     works(files_written("fwd/states.sto", "fwd/muscles.sto", "fwd/summary.json"),
           mode_follows_umask("fwd/states.sto")))

# -- moment arms and strength sweeps -----------------------------------------------------------------
for command, out in (("moment-arms", "{out}/ma.csv"), ("strength", "{out}/s.csv")):
    base = [command, "{arm26}", "--coordinate", "r_elbow_flex", "-o", out]
    SWEEPS = {
        ("--step", "0"): "--step 0: the sweep's step must be > 0 degrees",
        ("--step", "-5"): "--step -5",
        ("--step", "nan"): "--step nan",
        ("--step", "1e-9"): "--step 1e-09 makes 90,000,000,001 postures; at most 1,000,000",
        ("--from", "90", "--to", "0"): "--from 90 is after --to 0",
        ("--to", "200"): r"frame 27, coordinate 'r_elbow_flex' = 2.35619 rad \(135°\) is outside its range 0 .. 130°",
        ("--from", "-30"): r"\(-30°\) is outside its range",
        ("--set", "x"): "--set 'x': expected NAME=VALUE",
        ("--set", "r_shoulder_elev"): "--set 'r_shoulder_elev': expected NAME=VALUE",
        ("--set", "r_shoulder_elev=abc"): "expected NAME=VALUE",
        ("--set", "=45"): "expected NAME=VALUE",
        ("--set", "elbow=45"): "has no coordinate 'elbow'",
        ("--set", "r_shoulder_elev=250"): r"'r_shoulder_elev' = .* \(250°\) is outside",
        ("--coordinate", "elbow"): "has no coordinate 'elbow'",
        ("--postures", "{postures_unknown}"): r"unknown coordinate column\(s\) \['elbow'\]",
        ("--postures", "{postures_text}"): "row 2, column 'r_elbow_flex' is not a number",
        ("--postures", "{postures_empty}"): "cannot read postures",
        ("--postures", "{postures_header_only}"): "no postures",
        ("--postures", "{postures_outside}"): r"\(170°\) is outside its range",
        ("--postures", "{postures_binary}"): "cannot read postures",
        ("--postures", "{out}/none.csv"): "no such file",
        ("--postures", "{mot_folder}"): "is a folder",
        ("--output", "{mot_folder}"): "is a folder; give a file name",
        ("--output", "{a_file}/x.csv"): "is a file, not a folder",
        ("--plot", "{mot_folder}"): "--plot .*is a folder",
    }
    for options, pattern in SWEEPS.items():
        case(f"{command}/{'='.join(options)}", [*base, *options], fails(INPUT, pattern))
    case(f"{command}/no_coordinate", [command, "{arm26}", "-o", out], fails(INPUT, "give --coordinate"))
    case(f"{command}/single_posture", [*base, "--from", "45", "--to", "45"],
         works(files_written(out.split("/")[-1])))
    case(f"{command}/postures_reordered", [command, "{arm26}", "--postures", "{postures_reordered}",
                                          "--coordinate", "r_elbow_flex", "-o", out],
         works(files_written(out.split("/")[-1])))
for value in ("2", "-0.5", "nan"):
    case(f"strength/activation={value}", ["strength", "{arm26}", "--coordinate", "r_elbow_flex",
                                          "--activation", value, "-o", "{out}/s.csv"],
         fails(INPUT, "activations must be finite and within"))
case("strength/unknown_protocol", ["strength", "{arm26}", "--protocol", "curl", "-o", "{out}/s.csv"],
     fails(INPUT, "curl"))

# -- inverse kinematics -----------------------------------------------------------------------------
IK = ["ik", "{arm26}"]
IK_OUT = ["--output", "{out}/ik.mot"]
IK_ERRORS = {
    "trc_renamed": ("no marker of model 'arm26'",),
    "trc_not": ("not a .trc file",),
    "trc_bad_units": ("unknown Units 'furlong'",),
    "trc_text": ("line 9",),
    "trc_binary": ("not a text file",),
    "mot_folder": ("is a folder",),
}
for variant, patterns in IK_ERRORS.items():
    case(f"ik/{variant}", [*IK, f"{{{variant}}}", *IK_OUT], fails(INPUT, *patterns))
case("ik/missing", [*IK, "{out}/none.trc", *IK_OUT], fails(INPUT, "none.trc", "no such file"))
case("ik/blank_frame", [*IK, "{trc_blank_frame}", *IK_OUT], fails(INPUT, "frame 14", "fewer than 3"))
for weight, pattern in {"x": "--weight 'x': expected NAME=VALUE", "r_acromion=heavy": "expected NAME=VALUE",
                        "r_shoulder=2": r"unknown marker\(s\) \['r_shoulder'\]",
                        "r_acromion=-1": "weight of marker 'r_acromion' must be a finite number >= 0",
                        "r_acromion=inf": "must be a finite number"}.items():
    case(f"ik/weight={weight}", [*IK, "{trc}", *IK_OUT, "--weight", weight], fails(INPUT, pattern))
case("ik/output_folder", [*IK, "{trc}", "--output", "{mot_folder}"], fails(INPUT, "is a folder; give a file"))
case("ik/runs", [*IK, "{trc}", *IK_OUT], works(files_written("ik.mot", "ik_errors.csv")))

# -- EMG processing -------------------------------------------------------------------------------------
EMG = ["emg", "process"]
EMG_OUT = ["--output", "{out}/emg.sto"]
RAW_ERRORS = {
    ("{raw_gap}",): ("channel 'BIClong' is nan", r"t = 0.2 s", "30 such samples", "cannot be filtered across a gap"),
    ("{raw_uneven}",): ("sample 701", "uniformly spaced"),
    ("{raw_short}",): ("11 EMG samples", "at least 16"),
    ("{raw_flat}",): (r"\['BIClong'\]", "normalising value", "flat channel"),
    ("{raw_slow}", "--pipeline", "seed000"): ("lowpass cut-off 200 Hz", "Nyquist frequency 150 Hz"),
    ("{raw}", "--pipeline", "seed002"): ("pipeline 'seed002'",),
    ("{raw}", "--channels", "BIClong,TRIlong"): (r"no channel\(s\) \['TRIlong'\]",),
    ("{raw_two}", "--mvc", "{mvc_trilong_only}"): ("mvc_trilong_only.sto", r"no channel\(s\) \['BIClong'\]"),
    ("{raw}", "--mvc", "{out}/none.sto"): ("MVC trial", "no such file"),
    ("{raw}", "--delay", "-0.05"): ("electromechanical delay must be",),
    ("{raw}", "--delay", "nan"): ("electromechanical delay must be",),
    ("{raw}", "--motion", "{mot}", "--delay", "0.2"): ("covers 0.2 to 1.20933 s", "the frames 0 to 1 s"),
    ("{out}/none.sto",): ("raw EMG", "no such file"),
    ("{mot_binary}",): ("not a text file",),
    ("{raw}", "--motion", "{mot_folder}"): ("--motion", "is a folder"),
}
for args, patterns in RAW_ERRORS.items():
    case("emg/" + "+".join(a.strip("{}") for a in args), [*EMG, *args, *EMG_OUT], fails(INPUT, *patterns))
case("emg/runs", [*EMG, "{raw}", "--motion", "{mot}", *EMG_OUT], works(files_written("emg.sto")))
case("emg/above_mvc", [*EMG, "{raw_two}", "--mvc", "{raw}", "--channels", "BIClong", *EMG_OUT],
     works(files_written("emg.sto")))

# -- calibration, ballistic, report, demo ---------------------------------------------------------------
CAL = ["calibrate", "{arm26}"]
CAL_ERRORS = {
    ("{torques_no_torque}",): (r"missing column\(s\) \['torque_Nm'\]",),
    ("{torques_text}",): ("row 2, column 'torque_Nm'", "'strong' is not a number"),
    ("{torques_unknown_protocol}",): ("row 2, column 'protocol'", "wrist\\+"),
    ("{torques_bad_fixed}",): ("r_shoulder_elev=up", "must be coordinate=degrees"),
    ("{torques_outside}",): ("row 2, column 'angle_deg'", "170 deg is outside"),
    ("{torques_empty}",): ("no rows of torque data",),
    ("{out}/none.csv",): ("torque data", "no such file"),
    ("{postures_binary}",): ("cannot read torque data",),
}
for args, patterns in CAL_ERRORS.items():
    case("calibrate/" + args[0].strip("{}").split("/")[-1], [*CAL, *args, "--muscles", "BIClong",
                                                              "-o", "{out}/cal"], fails(INPUT, *patterns))
for options, pattern in {("--muscles", "BICEPS"): r"unknown \['BICEPS'\]",
                         ("--muscles", ""): "muscles to fit",
                         ("--muscles", "BIClong", "--force", "tied"): "force must be 'proportional' or 'free'",
                         ("--muscles", "BIClong", "--bounds", "1.5"): "bounds must lie between 0 and 1",
                         ("--muscles", "BIClong", "--bounds", "0"): "bounds must lie between 0 and 1",
                         ("--muscles", "BIClong", "-o", "{a_file}"): "is a file; give a folder"}.items():
    case(f"calibrate/{'='.join(options)}", [*CAL, "{torques}", "-o", "{out}/cal", *options], fails(INPUT, pattern))

BALLISTIC = ["ballistic", "ejc", "--nodes", "5", "--output", "{out}/b"]
for options, pattern in {("--start", "elbow_flexion"): "--start 'elbow_flexion': expected NAME=VALUE",
                         ("--start", "elbow_flexion=ten"): "expected NAME=VALUE",
                         ("--end", "elbow=80"): "'elbow' is not a free coordinate of model 'ejc'",
                         ("--end", "elbow_flexion=170"): r"elbow_flexion = 2.96706 rad \(170°\) is outside its range",
                         ("--start", "pro_sup=-120"): r"\(-120°\) is outside its range",
                         ("--tendons", "springy"): "--tendons 'springy'",
                         ("--nodes", "1"): "--nodes 1: between 2 and 2000",
                         ("--nodes", "100000"): "--nodes 100000: between 2 and 2000"}.items():
    case(f"ballistic/{'='.join(options)}", [*BALLISTIC, *options], fails(INPUT, pattern))
case("ballistic/output_is_a_file", ["ballistic", "ejc", "--nodes", "5", "-o", "{a_file}"],
     fails(INPUT, "is a file; give a folder"))
case("report/unknown", ["report", "smith2020", "ejc", "-o", "{out}/r"], fails(INPUT, "unknown report 'smith2020'"))
case("report/output_is_a_file", ["report", "holzbaur", "ejc", "-o", "{a_file}"], fails(INPUT, "is a file"))
case("demo/output_is_a_file", ["demo", "-o", "{a_file}"], fails(INPUT, "is a file; give a folder"))
case("demo/output_under_a_file", ["demo", "-o", "{a_file}/demo"], fails(INPUT, "is a file, not a folder"))
