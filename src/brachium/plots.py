"""Figures: moment-arm and isometric-strength curves against a coordinate (degrees)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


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
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)
