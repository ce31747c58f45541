"""Figures: moment-arm and isometric-strength curves against a coordinate (degrees), and
panels of curves, reference values and labelled points (the seed-002 report). Every figure is
written through a temporary file, so a crash never leaves half a PNG."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .io.atomic import write_binary_atomic  # noqa: E402


def _save(fig, path: str | Path) -> Path:
    """savefig through a temporary file in the same folder, then rename (atomic)."""
    path = Path(path)
    try:
        return write_binary_atomic(path, lambda tmp: fig.savefig(
            tmp, dpi=120, format=path.suffix.lstrip(".") or "png"))
    finally:
        plt.close(fig)


def plot_curves(x_deg: np.ndarray, curves: dict[str, np.ndarray], *, xlabel: str, ylabel: str,
                title: str, path: str | Path, emphasis: tuple[str, ...] = ()) -> Path:
    """One line per named curve; names in ``emphasis`` are drawn thick and dashed."""
    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    for name, values in curves.items():
        bold = name in emphasis
        ax.plot(x_deg, values, lw=2.5 if bold else 1.3, ls="--" if bold else "-", label=name)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set(xlabel=xlabel, ylabel=ylabel, title=title)
    ax.legend(fontsize=8, ncol=2)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_protocol_grid(results, path: str | Path, *, columns: int = 4) -> Path:
    """One panel per protocol: the maximum isometric moment and each contributing muscle."""
    rows = -(-len(results) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(3.6 * columns, 3.0 * rows),
                             constrained_layout=True, squeeze=False)
    for ax, result in zip(axes.flat, results, strict=False):
        p = result.protocol
        for j, name in enumerate(result.muscle_names):
            if np.any(result.muscle_moment[:, j] != 0):
                ax.plot(result.angles_deg, result.muscle_moment[:, j], lw=1.0, label=name)
        ax.plot(result.angles_deg, result.moment, "k", lw=2.2, label="total")
        fixed = ", ".join(f"{k} {v:g}°" for k, v in p.fixed_deg.items())
        ax.set(title=f"{p.name.replace('_', ' ')}\n({fixed})", xlabel=f"{p.sweep} (deg)",
               ylabel="moment (N m)")
        ax.title.set_fontsize(9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
    for ax in list(axes.flat)[len(results):]:
        ax.set_visible(False)
    return _save(fig, path)


def plot_ranges(names: list[str], low: np.ndarray, high: np.ndarray, *, limits: tuple[float, float],
                xlabel: str, title: str, path: str | Path) -> Path:
    """Horizontal bars from low to high per name, with the admissible limits dashed."""
    fig, ax = plt.subplots(figsize=(6.5, 0.45 * len(names) + 1.5), constrained_layout=True)
    y = np.arange(len(names))
    ax.barh(y, high - low, left=low, color="tab:blue", alpha=0.7)
    for limit in limits:
        ax.axvline(limit, color="tab:red", ls="--", lw=1)
    ax.set(yticks=y, yticklabels=names, xlabel=xlabel, title=title)
    ax.grid(alpha=0.3, axis="x")
    return _save(fig, path)


def plot_calibration(curves: dict, path: str | Path) -> Path:
    """Per protocol: measured torques (markers), the model before (dashed) and after the fit."""
    n = len(curves)
    columns = min(n, 4)
    rows = -(-n // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(3.8 * columns, 3.2 * rows),
                             constrained_layout=True, squeeze=False)
    for ax, (name, (angles, data, before, after)) in zip(axes.flat, curves.items(), strict=False):
        ax.plot(angles, data, "ko", ms=3, label="measured")
        ax.plot(angles, before, "--", color="tab:gray", label="before")
        ax.plot(angles, after, "-", color="tab:red", label="after")
        ax.set(title=name.replace("_", " "), xlabel="angle (deg)", ylabel="moment (N m)")
        ax.title.set_fontsize(9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    return _save(fig, path)


@dataclass
class Panel:
    """One axes: curves (label, x, y, matplotlib format such as "C0--"), shaded bands (label,
    x, low, high, colour), reference values (horizontal lines: label, value, colour, line
    style; vertical lines: label, value), and labelled points (label, x, y, marker format)."""

    title: str
    xlabel: str
    ylabel: str
    curves: list[tuple[str, np.ndarray, np.ndarray, str]] = field(default_factory=list)
    bands: list[tuple[str, np.ndarray, np.ndarray, np.ndarray, str]] = field(default_factory=list)
    hlines: list[tuple[str, float, str, str]] = field(default_factory=list)
    vlines: list[tuple[str, float]] = field(default_factory=list)
    points: list[tuple[str, float, float, str]] = field(default_factory=list)
    annotate_points: bool = False
    note: str = ""


def plot_panels(panels: list[Panel], path: str | Path, *, columns: int = 3,
                title: str = "") -> Path:
    """A grid of panels; reference lines dotted, points labelled in the legend or, with
    ``annotate_points``, beside each point (moment-arm scatter plots)."""
    columns = max(1, min(columns, len(panels)))
    rows = max(1, -(-len(panels) // columns))
    fig, axes = plt.subplots(rows, columns, figsize=(4.6 * columns, 3.7 * rows),
                             constrained_layout=True, squeeze=False)
    for ax, panel in zip(axes.flat, panels, strict=False):
        for label, x, low, high, colour in panel.bands:
            ax.fill_between(x, low, high, color=colour, alpha=0.25, lw=0, label=label)
        for label, x, y, fmt in panel.curves:
            ax.plot(x, y, fmt, lw=2.0, label=label)
        for label, y, colour, style in panel.hlines:
            ax.axhline(y, ls=style, lw=1.3, color=colour, label=label)
        for label, x in panel.vlines:
            ax.axvline(x, ls=":", lw=1.2, color="0.35", label=label)
        for label, x, y, fmt in panel.points:
            if panel.annotate_points:
                ax.plot(x, y, fmt, ms=5)
                ax.annotate(label, (x, y), textcoords="offset points", xytext=(3, 3), fontsize=7)
            else:
                ax.plot(x, y, fmt, ms=7, label=label)
        if panel.annotate_points:
            ax.axvline(0.0, color="0.6", lw=0.8)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set(title=panel.title, xlabel=panel.xlabel, ylabel=panel.ylabel)
        ax.title.set_fontsize(9)
        if panel.note:
            ax.text(0.5, 0.5, panel.note, transform=ax.transAxes, ha="center", va="center",
                    fontsize=8, wrap=True)
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6)
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    if title:
        fig.suptitle(title, fontsize=10)
    return _save(fig, path)
