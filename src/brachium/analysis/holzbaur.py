"""Holzbaur, Murray & Delp (2005), seed 002: the analyses its upper-extremity model was tested
with, run on any model that uses its coordinate names (MoBL-ARMS, OpenSim's wrist model, ...).

- moment arms at the paper's postures (Figs. 2 and 3): :func:`holzbaur_moment_arms`;
- maximum isometric moment curves, shoulder to wrist, and passive index MCP moments (Figs. 4-6)
  and the two joint-coupling tests (Fig. 7): :data:`HOLZBAUR_PROTOCOLS`, :func:`strength_curves`.

Coordinates and signs (the paper's, which MoBL-ARMS keeps): ``elv_angle`` is the plane of
elevation (0 deg: coronal plane, abduction; 90 deg: sagittal plane, flexion), ``shoulder_elv``
the thoracohumeral elevation (positive: flexion in the 90 deg plane, abduction in the 0 deg
plane), ``shoulder_rot`` positive in internal rotation, ``elbow_flexion`` 0 at full extension,
``pro_sup`` positive in pronation (-90 full supination), ``flexion`` (wrist) positive in
flexion, ``deviation`` positive in ulnar deviation, ``MCP2_flex`` (index metacarpophalangeal
joint) positive in flexion. In MoBL-ARMS the shoulder girdle follows ``shoulder_elv`` through
coordinate couplers, so moments and moment arms about it include the girdle's motion.

Where the paper is vague, what we chose (also in each protocol's description):

- "neutral" is 0 for every coordinate above, including ``elv_angle``; at zero elevation the
  plane of elevation moves no body (MoBL-ARMS un-rotates it), so the choice does not matter.
- Shoulder flexion/extension and abduction/adduction sweep ``shoulder_elv`` over 0-120 deg (the
  text speaks of "90 deg of shoulder flexion"; the figure's range is not stated), elbow 60 deg.
- Shoulder rotation sweeps ``shoulder_rot`` over -90..90 deg at 60 deg abduction (elevation
  plane 0), elbow 60 deg.
- Elbow flexion/extension: shoulder, forearm and wrist neutral. Forearm and wrist: elbow 90 deg.
- Passive MCP moments: every muscle at activation 0 (floor of the muscle model, if any), the net
  moment of all muscles; MCP swept over -10..90 deg with everything else neutral (Fig. 6C) and
  the wrist swept with the MCP at 0 deg (Fig. 7A; the paper does not state the MCP angle).
- Supination against elbow flexion (Fig. 7B): forearm neutral, elbow 0..130 deg on a 2 deg grid.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..model import Model
from .geometry import moment_arms
from .moment_arm_table import hold_couplers, posture_from_degrees
from .protocols import Protocol, ProtocolResult, run_protocol

CITATION = ("Holzbaur KRS, Murray WM, Delp SL (2005). A model of the upper extremity for "
            "simulating musculoskeletal surgery and analyzing neuromuscular control. Annals of "
            "Biomedical Engineering 33(6):829-840.")

#: The paper's neutral posture (deg) in its coordinate names; a model lacking some of them
#: (e.g. a forearm-and-hand model without a shoulder) keeps its defaults there.
NEUTRAL_DEG = {"elv_angle": 0.0, "shoulder_elv": 0.0, "shoulder_rot": 0.0, "elbow_flexion": 0.0,
               "pro_sup": 0.0, "deviation": 0.0, "flexion": 0.0, "MCP2_flex": 0.0,
               "MCP2_lateral": 0.0, "PIP_flex": 0.0, "DIP_flex": 0.0}


def _grid(start: float, stop: float, step: float) -> tuple[float, ...]:
    return tuple(float(a) for a in np.arange(start, stop + step / 2, step))


def _protocol(name, coordinate, direction, sweep, angles, fixed, description, **kw) -> Protocol:
    return Protocol(name, coordinate, direction, sweep, angles, fixed, NEUTRAL_DEG,
                    description=description, **kw)


_ELEVATION = _grid(0, 120, 5)
_ROTATION = _grid(-90, 90, 5)
_ELBOW = _grid(0, 130, 5)
_FOREARM = _grid(-90, 90, 5)
_WRIST = _grid(-70, 70, 5)
_DEVIATION = _grid(-10, 25, 2.5)
_MCP = _grid(-10, 90, 5)
_FLEXED_PLANE = {"elv_angle": 90.0, "elbow_flexion": 60.0}
_ABDUCTION_PLANE = {"elv_angle": 0.0, "elbow_flexion": 60.0}
_ROTATION_POSTURE = {"elv_angle": 0.0, "shoulder_elv": 60.0, "elbow_flexion": 60.0}
_ELBOW_90 = {"elbow_flexion": 90.0}

#: The paper's isometric-moment protocols, named in field terms. Moments are signed as the
#: coordinate; "strength" below means direction x moment (positive in the named action).
HOLZBAUR_PROTOCOLS: tuple[Protocol, ...] = (
    _protocol("shoulder_flexion", "shoulder_elv", +1, "shoulder_elv", _ELEVATION, _FLEXED_PLANE,
              "Fig. 4A: shoulder flexors, elevation in the 90 deg (sagittal) plane, elbow 60 deg"),
    _protocol("shoulder_extension", "shoulder_elv", -1, "shoulder_elv", _ELEVATION, _FLEXED_PLANE,
              "Fig. 4A: shoulder extensors, elevation in the 90 deg (sagittal) plane, elbow 60 deg"),
    _protocol("shoulder_abduction", "shoulder_elv", +1, "shoulder_elv", _ELEVATION,
              _ABDUCTION_PLANE,
              "Fig. 4B: shoulder abductors, elevation in the 0 deg (coronal) plane, elbow 60 deg"),
    _protocol("shoulder_adduction", "shoulder_elv", -1, "shoulder_elv", _ELEVATION,
              _ABDUCTION_PLANE,
              "Fig. 4B: shoulder adductors, elevation in the 0 deg (coronal) plane, elbow 60 deg"),
    _protocol("shoulder_internal_rotation", "shoulder_rot", +1, "shoulder_rot", _ROTATION,
              _ROTATION_POSTURE, "Fig. 4C: internal rotators, 60 deg abduction, elbow 60 deg"),
    _protocol("shoulder_external_rotation", "shoulder_rot", -1, "shoulder_rot", _ROTATION,
              _ROTATION_POSTURE, "Fig. 4C: external rotators, 60 deg abduction, elbow 60 deg"),
    _protocol("elbow_flexion", "elbow_flexion", +1, "elbow_flexion", _ELBOW, {},
              "Fig. 5A: elbow flexors; shoulder, forearm and wrist neutral"),
    _protocol("elbow_extension", "elbow_flexion", -1, "elbow_flexion", _ELBOW, {},
              "Fig. 5A: elbow extensors; shoulder, forearm and wrist neutral"),
    _protocol("forearm_pronation", "pro_sup", +1, "pro_sup", _FOREARM, _ELBOW_90,
              "Fig. 5B: pronators, elbow 90 deg"),
    _protocol("forearm_supination", "pro_sup", -1, "pro_sup", _FOREARM, _ELBOW_90,
              "Fig. 5B: supinators, elbow 90 deg"),
    _protocol("wrist_flexion", "flexion", +1, "flexion", _WRIST, _ELBOW_90,
              "Fig. 6A: wrist flexors, elbow 90 deg"),
    _protocol("wrist_extension", "flexion", -1, "flexion", _WRIST, _ELBOW_90,
              "Fig. 6A: wrist extensors, elbow 90 deg"),
    _protocol("wrist_radial_deviation", "deviation", -1, "deviation", _DEVIATION, _ELBOW_90,
              "Fig. 6B: radial deviators, elbow 90 deg"),
    _protocol("wrist_ulnar_deviation", "deviation", +1, "deviation", _DEVIATION, _ELBOW_90,
              "Fig. 6B: ulnar deviators, elbow 90 deg"),
    _protocol("index_mcp_passive", "MCP2_flex", +1, "MCP2_flex", _MCP, {},
              "Fig. 6C: passive moment of all muscles (activation 0) at the index MCP joint, "
              "everything else neutral", activation=0.0, net=True),
    _protocol("index_mcp_passive_vs_wrist_flexion", "MCP2_flex", +1, "flexion", _WRIST,
              {"MCP2_flex": 0.0},
              "Fig. 7A (coupling): passive index MCP moment against wrist flexion, MCP 0 deg",
              activation=0.0, net=True),
    _protocol("supination_vs_elbow_flexion", "pro_sup", -1, "elbow_flexion", _grid(0, 130, 2),
              {"pro_sup": 0.0},
              "Fig. 7B (coupling): supinators against elbow flexion, forearm neutral"),
)

#: Protocols of the joint-coupling tests (Fig. 7).
COUPLING = ("index_mcp_passive_vs_wrist_flexion", "supination_vs_elbow_flexion")


@dataclass(frozen=True)
class MomentArmPosture:
    """A posture of the paper's moment-arm figures and the coordinates reported there, each
    with the action it stands for at that posture (field terms). ``required``: coordinates a
    model must have for the posture to mean what the figure means; the others of
    ``posture_deg`` (and the neutral posture) are used where the model has them."""

    name: str
    figure: str
    posture_deg: dict[str, float]
    actions: dict[str, str]
    required: tuple[str, ...]


_SHOULDER = ("elv_angle", "shoulder_elv")

#: Figs. 2-3. The paper fixed the scapula for its shoulder moment arms (glenohumeral motion);
#: about ``shoulder_elv`` of a model whose girdle follows through couplers ours include the
#: girdle's motion. At zero elevation the plane of elevation picks the action: 90 deg for
#: flexion, 0 deg for abduction.
MOMENT_ARM_POSTURES: tuple[MomentArmPosture, ...] = (
    MomentArmPosture("shoulder_abducted_60", "Fig. 2A",
                     {"elv_angle": 0.0, "shoulder_elv": 60.0, "shoulder_rot": 0.0},
                     {"shoulder_elv": "shoulder abduction",
                      "shoulder_rot": "shoulder internal rotation"}, _SHOULDER),
    MomentArmPosture("shoulder_neutral_sagittal", "Figs. 2B-C",
                     {"elv_angle": 90.0, "shoulder_elv": 0.0, "shoulder_rot": 0.0},
                     {"shoulder_elv": "shoulder flexion"}, _SHOULDER),
    MomentArmPosture("shoulder_neutral_coronal", "Figs. 2B-C",
                     {"elv_angle": 0.0, "shoulder_elv": 0.0, "shoulder_rot": 0.0},
                     {"shoulder_elv": "shoulder abduction"}, _SHOULDER),
    MomentArmPosture("elbow_90_forearm_wrist_neutral", "Fig. 3",
                     {"elbow_flexion": 90.0, "pro_sup": 0.0, "flexion": 0.0, "deviation": 0.0},
                     {"elbow_flexion": "elbow flexion", "pro_sup": "forearm pronation",
                      "flexion": "wrist flexion", "deviation": "wrist ulnar deviation"},
                     ("elbow_flexion",)),
)


@dataclass(frozen=True)
class CurveFigure:
    """A figure of the paper's moment-angle curves: which protocols it shows against which
    swept angle."""

    name: str
    title: str
    xlabel: str
    protocols: tuple[str, ...]


STRENGTH_FIGURES: tuple[CurveFigure, ...] = (
    CurveFigure("Fig. 4A", "shoulder flexors and extensors", "shoulder flexion (deg)",
                ("shoulder_flexion", "shoulder_extension")),
    CurveFigure("Fig. 4B", "shoulder abductors and adductors", "shoulder abduction (deg)",
                ("shoulder_abduction", "shoulder_adduction")),
    CurveFigure("Fig. 4C", "shoulder internal and external rotators",
                "shoulder rotation (deg, internal +)",
                ("shoulder_internal_rotation", "shoulder_external_rotation")),
    CurveFigure("Fig. 5A", "elbow flexors and extensors", "elbow flexion (deg)",
                ("elbow_flexion", "elbow_extension")),
    CurveFigure("Fig. 5B", "forearm pronators and supinators", "forearm rotation (deg, pronation +)",
                ("forearm_pronation", "forearm_supination")),
    CurveFigure("Fig. 6A", "wrist flexors and extensors", "wrist flexion (deg)",
                ("wrist_flexion", "wrist_extension")),
    CurveFigure("Fig. 6B", "wrist radial and ulnar deviators", "wrist deviation (deg, ulnar +)",
                ("wrist_radial_deviation", "wrist_ulnar_deviation")),
    CurveFigure("Fig. 6C", "passive index MCP moment", "index MCP flexion (deg)",
                ("index_mcp_passive",)),
)
COUPLING_FIGURES: tuple[CurveFigure, ...] = (
    CurveFigure("Fig. 7A", "passive index MCP moment against wrist flexion",
                "wrist flexion (deg)", ("index_mcp_passive_vs_wrist_flexion",)),
    CurveFigure("Fig. 7B", "supination capacity against elbow flexion", "elbow flexion (deg)",
                ("supination_vs_elbow_flexion",)),
)


@dataclass(frozen=True)
class MomentArmFigure:
    """A scatter of the paper's moment-arm figures: each muscle at (x, y), two moment arms
    named by (posture, coordinate); ``muscles``: the paper's muscles in MoBL-ARMS names (a
    model with none of them shows every muscle crossing the joint)."""

    name: str
    title: str
    x: tuple[str, str]
    y: tuple[str, str]
    muscles: tuple[str, ...] = ()


MOMENT_ARM_FIGURES: tuple[MomentArmFigure, ...] = (
    MomentArmFigure("Fig. 2A", "rotator cuff, 60 deg abduction",
                    ("shoulder_abducted_60", "shoulder_rot"),
                    ("shoulder_abducted_60", "shoulder_elv"), ("SUPSP", "INFSP", "SUBSC", "TMIN")),
    MomentArmFigure("Fig. 2B", "deltoid, neutral", ("shoulder_neutral_sagittal", "shoulder_elv"),
                    ("shoulder_neutral_coronal", "shoulder_elv"), ("DELT1", "DELT2", "DELT3")),
    MomentArmFigure("Fig. 2C", "other shoulder muscles, neutral",
                    ("shoulder_neutral_sagittal", "shoulder_elv"),
                    ("shoulder_neutral_coronal", "shoulder_elv"),
                    ("TMAJ", "LAT1", "LAT2", "LAT3", "PECM1", "PECM2", "PECM3", "CORB")),
    MomentArmFigure("Fig. 3A", "elbow, 90 deg flexion, forearm neutral",
                    ("elbow_90_forearm_wrist_neutral", "pro_sup"),
                    ("elbow_90_forearm_wrist_neutral", "elbow_flexion"),
                    ("BIClong", "BICshort", "BRA", "BRD", "TRIlong", "TRIlat", "TRImed", "ANC",
                     "SUP", "PT", "PQ", "ECRL")),
    MomentArmFigure("Fig. 3B", "wrist, neutral", ("elbow_90_forearm_wrist_neutral", "deviation"),
                    ("elbow_90_forearm_wrist_neutral", "flexion")),
)


SCAPULA_DRIVER = "shoulder_elv"     # MoBL-ARMS: the girdle's couplers follow this coordinate
CROSSING_MM = 1e-6     # |moment arm| below this: the muscle does not cross the joint


def protocols_by_name() -> dict[str, Protocol]:
    return {p.name: p for p in HOLZBAUR_PROTOCOLS}


def available_protocols(model: Model, protocols=HOLZBAUR_PROTOCOLS
                        ) -> tuple[dict[str, Protocol], dict[str, str]]:
    """The protocols ``model`` can run, and for the others why not (e.g. "model 'MoBL' has no
    coordinate 'MCP2_flex'")."""
    available, unavailable = {}, {}
    for p in protocols:
        reason = p.unavailable_reason(model)
        if reason is None:
            available[p.name] = p
        else:
            unavailable[p.name] = reason
    return available, unavailable


def strength_curves(model: Model, protocols: Mapping[str, Protocol] | None = None, *,
                    jit: bool | None = None) -> dict[str, ProtocolResult]:
    """Run the paper's protocols that ``model`` can run (or the given ones); name -> result."""
    chosen = available_protocols(model)[0] if protocols is None else protocols
    return {name: run_protocol(model, p, jit=jit) for name, p in chosen.items()}


def curves_table(results: Mapping[str, ProtocolResult]) -> pd.DataFrame:
    """All curves in one long table: protocol, sweep, angle_deg, moment_Nm (signed as the
    coordinate). The OpenSim worker writes the same layout."""
    frames = [r.curve() for r in results.values()]
    if not frames:
        return pd.DataFrame(columns=["protocol", "sweep", "angle_deg", "moment_Nm"])
    return pd.concat(frames, ignore_index=True)


def holzbaur_moment_arms(model: Model, postures=MOMENT_ARM_POSTURES, *,
                         scapula: str = "moving") -> pd.DataFrame:
    """Moment arms (mm) of every muscle at the paper's postures, about the coordinates each
    figure reports: one row per (posture, muscle, coordinate) with the action it stands for.

    scapula: "moving" (the model as it is driven: in MoBL-ARMS the girdle follows
    ``shoulder_elv`` through couplers, and so do the moment arms) or "fixed" (the couplers
    driven by ``shoulder_elv`` held: glenohumeral moment arms, the paper's method for Fig. 2;
    another compile of the model).

    A posture is skipped if the model lacks one of its ``required`` coordinates, an action if
    the model lacks its coordinate; everything not named in a posture is at the paper's
    neutral (:data:`NEUTRAL_DEG`) where the model has it. Muscles that do not cross the joint
    (|moment arm| below :data:`CROSSING_MM`) are left out."""
    names = model.coordinate_names
    usable = [p for p in postures if all(c in names for c in p.required)]
    rows = []
    if not usable:
        return pd.DataFrame(columns=["posture", "figure", "coordinate", "action", "muscle",
                                     "moment_arm_mm"])
    q = np.array([posture_from_degrees(model, {c: p.posture_deg[c] for c in p.required},
                                       optional={**NEUTRAL_DEG, **p.posture_deg},
                                       what=f"posture '{p.name}'") for p in usable])
    if scapula not in ("moving", "fixed"):
        raise ValueError(f"scapula must be 'moving' or 'fixed', got {scapula!r}")
    evaluated, q = (hold_couplers(model, q, {SCAPULA_DRIVER}) if scapula == "fixed"
                    else (model, q))
    arms = 1000.0 * moment_arms(evaluated, q)
    for k, posture in enumerate(usable):
        for coordinate, action in posture.actions.items():
            if coordinate not in names:
                continue
            i = model.coordinate_index(coordinate)
            for j, muscle in enumerate(model.muscle_names):
                if abs(arms[k, j, i]) > CROSSING_MM:
                    rows.append((posture.name, posture.figure, coordinate, action, muscle,
                                 arms[k, j, i]))
    return pd.DataFrame(rows, columns=["posture", "figure", "coordinate", "action", "muscle",
                                       "moment_arm_mm"])


def opensim_request(model: Model, protocols: Mapping[str, Protocol],
                    postures=MOMENT_ARM_POSTURES, *, step_deg: float = 0.01,
                    scapula_fixed: bool = False) -> dict:
    """The request for bench/opensim_holzbaur_worker.py (JSON-ready): the same protocols and
    moment-arm postures with every held angle resolved for ``model`` (neutral values only
    where it has the coordinate) and ``model``'s muscles (the OpenSim file may have more, e.g.
    muscles left out here), so OpenSim sees exactly what brachium uses; scapula_fixed: also the
    moment arms with the couplers driven by ``shoulder_elv`` held."""
    names = set(model.coordinate_names)

    def held(neutral, fixed):
        return {**{k: v for k, v in neutral.items() if k in names}, **fixed}

    requests = [{"name": name, "coordinate": p.coordinate, "direction": p.direction,
                 "sweep": p.sweep, "angles_deg": list(p.angles_deg),
                 "held_deg": held(p.neutral_deg, p.fixed_deg), "activation": p.activation,
                 "net": p.net} for name, p in protocols.items()]
    arms = [{"name": p.name, "posture_deg": held({**NEUTRAL_DEG, **p.posture_deg}, {}),
             "coordinates": [c for c in p.actions if c in names],
             **({"hold": [SCAPULA_DRIVER]} if scapula_fixed else {})}
            for p in postures if all(c in names for c in p.required)]
    return {"protocols": requests, "postures": arms, "step_deg": step_deg,
            "muscles": list(model.muscle_names)}
