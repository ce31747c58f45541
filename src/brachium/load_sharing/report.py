"""Files and figures of a load-sharing run (``brachium so``), all written atomically.

Tables (``.sto`` for OpenSim, ``.csv`` beside): forces, activations, residuals, inverse
dynamics, EMG-driven forces, joint reactions, stability ratio; ``diagnostics.csv`` (failed
frames and warnings, by frame and time) and ``summary.json`` (ε, counts, largest residual).
Figures after seed 001: muscle forces SLS vs EALS with ±1 SD bands, joint reaction magnitude,
stability ratio.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from ..io.atomic import results_folder, write_atomic
from ..io.storage import write_storage
from ..io.tables import write_csv_atomic
from ..model import Model
from ..plots import Panel, plot_panels
from ..validation.paths import output_folder
from .static_optimization import StaticOptimizationResult


def write_load_sharing(result: StaticOptimizationResult, model: Model, out: str | Path, *,
                       baseline: StaticOptimizationResult | None = None,
                       joints: list[str] | None = None) -> list[Path]:
    """Write ``result`` (and, for the figures, an SLS ``baseline``) into folder ``out``, all
    or nothing (a temporary folder published at the end)."""
    folder = output_folder(out)
    with results_folder(folder) as staging:
        written = _write_all(result, model, staging, baseline, joints)
    return [folder / path.relative_to(staging) for path in written]


def _write_all(result, model, out: Path, baseline, joints) -> list[Path]:
    written = []

    def table(frame: pd.DataFrame, name: str):
        written.append(write_storage(frame, out / f"{name}.sto", name=name, in_degrees=False))
        written.append(write_csv_atomic(frame.reset_index(), out / f"{name}.csv"))

    for name, frame in result.tables().items():
        table(frame, name)
    if joints:
        table(result.joint_reactions(model, joints), "joint_reactions")
    reports = [("failure", r) for r in result.failures] + [("warning", r) for r in result.warnings]
    diagnostics = pd.DataFrame([(kind, r.frame, r.time, r.message) for kind, r in reports],
                               columns=["kind", "frame", "time", "message"])
    written.append(write_csv_atomic(diagnostics, out / "diagnostics.csv"))
    text = json.dumps(_summary(result), indent=2)
    written.append(write_atomic(out / "summary.json", lambda handle: handle.write(text)))
    written += _figures(result, model, out, baseline, joints)
    return written


def _summary(result: StaticOptimizationResult) -> dict:
    residual = np.abs(result.residuals.to_numpy())
    return {"success": result.success, "message": result.message,
            "frames": len(result.forces), "solved": int(result.solved.sum()),
            "failed_frames": [r.frame for r in result.failures],
            "epsilon": result.epsilon,
            "largest_residual": float(np.nanmax(residual)) if np.isfinite(residual).any() else None,
            "cost": result.problem.cost}


def _figures(result, model, out, baseline, joints) -> list[Path]:
    t = result.forces.index.to_numpy()
    muscles = model.muscle_names
    panels = []
    for name in muscles:
        panel = Panel(name, "time (s)", "force (N)")
        if baseline is not None:
            panel.curves.append(("SLS", t, baseline.forces[name].to_numpy(), "C0-"))
        label = "EALS" if result.epsilon is not None else "SO"
        panel.curves.append((label, t, result.forces[name].to_numpy(), "C3-"))
        if result.sensitivity:
            f = result.forces[name].to_numpy()
            up, down = result.sensitivity["plus"][name], result.sensitivity["minus"][name]
            panel.bands.append(("±1 SD EMG", t, f + np.minimum(up, down),
                                f + np.maximum(up, down), "C3"))
        if result.emg_forces is not None and name in result.emg_forces:
            panel.curves.append(("F EMG", t, result.emg_forces[name].to_numpy(), "k:"))
        panels.append(panel)
    title = "muscle forces" + (f" (ε = {result.epsilon:.4g})" if result.epsilon is not None else "")
    paths = [plot_panels(panels, out / "forces.png", columns=4, title=title)]
    if joints:
        paths.append(plot_panels([_reaction_panel(result, baseline, model, j) for j in joints],
                                 out / "joint_reactions.png", columns=min(3, len(joints)),
                                 title="joint reaction force"))
    if result.stability_ratio is not None:
        panel = Panel("stability ratio", "time (s)", "SR")
        panel.curves.append(("SR", t, result.stability_ratio.to_numpy(), "C3-"))
        if result.sensitivity:
            sr = result.stability_ratio.to_numpy()
            ends = [sr + d.to_numpy() for d in result.stability_sensitivity(model).values()]
            panel.bands.append(("±1 SD EMG", t, np.minimum(*ends), np.maximum(*ends), "C3"))
        panel.hlines.append(("rim", 0.0, "0.3", ":"))
        paths.append(plot_panels([panel], out / "stability_ratio.png", columns=1))
    return paths


def _reaction_panel(result, baseline, model, joint) -> Panel:
    panel = Panel(joint, "time (s)", "|F| (N)")
    for label, run, fmt in (("SLS", baseline, "C0-"), ("EALS" if result.epsilon is not None
                                                         else "SO", result, "C3-")):
        if run is None:
            continue
        loads = run.joint_reactions(model, [joint])
        t, size = loads.index.to_numpy(), _magnitude(loads)
        panel.curves.append((label, t, size, fmt))
        if run is result and result.sensitivity:
            ends = [_magnitude(loads + d) for d in result.reaction_sensitivity(model, [joint]).values()]
            panel.bands.append(("±1 SD EMG", t, np.minimum(*ends), np.maximum(*ends), "C3"))
    return panel


def _magnitude(loads: pd.DataFrame) -> np.ndarray:
    return np.linalg.norm(loads[[c for c in loads.columns if c[-2:] in ("fx", "fy", "fz")]]
                          .to_numpy(), axis=1)
