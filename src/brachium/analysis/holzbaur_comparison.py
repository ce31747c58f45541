"""What Holzbaur, Murray & Delp (2005) report about their model's isometric moments, as data,
and tables comparing a model's curves (brachium's, and OpenSim's if given) with it.

Curves come in the long layout of :func:`brachium.analysis.holzbaur.curves_table`: columns
protocol, angle_deg, moment_Nm (signed as the coordinate), and optionally ``jumps`` (OpenSim's,
from bench/opensim_holzbaur_worker.py: muscles whose path length jumps there, so the moment is
not defined; such rows are skipped). "Strength" is direction x moment, so it is positive in the
protocol's named action (an extension peak of 43 N·m is +43 here).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .holzbaur import protocols_by_name
from .protocols import Protocol

NEGLIGIBLE_NM = 1e-3     # a curve below this everywhere has no trend to speak of


@dataclass(frozen=True)
class PublishedValue:
    """A number the paper states about its model.

    statistic on the protocol's strength curve: "peak" (its maximum), "peak_angle" (where),
    "at" (at ``at_deg[0]``), "drop" (at ``at_deg[0]`` minus at ``at_deg[1]``).
    experiment: the experimental value the paper compares it with, where it gives one."""

    quantity: str
    protocol: str
    statistic: str
    value: float
    unit: str
    source: str
    experiment: float | None = None
    at_deg: tuple[float, ...] = ()
    note: str = ""


#: Every number the paper's Results give for its model's isometric moments.
PUBLISHED: tuple[PublishedValue, ...] = (
    PublishedValue("shoulder flexion moment drop over 0-90 deg flexion", "shoulder_flexion",
                   "drop", 34.0, "N m", "Results, Fig. 4A", experiment=30.0, at_deg=(0.0, 90.0),
                   note="experiment: literature mean (Garner & Pandy; Otis; Winters)"),
    PublishedValue("shoulder external rotation peak angle", "shoulder_external_rotation",
                   "peak_angle", 50.0, "deg", "Results, Fig. 4C",
                   note="text: 'approximately 50 deg rotation', sign not stated; read in the "
                        "figure's convention (internal rotation positive)"),
    PublishedValue("elbow flexion peak moment", "elbow_flexion", "peak", 103.0, "N m",
                   "Results, Fig. 5A", experiment=77.0,
                   note="experiment: ~77 N m (Amis 1980; Buchanan 1998)"),
    PublishedValue("elbow extension peak moment", "elbow_extension", "peak", 43.0, "N m",
                   "Results, Fig. 5A", experiment=52.0, note="text: 'approximately 43 N m'"),
    PublishedValue("wrist flexion peak moment", "wrist_flexion", "peak", 10.7, "N m",
                   "Results, Fig. 6A", experiment=11.0, note="experiment: Delp et al. 1996"),
    PublishedValue("wrist extension peak moment", "wrist_extension", "peak", 7.3, "N m",
                   "Results, Fig. 6A", experiment=6.5, note="experiment: Delp et al. 1996"),
    PublishedValue("wrist flexion peak angle", "wrist_flexion", "peak_angle", 30.0, "deg",
                   "Results, Fig. 6A", note="text: 'between 20 and 40 deg of flexion' "
                                            "(model and experiment)"),
    PublishedValue("supination moment at 0 deg elbow flexion", "supination_vs_elbow_flexion",
                   "at", 8.0, "N m", "Results, Fig. 7B", at_deg=(0.0,),
                   note="forearm in neutral rotation"),
    PublishedValue("supination peak moment", "supination_vs_elbow_flexion", "peak", 17.0, "N m",
                   "Results, Fig. 7B"),
    PublishedValue("supination peak angle (elbow flexion)", "supination_vs_elbow_flexion",
                   "peak_angle", 94.0, "deg", "Results, Fig. 7B"),
)


@dataclass(frozen=True)
class PaperTrend:
    """A qualitative statement of the paper about its model (and the experiments).

    kind "stronger": the mean strength over the sweeps of ``protocols`` exceeds that of
    ``weaker`` (the paper: "on average"). kind "slope": the least-squares slope of the strength
    of ``protocols[0]`` against its sweep angle has the sign ``sign``, within ``within_deg``."""

    claim: str
    kind: str
    protocols: tuple[str, ...]
    source: str
    weaker: tuple[str, ...] = ()
    sign: int = 0
    within_deg: tuple[float, float] | None = None


def _stronger(claim, stronger, weaker):
    return PaperTrend(claim, "stronger", stronger, "Results", weaker=weaker)


def _slope(claim, protocol, sign, source, within=None):
    return PaperTrend(claim, "slope", (protocol,), source, sign=sign, within_deg=within)


TRENDS: tuple[PaperTrend, ...] = (
    _stronger("shoulder extensors stronger than flexors", ("shoulder_extension",),
              ("shoulder_flexion",)),
    _stronger("shoulder adductors stronger than abductors", ("shoulder_adduction",),
              ("shoulder_abduction",)),
    _stronger("shoulder internal rotators stronger than external rotators",
              ("shoulder_internal_rotation",), ("shoulder_external_rotation",)),
    _stronger("shoulder flexion/extension stronger than abduction/adduction",
              ("shoulder_flexion", "shoulder_extension"),
              ("shoulder_abduction", "shoulder_adduction")),
    _stronger("shoulder flexion/extension stronger than internal/external rotation",
              ("shoulder_flexion", "shoulder_extension"),
              ("shoulder_internal_rotation", "shoulder_external_rotation")),
    _stronger("elbow flexors stronger than extensors", ("elbow_flexion",), ("elbow_extension",)),
    _stronger("elbow flexion/extension stronger than forearm rotation",
              ("elbow_flexion", "elbow_extension"), ("forearm_pronation", "forearm_supination")),
    _stronger("wrist flexion stronger than extension", ("wrist_flexion",), ("wrist_extension",)),
    _stronger("wrist radial deviation stronger than ulnar deviation",
              ("wrist_radial_deviation",), ("wrist_ulnar_deviation",)),
    _slope("shoulder flexion strength decreases with shoulder flexion", "shoulder_flexion", -1,
           "Results, Fig. 4A"),
    _slope("shoulder extension strength increases with shoulder flexion", "shoulder_extension",
           +1, "Results, Fig. 4A"),
    _slope("shoulder abduction strength decreases with abduction", "shoulder_abduction", -1,
           "Results, Fig. 4B"),
    _slope("shoulder adduction strength increases with abduction", "shoulder_adduction", +1,
           "Results, Fig. 4B"),
    _slope("internal rotation strength decreases steadily with internal rotation",
           "shoulder_internal_rotation", -1, "Results, Fig. 4C"),
    _slope("supination strength increases as the forearm is pronated", "forearm_supination", +1,
           "Results, Fig. 5B"),
    _slope("pronation strength decreases as the forearm is pronated", "forearm_pronation", -1,
           "Results, Fig. 5B"),
    _slope("ulnar deviation strength decreases with ulnar deviation", "wrist_ulnar_deviation", -1,
           "Results, Fig. 6B"),
    _slope("radial deviation strength decreases with ulnar deviation", "wrist_radial_deviation",
           -1, "Results, Fig. 6B"),
    _slope("passive index MCP flexion moment increases with MCP extension", "index_mcp_passive",
           -1, "Results, Fig. 6C"),
    _slope("passive index MCP flexion moment increases with wrist extension",
           "index_mcp_passive_vs_wrist_flexion", -1, "Results, Fig. 7A"),
    _slope("supination strength increases with elbow flexion (0-94 deg)",
           "supination_vs_elbow_flexion", +1, "Results, Fig. 7B", within=(0.0, 94.0)),
)


def strength_curve(curves: pd.DataFrame, protocol: Protocol) -> tuple[np.ndarray, np.ndarray]:
    """(angles in deg, direction x moment in N·m) of one protocol, sorted by angle, without
    rows that name ``jumps``; empty arrays if the curves do not hold it."""
    rows = curves[curves.protocol == protocol.name].sort_values("angle_deg")
    if "jumps" in rows:
        rows = rows[rows.jumps.fillna("").astype(str) == ""]
    return (rows.angle_deg.to_numpy(float),
            protocol.direction * rows.moment_Nm.to_numpy(float))


def measure(value: PublishedValue, curves: pd.DataFrame) -> float:
    """The published value's statistic on the model's curve (NaN if the curve is missing, or
    does not reach the angle of an "at" or "drop" value)."""
    protocol = protocols_by_name()[value.protocol]
    angles, strength = strength_curve(curves, protocol)
    if not len(angles):
        return float("nan")
    if value.statistic == "peak":
        return float(strength.max())
    if value.statistic == "peak_angle":
        return float(angles[strength.argmax()])
    at = [float(np.interp(a, angles, strength)) if angles[0] <= a <= angles[-1] else np.nan
          for a in value.at_deg]                # never extrapolated (e.g. skipped OpenSim rows)
    if value.statistic == "at":
        return at[0]
    if value.statistic == "drop":
        return at[0] - at[1]
    raise ValueError(f"unknown statistic '{value.statistic}' of '{value.quantity}'")


def compare_with_paper(curves: pd.DataFrame, *, opensim: pd.DataFrame | None = None,
                       unavailable: Mapping[str, str] | None = None,
                       published=PUBLISHED) -> pd.DataFrame:
    """Model-vs-paper table: one row per published number.

    Columns: quantity, unit, paper (the paper's model), experiment (what the paper compares
    it with), model (``curves``), difference (model - paper), relative_difference
    (difference / |paper|); with ``opensim`` curves (same layout, e.g. from
    bench/opensim_holzbaur_worker.py) also opensim, opensim_difference (opensim - paper) and
    model_minus_opensim; then source, note. ``unavailable``: protocol -> why it was not run,
    written into the note of the numbers it would give."""
    unavailable = unavailable or {}
    rows = []
    for value in published:
        row = {"quantity": value.quantity, "unit": value.unit, "paper": value.value,
               "experiment": np.nan if value.experiment is None else value.experiment}
        row["model"] = measure(value, curves)
        row["difference"] = row["model"] - value.value
        row["relative_difference"] = row["difference"] / abs(value.value)
        if opensim is not None:
            row["opensim"] = measure(value, opensim)
            row["opensim_difference"] = row["opensim"] - value.value
            row["model_minus_opensim"] = row["model"] - row["opensim"]
        note = value.note
        if value.protocol in unavailable:
            note = f"not available: {unavailable[value.protocol]}" + (f"; {note}" if note else "")
        rows.append({**row, "source": value.source, "note": note})
    return pd.DataFrame(rows)


def _trend(trend: PaperTrend, curves: pd.DataFrame, protocols) -> tuple[float, str]:
    """(1.0 holds / 0.0 does not / NaN not available, the evidence in words)."""
    def curve(name):
        angles, strength = strength_curve(curves, protocols[name])
        if trend.within_deg is not None:
            keep = (angles >= trend.within_deg[0]) & (angles <= trend.within_deg[1])
            angles, strength = angles[keep], strength[keep]
        return angles, strength

    names = trend.protocols + trend.weaker
    if any(not len(curve(n)[0]) for n in names):
        missing = [n for n in names if not len(curve(n)[0])]
        return float("nan"), f"no curve for {', '.join(missing)}"
    if trend.kind == "stronger":
        strong = float(np.mean([curve(n)[1].mean() for n in trend.protocols]))
        weak = float(np.mean([curve(n)[1].mean() for n in trend.weaker]))
        return float(strong > weak), f"mean strength {strong:.2f} vs {weak:.2f} N m"
    angles, strength = curve(trend.protocols[0])
    if np.abs(strength).max() < NEGLIGIBLE_NM:
        return float("nan"), f"moment below {NEGLIGIBLE_NM:g} N m throughout: no trend to test"
    slope = float(np.polyfit(angles, strength, 1)[0])
    return float(np.sign(slope) == trend.sign), f"slope {slope:+.3g} N m/deg"


def check_trends(curves: pd.DataFrame, *, opensim: pd.DataFrame | None = None,
                 trends=TRENDS) -> pd.DataFrame:
    """One row per qualitative statement of the paper: claim, holds (1/0; NaN where a curve is
    missing or below NEGLIGIBLE_NM throughout), evidence; with ``opensim`` curves also
    opensim_holds, opensim_evidence."""
    protocols = protocols_by_name()
    rows = []
    for trend in trends:
        holds, evidence = _trend(trend, curves, protocols)
        row = {"claim": trend.claim, "holds": holds, "evidence": evidence}
        if opensim is not None:
            row["opensim_holds"], row["opensim_evidence"] = _trend(trend, opensim, protocols)
        rows.append({**row, "source": trend.source})
    return pd.DataFrame(rows)


__all__ = ["PUBLISHED", "TRENDS", "PaperTrend", "PublishedValue", "check_trends",
           "compare_with_paper", "measure", "strength_curve"]
