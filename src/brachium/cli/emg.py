"""``brachium emg process``: raw EMG files → normalised EMG (``.sto``) on the motion's frames."""

from __future__ import annotations

from pathlib import Path

import typer

from ..errors import InputError
from ..io.c3d import read_c3d
from ..io.storage import read_storage, write_storage
from .main import app

emg_app = typer.Typer(no_args_is_help=True, help="EMG processing.")
app.add_typer(emg_app, name="emg")


def _read(path: Path):
    return read_c3d(path).analogs if path.suffix.lower() == ".c3d" else read_storage(path)


@emg_app.command()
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
    output: Path = typer.Option(Path("emg.sto"), help="Normalised EMG to write (.sto)."),
):
    """Band-pass/high-pass, full-wave rectification, linear envelope and normalisation (to MVC
    or the maximum), zero-lag; optional delay and resampling.

    Example: brachium emg process trial.c3d --mvc mvc1.c3d --mvc mvc2.c3d --motion ik.mot
    """
    from .. import emg

    try:
        if pipeline not in emg.PIPELINES:
            raise InputError(f"pipeline '{pipeline}': expected one of {list(emg.PIPELINES)}")
        table = _read(raw)
        if channels:
            names = [c.strip() for c in channels.split(",")]
            missing = [c for c in names if c not in table.columns]
            if missing:
                raise InputError(f"{raw}: no channel(s) {missing} (has {list(table.columns)})")
            table = table[names]
        scale = emg.mvc_values([_read(p)[table.columns] for p in mvc], pipeline) if mvc else None
        frames = read_storage(motion).index.to_numpy(float) if motion else None
        result = emg.process_emg(table, pipeline=pipeline, mvc=scale, delay=delay, times=frames)
    except (InputError, KeyError) as err:
        typer.echo(f"error: {err}", err=True)
        raise typer.Exit(2) from None
    typer.echo(f"wrote {write_storage(result, output, name='emg')}")
