"""``brachium ik``, ``brachium id`` and ``brachium forward``: the motion pipeline on files."""

from __future__ import annotations

from pathlib import Path

import typer

from ..errors import InputError, ModelError
from ..io.c3d import read_c3d
from ..io.storage import write_storage
from ..io.tables import write_csv_atomic
from ..io.trc import read_trc
from .main import MODEL_HELP, _load, app


def _fail(err: Exception):
    typer.echo(f"error: {err}", err=True)
    raise typer.Exit(2) from None


@app.command()
def ik(
    model: str = typer.Argument(..., help=MODEL_HELP),
    markers: Path = typer.Argument(..., help="Marker trajectories (.trc or .c3d)."),
    output: Path = typer.Option(Path("ik.mot"), help="Motion to write (.mot, degrees)."),
    weight: list[str] = typer.Option([], help="Marker weight, e.g. --weight r_acromion=2. "
                                     "Repeatable; others 1."),
):
    """Inverse kinematics: coordinates per frame from markers (weighted least squares), with
    per-frame RMS and largest marker error beside the motion (<output>_errors.csv).

    Example: brachium ik arm26.osim arm26_elbow_flex.trc --output arm26_ik.mot
    """
    from ..motion.inverse_kinematics import inverse_kinematics

    m = _load(model)
    try:
        weights = {k: float(v) for k, v in (w.split("=", 1) for w in weight)}
        table = read_c3d(markers).markers if markers.suffix.lower() == ".c3d" else read_trc(markers)
        result = inverse_kinematics(m, table, weights=weights)
    except (InputError, ModelError, ValueError) as err:
        _fail(err)
    errors = output.with_name(output.stem + "_errors.csv")
    typer.echo(f"wrote {result.to_mot(m, output)}")
    typer.echo(f"wrote {write_csv_atomic(result.errors.reset_index(), errors)}")
    typer.echo(f"marker RMS error: mean {1e3 * result.errors['rms'].mean():.2f} mm, largest "
               f"{1e3 * result.errors['max'].max():.2f} mm")


@app.command("id")
def inverse_dynamics_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    motion: Path = typer.Argument(..., help="Coordinates (.mot/.sto, degrees if it says so)."),
    output: Path = typer.Option(Path("id.sto"), help="Generalized forces to write (.sto)."),
    lowpass: float = typer.Option(6.0, help="Low-pass cutoff (Hz) as OpenSim filters; "
                                  "negative: no filter."),
    smoothing: str = typer.Option("opensim", help="'opensim' (its filter and quintic spline) "
                                  "or 'spline' (cubic smoothing spline, GCV)."),
):
    """Inverse dynamics: generalized forces per frame (N m, N) from a motion.

    Example: brachium id arm26.osim arm26_InverseKinematics.mot --lowpass 6 --output id.sto
    """
    from ..motion.inverse_dynamics import inverse_dynamics

    m = _load(model)
    try:
        forces = inverse_dynamics(m, motion, lowpass_hz=None if lowpass < 0 else lowpass,
                                  smoothing=smoothing)
    except (InputError, ModelError) as err:
        _fail(err)
    typer.echo(f"wrote {write_storage(forces, output)}")


@app.command()
def forward(
    model: str = typer.Argument(..., help=MODEL_HELP),
    controls: Path = typer.Argument(..., help="Excitations per muscle (.sto, columns named "
                                    "after the muscles; linear between samples)."),
    t_end: float = typer.Option(..., help="End time (s)."),
    t_start: float = typer.Option(None, help="Start time (s); default: the first control time."),
    step: float = typer.Option(0.01, help="Output interval (s)."),
    method: str = typer.Option("adams", help="adams or bdf (CVODES), or a SciPy solve_ivp "
                               "method (BDF, LSODA, RK45, ...; RK45 with --jit runs compiled)."),
    jit: bool = typer.Option(False, help="Compile the right-hand side to machine code (once; "
                             "cached)."),
    output: Path = typer.Option(Path("forward"), help="Folder for states.sto and muscles.sto."),
):
    """Muscle-driven forward simulation from excitations; initial fibre lengths by equilibrium.

    Example: brachium forward arm26.osim arm26_controls.sto --t-end 1.0 --output fwd
    """
    from ..io.storage import read_storage
    from ..motion.forward import simulate

    m = _load(model)
    try:
        table = read_storage(controls)
        start = float(table.index[0]) if t_start is None else t_start
        result = simulate(m, table, t_start=start, t_end=t_end, step=step, method=method,
                          jit=jit)
    except (InputError, ModelError) as err:
        _fail(err)
    typer.echo(f"wrote {result.to_sto(output / 'states.sto')}")
    typer.echo(f"wrote {write_storage(result.muscles, output / 'muscles.sto')}")
    if not result.success:
        typer.echo(f"warning: integration stopped early: {result.message}", err=True)
        raise typer.Exit(1)
