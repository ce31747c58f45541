"""``brachium emg process``: raw EMG files → normalised EMG (``.sto``) on the motion's frames."""

from __future__ import annotations

from pathlib import Path

import typer

from ..errors import InputError
from ..io.c3d import read_c3d
from ..io.storage import read_storage, write_storage
from ..validation.paths import input_file, output_file
from .errors import command
from .main import OUTPUT, BrachiumGroup, app

emg_app = typer.Typer(cls=BrachiumGroup, no_args_is_help=True, help="EMG processing.")
app.add_typer(emg_app, name="emg")


def _read(path: Path, what: str):
    path = input_file(path, what)
    return read_c3d(path).analogs if path.suffix.lower() == ".c3d" else read_storage(path)


@command(emg_app)
def process(
    raw: Path = typer.Argument(..., help="Raw EMG: .sto/.mot (time + one column per channel) "
                               "or .c3d (its analogs)."),
    pipeline: str = typer.Option("seed001", help="seed001 (high-pass 20 Hz, rectify, 6 Hz "
                                 "envelope) or seed000 (band-pass 20-200 Hz, rectify)."),
    mvc: list[Path] = typer.Option([], help="MVC trial (same formats); repeatable. Without "
                                   "it, each channel is normalised to its own maximum."),
    delay: float = typer.Option(0.0, help="Electromechanical delay (s)."),
    motion: Path = typer.Option(None, help="Resample onto this motion's frames (.mot/.sto)."),
    channels: str = typer.Option(None, help="Comma-separated channels to keep (default all)."),
    output: Path = typer.Option(Path("emg.sto"), *OUTPUT, help="Normalised EMG to write "
                                "(.sto)."),
):
    """Band-pass/high-pass, full-wave rectification, linear envelope and normalisation (to MVC
    or the maximum), zero-lag; optional delay and resampling.

    Example: brachium emg process trial.c3d --mvc mvc1.c3d --mvc mvc2.c3d --motion ik.mot
    """
    from .. import emg

    output = output_file(output)
    if pipeline not in emg.PIPELINES:
        raise InputError(f"pipeline '{pipeline}': expected one of {list(emg.PIPELINES)}")
    table = _read(raw, "raw EMG")
    if channels:
        table = _channels(table, [c.strip() for c in channels.split(",")], raw)
    trials = [_channels(_read(p, "MVC trial"), list(table.columns), p) for p in mvc]
    scale = emg.mvc_values(trials, pipeline) if mvc else None
    frames = read_storage(input_file(motion, "--motion")).index.to_numpy(float) if motion else None
    result = emg.process_emg(table, pipeline=pipeline, mvc=scale, delay=delay, times=frames)
    typer.echo(f"wrote {write_storage(result, output, name='emg')}")


def _channels(table, names: list[str], path: Path):
    """The columns ``names`` of a file's table; an error naming the file and what it lacks."""
    missing = [c for c in names if c not in table.columns]
    if missing:
        raise InputError(f"{path}: no channel(s) {missing} (it has {list(table.columns)})")
    return table[names]
