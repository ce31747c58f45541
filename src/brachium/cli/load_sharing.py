"""``brachium so``: static optimization and EMG-assisted load sharing on files."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from ..errors import InputError, ModelError
from .main import MODEL_HELP, _load, app


@app.command("so")
def static_optimization_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    motion: Path = typer.Argument(..., help="Coordinates (.mot/.sto, degrees if it says so)."),
    out: Path = typer.Option(Path("so"), help="Folder for the tables, figures and summary."),
    emg: Path = typer.Option(None, help="Normalised EMG (.sto, a column per muscle, 0..1): "
                             "EMG-assisted load sharing."),
    emg_sd: Path = typer.Option(None, help="Its standard deviation over trials (.sto): "
                                "sensitivity bands."),
    epsilon: str = typer.Option("auto", help="EMG tolerance ε, or 'auto' (the smallest that "
                                "keeps every frame feasible)."),
    cost: str = typer.Option("stress", help="'stress' (seed 001: Σ (f/PCSA)²) or "
                             "'activation' (OpenSim: Σ a², a·strength)."),
    strength: str = typer.Option(None, help="'max_isometric' or 'rigid_tendon' (force-length-"
                                 "velocity at full activation); default by cost."),
    passive: bool = typer.Option(False, help="Add the passive fibre forces."),
    floor: float = typer.Option(None, help="Lower bound of activation (default: each muscle's "
                                "minimum activation for cost=activation, 0 for stress)."),
    reserves: float = typer.Option(None, help="A reserve actuator of this optimal force on "
                                   "every free coordinate."),
    joint: list[str] = typer.Option([], help="Joint whose reaction load to write. Repeatable."),
    glenoid: Path = typer.Option(None, help="Glenoid (JSON with the fields of "
                                 "brachium.Glenoid): stability cone and ratio."),
    stability: str = typer.Option("hard", help="With --glenoid: hard, soft or report."),
    lowpass: float = typer.Option(6.0, help="Low-pass cutoff (Hz) of the coordinates; "
                                  "negative: none."),
):
    """Muscle forces per frame by static optimization (SLS) or, with --emg, EMG-assisted load
    sharing (EALS, written beside the SLS run for the figures).

    Example: brachium so arm26.osim arm26_ik.mot --cost activation --joint r_elbow --out so
    """
    from ..io.storage import read_storage
    from ..load_sharing import Glenoid, static_optimization
    from ..load_sharing.report import write_load_sharing

    m = _load(model)
    try:
        options = dict(cost=cost, strength=strength, passive=passive, activation_floor=floor,
                       reserves=reserves, lowpass_hz=None if lowpass < 0 else lowpass)
        if glenoid is not None:
            options.update(stability=Glenoid(**json.loads(glenoid.read_text())),
                           stability_mode=stability)
        table = read_storage(motion)
        with _Progress("frames") as tick:
            sls = static_optimization(m, table, progress=tick, **options)
        result, baseline = sls, None
        if emg is not None:
            eps = epsilon if epsilon == "auto" else float(epsilon)
            with _Progress("frames (EALS)") as tick:
                result = static_optimization(
                    m, table, emg=read_storage(emg), epsilon=eps, progress=tick,
                    emg_sd=read_storage(emg_sd) if emg_sd else None, **options)
            baseline = sls
        written = write_load_sharing(result, m, out, baseline=baseline, joints=joint or None)
    except (InputError, ModelError, ValueError, TypeError) as err:
        typer.echo(f"error: {err}", err=True)
        raise typer.Exit(2) from None
    typer.echo(f"wrote {len(written)} files to {out}")
    if result.epsilon is not None:
        typer.echo(f"epsilon: {result.epsilon:.4g}")
    for report in result.warnings[:5]:
        typer.echo(f"warning: {report}", err=True)
    for report in result.failures:
        typer.echo(f"failed: {report}", err=True)
    if result.failures:
        raise typer.Exit(1)


class _Progress:
    """A rich progress bar over frames (on stderr), fed by static_optimization's callback."""

    def __init__(self, label: str):
        from rich.progress import Progress

        self.bar = Progress(transient=True)
        self.label = label
        self.task = None

    def __enter__(self):
        self.bar.start()
        return self.tick

    def tick(self, done: int, total: int):
        if self.task is None:
            self.task = self.bar.add_task(self.label, total=total)
        self.bar.update(self.task, completed=done)

    def __exit__(self, *exc):
        self.bar.stop()
