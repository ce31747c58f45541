"""``brachium demo``: the built-in elbow model end to end, offline, into one output folder.

Each step is a function ``step(context) -> list of written paths``; later work adds steps to
``STEPS``. The context holds the model, the output folder and results
earlier steps leave for the summary.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .analysis.geometry import lengths_and_moment_arms
from .analysis.protocols import run_protocol
from .builtin import PROTOCOLS
from .io.atomic import results_folder, write_atomic
from .io.tables import write_csv_atomic
from .loading import load_model
from .model import Model
from .plots import plot_curves, plot_protocol_grid, plot_ranges
from .validation.paths import output_folder

FIBER_LIMITS = (0.5, 1.5)


@dataclass
class DemoContext:
    """What the steps share: the model, the output folder, summary lines, protocol results."""

    model: Model
    output: Path
    summary: list[str] = field(default_factory=list)
    results: list = field(default_factory=list)


def _moment_arms(ctx: DemoContext) -> list[Path]:
    m, out = ctx.model, ctx.output
    written = []
    for sweep, fixed, about in (("elbow_flexion", {"pro_sup": 0.0}, "elbow_flexion"),
                                ("pro_sup", {"elbow_flexion": 90.0}, "pro_sup")):
        lo, hi = np.degrees(m.coordinate(sweep).range)
        angles = np.arange(np.ceil(lo), np.floor(hi) + 0.5, 1.0)
        q = np.tile([c.default_value for c in m.coordinates], (len(angles), 1))
        for name, value in fixed.items():
            q[:, m.coordinate_index(name)] = np.radians(value)
        q[:, m.coordinate_index(sweep)] = np.radians(angles)
        _, arms = lengths_and_moment_arms(m, q)
        mm = 1000 * arms[:, :, m.coordinate_index(about)]
        held = ", ".join(f"{k} {v:g}°" for k, v in fixed.items())
        table = pd.DataFrame({f"{sweep}_deg": angles, **{f"{n}_mm": mm[:, j]
                                                          for j, n in enumerate(m.muscle_names)}})
        written.append(write_csv_atomic(table, out / f"moment_arms_{about}.csv"))
        written.append(plot_curves(angles, dict(zip(m.muscle_names, mm.T, strict=True)),
                                   xlabel=f"{sweep} (deg)", ylabel=f"moment arm about {about} (mm)",
                                   title=f"EJC moment arms ({held})",
                                   path=out / f"moment_arms_{about}.png"))
        ranges = ", ".join(f"{n} {abs(mm[:, j]).min():.0f}-{abs(mm[:, j]).max():.0f}"
                           for j, n in enumerate(m.muscle_names))
        ctx.summary.append(f"moment arms about {about} (|mm|, {sweep} sweep): {ranges}")
    return written


def _protocols(ctx: DemoContext) -> list[Path]:
    results = [run_protocol(ctx.model, p) for p in PROTOCOLS["ejc"].values()]
    ctx.results = results
    table = pd.concat([r.to_dataframe() for r in results], ignore_index=True)
    written = [write_csv_atomic(table, ctx.output / "torque_angle_protocols.csv"),
               plot_protocol_grid(results, ctx.output / "torque_angle_protocols.png")]
    for r in results:
        k = int(np.argmax(np.abs(r.moment)))
        ctx.summary.append(f"{r.protocol.name}: peak {r.moment[k]:+.1f} N m at "
                           f"{r.protocol.sweep} {r.angles_deg[k]:g} deg")
    return written


def _fiber_lengths(ctx: DemoContext) -> list[Path]:
    lceN = np.vstack([r.normalized_fiber_length for r in ctx.results])
    names = ctx.model.muscle_names
    low, high = lceN.min(axis=0), lceN.max(axis=0)
    table = pd.DataFrame({"muscle": names, "min_normalized_fiber_length": low,
                          "max_normalized_fiber_length": high})
    ctx.summary.append("normalised fibre length over the protocols: " + ", ".join(
        f"{n} {a:.2f}-{b:.2f}" for n, a, b in zip(names, low, high, strict=True)))
    return [write_csv_atomic(table, ctx.output / "fiber_length_ranges.csv"),
            plot_ranges(names, low, high, limits=FIBER_LIMITS, xlabel="normalised fibre length",
                        title="EJC fibre lengths over the 8 protocols (activation 1)",
                        path=ctx.output / "fiber_length_ranges.png")]


def _ballistic(ctx: DemoContext) -> list[Path]:
    from .optimal_control.ballistic import ballistic

    solution, written = ballistic(ctx.model, ctx.output / "ballistic", nodes=BALLISTIC_NODES)
    ctx.summary.append(f"minimum-time ballistic movement (10° flexion, 50° supination -> 80° "
                       f"flexion, 40° pronation, {BALLISTIC_NODES} intervals): t_f = "
                       f"{solution.final_time:.3f} s, IPOPT {solution.status} in "
                       f"{solution.iterations} iterations")
    return written


BALLISTIC_NODES = 15
STEPS: list[tuple[str, Callable[[DemoContext], list[Path]]]] = [
    ("moment arms about both coordinates", _moment_arms),
    ("8 isometric torque-angle protocols", _protocols),
    ("normalised fibre-length ranges", _fiber_lengths),
    ("minimum-time ballistic movement (seed 000)", _ballistic),
]


def run_demo(output: str | Path, progress: Callable[[str], None] = print) -> Path:
    """Run every step on the built-in ``ejc`` model into ``output`` (written whole at the end,
    :func:`~brachium.io.atomic.results_folder`); returns the summary file's path."""
    output = output_folder(output)
    with results_folder(output) as staging:
        ctx = DemoContext(load_model("ejc"), staging)
        files = []
        for number, (label, step) in enumerate(STEPS, start=1):
            start = time.perf_counter()
            progress(f"[{number}/{len(STEPS)}] {label} ...")
            files += step(ctx)
            progress(f"      done in {time.perf_counter() - start:.1f} s")
        text = ["brachium demo: elbow joint complex (Gonzalez et al.), built-in model 'ejc'",
                f"coordinates: {', '.join(ctx.model.coordinate_names)}; muscles: "
                f"{', '.join(ctx.model.muscle_names)}", "", *ctx.summary, "", "files:",
                *[f"  {output / Path(f).relative_to(staging)}" for f in files]]
        write_atomic(staging / "summary.txt", lambda handle: handle.write("\n".join(text) + "\n"))
    return output / "summary.txt"
