"""``brachium report holzbaur``: seed 002's analyses on a loaded model, into one folder.

Files: ``moment_arms.csv`` (the paper's postures), ``strength_<protocol>.csv`` (Figs. 4-6),
``coupling_<protocol>.csv`` (Fig. 7), ``strength_curves.csv`` (every curve, long layout),
``model_vs_paper.csv``, ``paper_trends.csv``, ``table1_vs_model.csv`` (muscle parameters),
the figures ``moment_arms.png``,
``strength.png``, ``coupling.png``, and ``report.md`` listing them. Every file is written
through a temporary file (atomic). OpenSim's values for the same quantities, if given (from
bench/opensim_holzbaur_worker.py), add columns and dashed curves.
"""

from __future__ import annotations

import dataclasses
import shutil
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import ModelError
from ..io.atomic import results_folder, write_atomic
from ..io.tables import write_csv_atomic
from ..loading import load_model
from ..model import Model
from ..plots import Panel, plot_panels
from ..results import Result
from ..validation.paths import output_folder
from .holzbaur import (
    CITATION,
    COUPLING,
    COUPLING_FIGURES,
    MOMENT_ARM_FIGURES,
    MOMENT_ARM_POSTURES,
    STRENGTH_FIGURES,
    CurveFigure,
    available_protocols,
    curves_table,
    holzbaur_moment_arms,
    protocols_by_name,
    strength_curves,
)
from .holzbaur_comparison import PUBLISHED, check_trends, compare_with_paper, strength_curve
from .holzbaur_table1 import table1_vs_model


@dataclass(frozen=True)
class OpenSimValues:
    """OpenSim's curves (long layout: protocol, angle_deg, moment_Nm, optionally jumps) and
    moment arms (posture, coordinate, muscle, moment_arm_mm, optionally jump)."""

    curves: pd.DataFrame
    moment_arms: pd.DataFrame | None = None

    @classmethod
    def read(cls, folder: str | Path) -> OpenSimValues:
        """The CSV files bench/opensim_holzbaur_worker.py writes into ``folder``."""
        folder = Path(folder)
        arms = folder / "moment_arms.csv"
        return cls(pd.read_csv(folder / "curves.csv"),
                   pd.read_csv(arms) if arms.is_file() else None)


@dataclass(frozen=True)
class HolzbaurReport(Result):
    """What was written, the two comparison tables, the protocols the model cannot run (and
    why), and whether every fibre equilibrated."""

    folder: Path
    files: list[Path]
    comparison: pd.DataFrame
    trends: pd.DataFrame
    unavailable: dict[str, str]
    success: bool
    message: str

    def to_dataframe(self) -> pd.DataFrame:
        """The model against the paper's published values, one row per compared quantity."""
        return self.comparison

    def tables(self) -> dict[str, pd.DataFrame]:
        return {"model_vs_paper": self.comparison, "paper_trends": self.trends}

    def write(self, folder: str | Path) -> list[Path]:
        """The report's files copied into ``folder`` (all or nothing), or, where ``folder`` is
        where it was written, the files as they are."""
        folder = Path(folder)
        if folder.exists() and folder.resolve() == self.folder.resolve():
            return list(self.files)
        target = output_folder(folder)
        with results_folder(target) as staging:
            for path in self.files:
                shutil.copy2(path, staging / path.relative_to(self.folder))
        return [target / path.relative_to(self.folder) for path in self.files]


def without_muscles(model: Model, names: Sequence[str]) -> Model:
    """The model without the named muscles (e.g. wrist.osim's ``ECU_post-surgery``, the
    transferred tendon beside the intact ``ECU_pre-surgery``)."""
    unknown = [n for n in names if n not in model.muscle_names]
    if unknown:
        raise ModelError(f"model '{model.name}' has no muscle(s) {unknown} to exclude")
    return dataclasses.replace(model, muscles=tuple(m for m in model.muscles
                                                    if m.name not in set(names)))


def write_holzbaur_report(model: Model | str, out: str | Path, *,
                          opensim: OpenSimValues | None = None, exclude: Sequence[str] = (),
                          scapula_fixed: bool = False,
                          progress: Callable[[str], None] | None = None,
                          jit: bool | None = None) -> HolzbaurReport:
    """Run the paper's analyses that ``model`` supports (without the muscles in ``exclude``)
    and write the report into ``out``. scapula_fixed: also the moment arms with the shoulder
    girdle held (the paper's method for Fig. 2, which then shows them; costs a second compile
    of a model with girdle couplers)."""
    folder = output_folder(out)
    with results_folder(folder) as staging:
        report = _write_report(model, staging, opensim, exclude, scapula_fixed, progress, jit)
    return dataclasses.replace(report, folder=folder,
                               files=[folder / p.relative_to(staging) for p in report.files])


def _write_report(model, out: Path, opensim, exclude, scapula_fixed, progress, jit
                  ) -> HolzbaurReport:
    model = load_model(model) if isinstance(model, (str, Path)) else model
    if exclude:
        model = without_muscles(model, exclude)
    say = progress or (lambda _: None)
    available, unavailable = available_protocols(model)
    say(f"moment arms at the paper's postures ({len(model.muscles)} muscles)")
    arms = holzbaur_moment_arms(model)
    if scapula_fixed:
        say("moment arms with the scapula fixed")
        fixed = holzbaur_moment_arms(model, scapula="fixed")
        arms = arms.merge(fixed.rename(columns={"moment_arm_mm": "scapula_fixed_moment_arm_mm"}),
                          on=list(arms.columns[:-1]), how="left")
    arms = _with_opensim_arms(arms, opensim)
    say(f"{len(available)} protocols: {', '.join(available)}")
    results = strength_curves(model, available, jit=jit)
    curves = curves_table(results)
    opensim_curves = None if opensim is None else opensim.curves
    comparison = compare_with_paper(curves, opensim=opensim_curves, unavailable=unavailable)
    trends = check_trends(curves, opensim=opensim_curves)
    if opensim_curves is not None:
        comparison["note"] = [_opensim_note(v.protocol, opensim_curves, note)
                              for v, note in zip(PUBLISHED, comparison["note"], strict=True)]

    files = [write_csv_atomic(arms, out / "moment_arms.csv")]
    for name, result in results.items():
        prefix = "coupling" if name in COUPLING else "strength"
        files.append(write_csv_atomic(result.to_dataframe(), out / f"{prefix}_{name}.csv"))
    files += [write_csv_atomic(curves, out / "strength_curves.csv"),
              write_csv_atomic(comparison, out / "model_vs_paper.csv"),
              write_csv_atomic(trends, out / "paper_trends.csv"),
              write_csv_atomic(table1 := table1_vs_model(model), out / "table1_vs_model.csv")]
    say("figures")
    label = f"{model.name} ({Path(model.source).name or 'built-in'})"
    shoulder = "scapula fixed" if scapula_fixed else "scapula moving with the model's couplers"
    files.append(plot_panels(_moment_arm_panels(arms, scapula_fixed), out / "moment_arms.png",
                             title=f"{label}: moment arms at the paper's postures (Figs. 2-3; "
                                   f"shoulder: {shoulder})"))
    for figures, name, what in ((STRENGTH_FIGURES, "strength.png", "Figs. 4-6"),
                                (COUPLING_FIGURES, "coupling.png", "Fig. 7")):
        panels = [_curve_panel(f, curves, opensim_curves, unavailable) for f in figures]
        files.append(plot_panels(panels, out / name, columns=min(3, len(panels)),
                                 title=f"{label}: maximum isometric moments ({what})"))
    failures = [f"{name}: {r.protocol.name} did not equilibrate every fibre"
                for name, r in results.items() if not r.converged]
    message = "all fibres equilibrated" if not failures else "; ".join(failures)
    report = out / "report.md"
    _write_text_atomic(report, _markdown(label, files + [report], comparison, trends,
                                         unavailable, message, available, table1, exclude))
    files.append(report)
    return HolzbaurReport(out, files, comparison, trends, unavailable, not failures, message)


def _with_opensim_arms(arms: pd.DataFrame, opensim: OpenSimValues | None) -> pd.DataFrame:
    if opensim is None or opensim.moment_arms is None:
        return arms
    theirs = opensim.moment_arms.rename(columns={
        "moment_arm_mm": "opensim_moment_arm_mm", "jump": "opensim_jump",
        "held_moment_arm_mm": "opensim_scapula_fixed_moment_arm_mm"})
    keep = ["posture", "coordinate", "muscle", "opensim_moment_arm_mm"] + [
        c for c in ("opensim_jump", "opensim_scapula_fixed_moment_arm_mm") if c in theirs]
    merged = arms.merge(theirs[keep], on=["posture", "coordinate", "muscle"], how="left")
    merged["model_minus_opensim_mm"] = merged.moment_arm_mm - merged.opensim_moment_arm_mm
    return merged


def _opensim_note(protocol: str, curves: pd.DataFrame, note: str) -> str:
    """Append at how many angles OpenSim's path jumps (its moment skipped there), if any."""
    if "jumps" not in curves:
        return note
    rows = curves[curves.protocol == protocol]
    jumped = rows[rows.jumps.fillna("").astype(str) != ""]
    if jumped.empty:
        return note
    muscles = sorted({m for cell in jumped.jumps for m in str(cell).split(";") if m})
    extra = (f"OpenSim skipped at {len(jumped)} of {len(rows)} angles where its path jumps "
             f"({', '.join(muscles)})")
    return f"{note}; {extra}" if note else extra


def _moment_arm_panels(arms: pd.DataFrame, scapula_fixed: bool) -> list[Panel]:
    """Figs. 2-3 as scatter plots; the shoulder ones (Fig. 2) with the scapula fixed if asked."""
    actions = {(p.name, c): a for p in MOMENT_ARM_POSTURES for c, a in p.actions.items()}
    panels = []
    for figure in MOMENT_ARM_FIGURES:
        column = ("scapula_fixed_moment_arm_mm" if scapula_fixed and figure.name.startswith(
            "Fig. 2") else "moment_arm_mm")
        xs, ys = (arms[(arms.posture == p) & (arms.coordinate == c)].set_index("muscle")[column]
                  .dropna() for p, c in (figure.x, figure.y))
        crossing = list(dict.fromkeys([*xs.index, *ys.index]))
        chosen = [m for m in figure.muscles if m in crossing] or crossing
        panel = Panel(f"{figure.name}: {figure.title}", f"{actions[figure.x]} moment arm (mm)",
                      f"{actions[figure.y]} moment arm (mm)", annotate_points=True)
        panel.points = [(m, float(xs.get(m, 0.0)), float(ys.get(m, 0.0)), "kD") for m in chosen]
        if not chosen:
            panel.note = "not available for this model"
        panels.append(panel)
    return panels


def _curve_panel(figure: CurveFigure, curves: pd.DataFrame, opensim: pd.DataFrame | None,
                 unavailable: dict[str, str]) -> Panel:
    """The model's curves (signed as the coordinates, the paper's convention), OpenSim's dashed,
    and the paper's published numbers: peaks as dotted lines, values at an angle as stars."""
    protocols = protocols_by_name()
    panel = Panel(f"{figure.name}: {figure.title}", figure.xlabel, "moment (N m)")
    missing = []
    for k, name in enumerate(figure.protocols):
        p = protocols[name]
        x, strength = strength_curve(curves, p)
        if not len(x):
            missing.append(f"{name}: {unavailable.get(name, 'not run')}")
            continue
        colour = f"C{k}"
        panel.curves.append((name.replace("_", " "), x, p.direction * strength, f"{colour}-"))
        if opensim is not None:
            ox, ostrength = strength_curve(opensim, p)
            if len(ox):
                panel.curves.append((f"OpenSim {name.replace('_', ' ')}", ox,
                                     p.direction * ostrength, f"{colour}--"))
        _published_marks(panel, p, x, strength, colour)
    if missing:
        panel.note = "not available:\n" + "\n".join(missing)
    return panel


def _published_marks(panel: Panel, protocol, x: np.ndarray, strength: np.ndarray,
                     colour: str) -> None:
    values = {v.statistic: v for v in PUBLISHED if v.protocol == protocol.name}
    sign = protocol.direction
    peak, where = values.get("peak"), values.get("peak_angle")
    if peak is not None and where is not None:
        panel.points.append((f"paper: peak {peak.value:g} N m at {where.value:g} deg",
                             where.value, sign * peak.value, "k*"))
    elif peak is not None:
        panel.hlines.append((f"paper peak {peak.value:g} N m", sign * peak.value, colour, ":"))
        if peak.experiment is not None:
            panel.hlines.append((f"experiment peak {peak.experiment:g} N m",
                                 sign * peak.experiment, colour, "-."))
    elif where is not None:
        panel.vlines.append((f"paper peak at {where.value:g} deg", where.value))
    if "at" in values:
        v = values["at"]
        panel.points.append((f"paper: {v.value:g} N m at {v.at_deg[0]:g} deg", v.at_deg[0],
                             sign * v.value, "ks"))
    if "drop" in values:
        v = values["drop"]
        start = float(np.interp(v.at_deg[0], x, strength))
        panel.curves.append((f"paper: -{v.value:g} N m over {v.at_deg[0]:g}-{v.at_deg[1]:g} deg",
                             np.array(v.at_deg), sign * np.array([start, start - v.value]), "k:"))


def _cell(value) -> str:
    if isinstance(value, float):
        return "" if np.isnan(value) else f"{value:.4g}"
    return str(value).replace("|", "/")


def _table(frame: pd.DataFrame) -> list[str]:
    lines = ["| " + " | ".join(frame.columns) + " |",
             "|" + "---|" * len(frame.columns)]
    lines += ["| " + " | ".join(_cell(v) for v in row) + " |"
              for row in frame.itertuples(index=False)]
    return lines


def _table1_lines(table1: pd.DataFrame) -> list[str]:
    if table1.empty:
        return ["No muscle of the paper's Table 1 in this model."]
    ratio = table1.set_index("muscle").force_ratio
    fibre = (table1.model_optimal_fiber_length_m - table1.paper_optimal_fiber_length_m).abs()
    return [f"{len(table1)} of the paper's muscles; model / paper peak force: median "
            f"{ratio.median():.2f}, from {ratio.min():.2f} ({ratio.idxmin()}) to "
            f"{ratio.max():.2f} ({ratio.idxmax()}); optimal fibre lengths within "
            f"{1000 * fibre.max():.1f} mm of the paper's (`table1_vs_model.csv`)."]


def _markdown(label, files, comparison, trends, unavailable, message, available, table1,
              excluded) -> str:
    numeric = [c for c in ("quantity", "unit", "paper", "experiment", "model", "difference",
                           "relative_difference", "opensim", "model_minus_opensim")
               if c in comparison]
    lines = [f"# Holzbaur et al. (2005) analyses on {label}", "", CITATION, "",
             "Moments are signed as the coordinates (flexion, abduction, internal rotation, "
             "pronation, ulnar deviation positive); 'model' is brachium on this model, 'paper' "
             "the paper's model, 'experiment' the data the paper compares with.", ""]
    if excluded:
        lines += [f"Muscles left out: {', '.join(excluded)} (OpenSim's values, if given, must "
                  "leave them out too: make its request from this model).", ""]
    lines += ["## Files", ""]
    lines += [f"- `{f.name}`" for f in files]
    lines += ["", "## Model vs paper", ""] + _table(comparison[numeric])
    notes = [f"- {q}: {n}" for q, n in zip(comparison.quantity, comparison.note, strict=True)
             if isinstance(n, str) and n]
    lines += ([""] + notes) if notes else []
    trend_columns = [c for c in ("claim", "holds", "evidence", "opensim_holds") if c in trends]
    lines += ["", "## The paper's qualitative findings (1 holds, 0 does not)", ""]
    lines += _table(trends[trend_columns])
    lines += ["", "## Muscle parameters against the paper's Table 1", ""] + _table1_lines(table1)
    lines += ["", "## Protocols", ""]
    lines += [f"- `{name}`: {p.description}; {p.sweep} {p.angles_deg[0]:g} to "
              f"{p.angles_deg[-1]:g} deg" for name, p in available.items()]
    if unavailable:
        lines += ["", "## Not available for this model", ""]
        lines += [f"- `{name}`: {reason}" for name, reason in unavailable.items()]
    lines += ["", "## Convergence", "", message, ""]
    return "\n".join(lines)


def _write_text_atomic(path: Path, text: str) -> Path:
    return write_atomic(path, lambda handle: handle.write(text))
