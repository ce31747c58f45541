"""``brachium ik``, ``brachium id`` and ``brachium forward``: the motion pipeline on files."""

from __future__ import annotations

from pathlib import Path

import typer

from ..errors import InputError
from ..io.c3d import read_c3d
from ..io.storage import write_storage
from ..io.tables import write_csv_atomic
from ..io.trc import read_trc
from ..loading import load_model
from ..validation.paths import input_file, output_file, output_folder
from .errors import PARTIAL, command, parse_assignments
from .main import MODEL_HELP, OUTPUT, app

RANGE_HELP = ("Take frames beyond the coordinates' ranges as they are (by default a frame "
              "more than 1° or 1 mm outside is refused).")


def lowpass_option(default: str = "6") -> str:
    return typer.Option(default, help="Low-pass cut-off (Hz) of the coordinates, as OpenSim "
                        "filters them; 'none' for no filter.")


def parse_lowpass(text: str) -> float | None:
    """``--lowpass``: a number of hertz, or 'none' (negative numbers are refused)."""
    if text.strip().lower() == "none":
        return None
    try:
        return float(text)
    except ValueError:
        raise InputError(f"--lowpass '{text}': expected a cut-off in Hz or 'none'") from None


@command(app)
def ik(
    model: str = typer.Argument(..., help=MODEL_HELP),
    markers: Path = typer.Argument(..., help="Marker trajectories (.trc or .c3d)."),
    output: Path = typer.Option(Path("ik.mot"), *OUTPUT, help="Motion to write (.mot, degrees)."),
    weight: list[str] = typer.Option([], help="Marker weight, e.g. --weight r_acromion=2. "
                                     "Repeatable; others 1."),
):
    """Inverse kinematics: coordinates per frame from markers (weighted least squares), with
    per-frame RMS and largest marker error beside the motion (<output>_errors.csv).

    Example: brachium ik arm26.osim arm26_elbow_flex.trc --output arm26_ik.mot
    """
    from ..motion.inverse_kinematics import inverse_kinematics

    output = output_file(output)
    errors = output.with_name(output.stem + "_errors.csv")
    input_file(markers, "markers")
    m = load_model(model)
    weights = parse_assignments(weight, "--weight", "a number")
    table = read_c3d(markers).markers if markers.suffix.lower() == ".c3d" else read_trc(markers)
    result = inverse_kinematics(m, table, weights=weights)
    typer.echo(f"wrote {result.to_mot(m, output)}")
    typer.echo(f"wrote {write_csv_atomic(result.errors.reset_index(), errors)}")
    typer.echo(f"marker RMS error: mean {1e3 * result.errors['rms'].mean():.2f} mm, largest "
               f"{1e3 * result.errors['max'].max():.2f} mm")
    if not result.success:
        typer.echo(f"warning: {result.message}", err=True)
        raise typer.Exit(PARTIAL)


@command(app, "id")
def inverse_dynamics_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    motion: Path = typer.Argument(..., help="Coordinates (.mot/.sto, degrees if it says so)."),
    output: Path = typer.Option(Path("id.sto"), *OUTPUT, help="Generalized forces to write "
                                "(.sto)."),
    lowpass: str = lowpass_option(),
    smoothing: str = typer.Option("opensim", help="'opensim' (its filter and quintic spline) "
                                  "or 'spline' (cubic smoothing spline, GCV)."),
    allow_outside_range: bool = typer.Option(False, help=RANGE_HELP),
):
    """Inverse dynamics: generalized forces per frame (N m, N) from a motion.

    Example: brachium id arm26.osim arm26_InverseKinematics.mot --lowpass 6 --output id.sto
    """
    from ..motion.inverse_dynamics import inverse_dynamics

    output = output_file(output)
    input_file(motion, "motion")
    m = load_model(model)
    forces = inverse_dynamics(m, motion, lowpass_hz=parse_lowpass(lowpass), smoothing=smoothing,
                              check_range=not allow_outside_range)
    typer.echo(f"wrote {write_storage(forces, output)}")


@command(app)
def forward(
    model: str = typer.Argument(..., help=MODEL_HELP),
    controls: Path = typer.Argument(..., help="Excitations per muscle (.sto, columns named "
                                    "after the muscles, 0..1; linear between samples, covering "
                                    "the simulated span)."),
    t_end: float = typer.Option(..., help="End time (s)."),
    t_start: float = typer.Option(None, help="Start time (s); default: the first control time."),
    step: float = typer.Option(0.01, help="Output interval (s)."),
    method: str = typer.Option("adams", help="adams or bdf (CVODES), or a SciPy solve_ivp "
                               "method (BDF, LSODA, RK45, ...; RK45 with --jit runs compiled)."),
    jit: bool = typer.Option(None, "--jit/--no-jit", help="Compile the right-hand side to "
                             "machine code (once; cached) / keep the virtual machine; default: "
                             "compiled where the cache has it."),
    output: Path = typer.Option(Path("forward"), *OUTPUT, help="Folder for states.sto and "
                                "muscles.sto."),
):
    """Muscle-driven forward simulation from excitations; initial fibre lengths by equilibrium.

    Example: brachium forward arm26.osim arm26_controls.sto --t-end 1.0 --output fwd
    """
    from ..io.storage import read_storage
    from ..motion.forward import simulate

    output = output_folder(output)
    m = load_model(model)
    table = read_storage(input_file(controls, "controls"))
    if table.empty:
        raise InputError(f"{controls}: no rows of controls")
    start = float(table.index[0]) if t_start is None else t_start
    result = simulate(m, table, t_start=start, t_end=t_end, step=step, method=method, jit=jit)
    for path in result.write(output):
        typer.echo(f"wrote {path}")
    result.path_checks.warn()
    if not result.success:
        typer.echo(f"warning: integration stopped early: {result.message}", err=True)
        raise typer.Exit(PARTIAL)
