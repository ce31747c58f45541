"""``brachium so``: static optimization and EMG-assisted load sharing on files."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import typer

from ..errors import BrachiumWarning, InputError
from ..loading import load_model
from ..validation.paths import input_file, output_folder
from .errors import PARTIAL, command
from .main import MODEL_HELP, OUTPUT, app
from .motion import RANGE_HELP, lowpass_option, parse_lowpass


@command(app, "so")
def static_optimization_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    motion: Path = typer.Argument(..., help="Coordinates (.mot/.sto, degrees if it says so)."),
    output: Path = typer.Option(Path("so"), *OUTPUT, help="Folder for the tables, figures and "
                                "summary."),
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
    lowpass: str = lowpass_option(),
    allow_outside_range: bool = typer.Option(False, help=RANGE_HELP),
):
    """Muscle forces per frame by static optimization (SLS) or, with --emg, EMG-assisted load
    sharing (EALS, written beside the SLS run for the figures).

    Example: brachium so arm26.osim arm26_ik.mot --cost activation --joint r_elbow --output so
    """
    from ..io.storage import read_storage
    from ..load_sharing import static_optimization

    output = output_folder(output)
    m = load_model(model)
    _check_joints(m, joint)
    options = dict(cost=cost, strength=strength, passive=passive, activation_floor=floor,
                   reserves=reserves, lowpass_hz=parse_lowpass(lowpass),
                   check_range=not allow_outside_range)
    if glenoid is not None:
        options.update(stability=_read_glenoid(glenoid), stability_mode=stability)
    table = read_storage(input_file(motion, "motion"))
    eps = epsilon if epsilon == "auto" else _epsilon(epsilon)
    emg_table = read_storage(input_file(emg, "--emg")) if emg is not None else None
    sd_table = read_storage(input_file(emg_sd, "--emg-sd")) if emg_sd is not None else None
    if sd_table is not None and emg_table is None:
        raise InputError("--emg-sd needs --emg (emg_sd needs emg: the standard deviation of "
                         "which EMG?)")
    with _Progress("frames") as tick:
        sls = static_optimization(m, table, progress=tick, **options)
    result, baseline = sls, None
    if emg_table is not None:
        with _Progress("frames (EALS)") as tick:
            result = static_optimization(m, table, emg=emg_table, epsilon=eps, progress=tick,
                                         emg_sd=sd_table, **options)
        baseline = sls
    written = result.write(output, baseline=baseline, joints=joint or None)
    typer.echo(f"wrote {len(written)} files to {output}")
    if result.epsilon is not None:
        typer.echo(f"epsilon: {result.epsilon:.4g}")
    for report in result.warnings:
        warnings.warn(str(report), BrachiumWarning, stacklevel=1)
    for report in result.failures:
        typer.echo(f"failed: {report}", err=True)
    if result.failures:
        raise typer.Exit(PARTIAL)


def _check_joints(model, joints: list[str]) -> None:
    names = [j.name for j in model.joints]
    unknown = [j for j in joints if j not in names]
    if unknown:
        raise InputError(f"--joint {unknown}: model '{model.name}' has joints {names}")


def _read_glenoid(path: Path):
    from ..load_sharing import Glenoid

    try:
        fields = json.loads(input_file(path, "--glenoid").read_text())
        return Glenoid(**fields)
    except (ValueError, TypeError) as err:
        raise InputError(f"--glenoid {path}: not a Glenoid description ({err}); expected JSON "
                         "with the fields of brachium.Glenoid") from None


def _epsilon(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise InputError(f"--epsilon '{text}': expected a number >= 0 or 'auto'") from None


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
