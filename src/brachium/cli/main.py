"""The ``brachium`` command: thin subcommands over the library (angles in degrees here).

Every subcommand runs through the one error path of ``cli/errors.py`` (one-line messages,
documented exit codes) and takes ``--output/-o`` for where its results go (``--out`` is kept as
a hidden alias)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import typer
from typer.core import TyperGroup

from .. import lengths_and_moment_arms, max_isometric_moment
from ..analysis.geometry import check_path_mode
from ..errors import InputError
from ..io.tables import read_postures, write_csv_atomic
from ..loading import load_model
from ..model import FunctionBasedPath, Model
from ..plots import plot_curves
from ..validation.paths import output_file, output_folder
from .errors import EXIT_CODES, command, parse_assignments

OUTPUT_ALIASES = {"--out": "--output"}
"""Old spellings of options, accepted and rewritten (hidden from --help)."""


class BrachiumGroup(TyperGroup):
    """The command group, rewriting the old option spellings (:data:`OUTPUT_ALIASES`)."""

    def parse_args(self, ctx, args):
        return super().parse_args(ctx, [_alias(a) for a in args])


def _alias(arg: str) -> str:
    name, sep, value = arg.partition("=")
    return OUTPUT_ALIASES.get(name, name) + sep + value if name in OUTPUT_ALIASES else arg


EPILOG = "Exit codes: " + "; ".join(f"{code} {what}" for code, what in EXIT_CODES.items()) + "."
app = typer.Typer(cls=BrachiumGroup, add_completion=False, no_args_is_help=True,
                  help="Musculoskeletal modelling of the upper limb.", epilog=EPILOG)

def _print_version(value: bool) -> None:
    if value:
        from .. import __version__

        typer.echo(f"brachium {__version__}")
        raise typer.Exit()


@app.callback()
def _main(version: bool = typer.Option(False, "--version", callback=_print_version,
                                       is_eager=True, help="Print the version and exit.")):
    pass


MODEL_HELP = "An OpenSim 4 .osim file, or the name of a built-in model."
SET_HELP = "Fix another coordinate, e.g. --set r_shoulder_elev=45 (degrees). Repeatable."
OUTPUT = ("--output", "-o")
MAX_SWEEP = 1_000_000     # postures a sweep may hold (a typo in --step must not hang)
MAX_NODES = 2_000         # collocation intervals of --nodes


def _sweep(model: Model, coordinate: str, start: float, stop: float, step: float,
           fixed: list[str]) -> np.ndarray:
    """Postures (N, C) in rad: ``coordinate`` from start to stop (deg), others at defaults/--set."""
    column = model.coordinate_index(coordinate)
    if not (np.isfinite(step) and step > 0):
        raise InputError(f"--step {step:g}: the sweep's step must be > 0 degrees")
    if not (np.isfinite(start) and np.isfinite(stop)):
        raise InputError("--from and --to must be finite numbers of degrees")
    if stop < start:
        raise InputError(f"--from {start:g} is after --to {stop:g}: a sweep runs from --from "
                         "up to --to (degrees)")
    count = int((stop - start) / step) + 1
    if count > MAX_SWEEP:
        raise InputError(f"--from {start:g} --to {stop:g} --step {step:g} makes {count:,} "
                         f"postures; at most {MAX_SWEEP:,} (is the step in degrees?)")
    q0 = np.array([c.default_value for c in model.coordinates])
    for name, value in parse_assignments(fixed, "--set").items():
        q0[model.coordinate_index(name)] = np.radians(value)
    values = np.arange(start, stop + step / 2, step)
    q = np.tile(q0, (len(values), 1))
    q[:, column] = np.radians(values)
    return q


def _postures(model, coordinate, start, stop, step, fixed, postures) -> np.ndarray:
    if postures is not None:
        return read_postures(model, postures)
    if coordinate is None:
        raise InputError("give --coordinate (a sweep) or --postures FILE.csv")
    return _sweep(model, coordinate, start, stop, step, fixed)


@command(app)
def info(model: str = typer.Argument(..., help=MODEL_HELP)):
    """Print a model's coordinates, muscles and wrap objects.

    Example: brachium info ../shared/reference/models/arm26.osim
    """
    m = load_model(model)
    typer.echo(f"model {m.name}  ({m.source or 'built-in'})")
    typer.echo(f"{len(m.bodies)} bodies, {len(m.joints)} joints, {len(m.coordinates)} coordinates, "
               f"{len(m.muscles)} muscles, {len(m.wrap_objects)} wrap objects")
    if m.disabled_forces:
        typer.echo(f"disabled (appliesForce=false): {', '.join(m.disabled_forces)}")
    for c in m.coordinates:
        lo, hi = np.degrees(c.range) if c.motion_type == "rotational" else c.range
        typer.echo(f"  coordinate {c.name:<20} {c.motion_type:<13} range {lo:8.2f} .. {hi:8.2f}")
    for mu in m.muscles:
        typer.echo(f"  muscle {mu.name:<12} F_o {mu.max_isometric_force:8.1f} N  "
                   f"l_o {mu.optimal_fiber_length:.4f} m  l_s {mu.tendon_slack_length:.4f} m  "
                   f"alpha_o {np.degrees(mu.pennation_angle_at_optimal):5.1f} deg  "
                   f"{_path_summary(mu.path)}")


PATHS_HELP = ("model: the model's paths as OpenSim wraps them (repaired where impossible); "
              "smooth: the shortest paths around the same surfaces.")


def _path_summary(path) -> str:
    if isinstance(path, FunctionBasedPath):
        return f"a polynomial of order {path.order} in {', '.join(path.coordinates)}"
    return f"{len(path.points)} points, {len(path.wraps)} wraps"


@command(app, "moment-arms")
def moment_arms_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    coordinate: str = typer.Option(None, help="Coordinate to sweep."),
    start: float = typer.Option(0.0, "--from", help="Sweep start (deg)."),
    stop: float = typer.Option(90.0, "--to", help="Sweep end (deg)."),
    step: float = typer.Option(5.0, help="Sweep step (deg)."),
    fixed: list[str] = typer.Option([], "--set", help=SET_HELP),
    postures: Path = typer.Option(None, help="CSV of postures (coordinate columns, deg)."),
    output: Path = typer.Option(Path("moment_arms.csv"), *OUTPUT, help="CSV to write."),
    plot: Path = typer.Option(None, help="PNG of moment arms about --coordinate."),
    check_surfaces: bool = typer.Option(False, help="Also flag (and repair) paths whose "
                                        "straight segments run through their own wrap "
                                        "surfaces, and flag stalled torus searches (slower)."),
    paths: str = typer.Option("model", help=PATHS_HELP),
):
    """Muscle-tendon lengths (m) and moment arms (mm) over a sweep or a postures file;
    impossible paths are repaired and listed in <output>_path_checks.csv.

    Example: brachium moment-arms arm26.osim --coordinate r_elbow_flex --from 0 --to 130
    --set r_shoulder_elev=45 --output ma.csv --plot ma.png
    """
    check_path_mode(paths)
    output, plot = output_file(output), plot and output_file(plot, "--plot")
    m = load_model(model)
    _has_muscles(m)
    q = _postures(m, coordinate, start, stop, step, fixed, postures)
    geometry = lengths_and_moment_arms(m, q, check_surfaces=check_surfaces, paths=paths)
    lengths, arms = geometry
    ok = geometry.checks.path_ok
    columns = {f"{c}_deg": np.degrees(q[:, i]) for i, c in enumerate(m.coordinate_names)}
    for j, name in enumerate(m.muscle_names):
        columns[f"{name}_length_m"] = lengths[:, j]
        columns[f"{name}_path_ok"] = ok[:, j]
        for i, c in enumerate(m.coordinate_names):
            columns[f"{name}_moment_arm_{c}_mm"] = 1000 * arms[:, j, i]
    typer.echo(f"wrote {write_csv_atomic(pd.DataFrame(columns), output)}")
    _write_path_checks(geometry.checks, output)
    if plot is not None and coordinate is not None:
        i = m.coordinate_index(coordinate)
        curves = {name: 1000 * arms[:, j, i] for j, name in enumerate(m.muscle_names)}
        plot_curves(np.degrees(q[:, i]), curves, xlabel=f"{coordinate} (deg)",
                    ylabel="moment arm (mm)", title=f"{m.name}: moment arms about {coordinate}",
                    path=plot)
        typer.echo(f"wrote {plot}")


@command(app)
def strength(
    model: str = typer.Argument(..., help=MODEL_HELP),
    coordinate: str = typer.Option(None, help="Coordinate the moments are about (and swept)."),
    protocol: str = typer.Option(None, help="A registered protocol instead of a sweep, e.g. "
                                 "elbow_flexion (seed 002) or flexion_supinated (seed 000); "
                                 "an unknown name lists those the model can run."),
    start: float = typer.Option(0.0, "--from", help="Sweep start (deg)."),
    stop: float = typer.Option(90.0, "--to", help="Sweep end (deg)."),
    step: float = typer.Option(5.0, help="Sweep step (deg)."),
    fixed: list[str] = typer.Option([], "--set", help=SET_HELP),
    postures: Path = typer.Option(None, help="CSV of postures instead of a sweep."),
    activation: float = typer.Option(1.0, help="Activation of every muscle."),
    output: Path = typer.Option(Path("strength.csv"), *OUTPUT, help="CSV to write."),
    plot: Path = typer.Option(None, help="PNG of the moment-angle curves."),
):
    """Maximum isometric moment-angle curves per muscle and for the two muscle groups
    (flexors / extensors, or positive / negative moment arm), fibres equilibrated at zero velocity;
    or one registered protocol (the moment of the muscles acting in its direction).

    Example: brachium strength arm26.osim --coordinate r_elbow_flex --from 0 --to 130
    --output strength.csv --plot strength.png

    Example: brachium strength MOBL_ARMS_41.osim --protocol wrist_flexion --output wf.csv
    """
    output, plot = output_file(output), plot and output_file(plot, "--plot")
    m = load_model(model)
    _has_muscles(m)
    if protocol is not None:
        _run_named_protocol(m, protocol, output, plot)
        return
    if coordinate is None:
        raise InputError("give --coordinate (a sweep) or --protocol NAME")
    q = _postures(m, coordinate, start, stop, step, fixed, postures)
    result = max_isometric_moment(m, q, coordinate, activations=activation)
    typer.echo(f"wrote {write_csv_atomic(result.to_dataframe(), output)}")
    _write_path_checks(result.path_checks, output)
    if plot is not None:
        i = m.coordinate_index(coordinate)
        curves = dict(zip(m.muscle_names, result.moment.T, strict=True))
        curves.update({f"{g} group": v for g, v in result.group_moment.items()})
        plot_curves(np.degrees(q[:, i]), curves, xlabel=f"{coordinate} (deg)",
                    ylabel="isometric moment (N m)", title=f"{m.name}: strength about {coordinate}",
                    path=plot, emphasis=tuple(f"{g} group" for g in result.group_moment))
        typer.echo(f"wrote {plot}")
    if not result.success:
        typer.echo(f"warning: {result.message}", err=True)
        raise typer.Exit(1)


def _write_path_checks(checks, output: Path) -> None:
    """Beside ``output``, ``<stem>_path_checks.csv``: one row per repaired or flagged
    (posture, muscle), header only where every path passed (each muscle with a row was
    printed as a warning). Written every time, so no earlier run's file is left to mislead."""
    table = checks.flags.rename(columns={"frame": "posture"})
    target = output.with_name(f"{output.stem}_path_checks.csv")
    typer.echo(f"wrote {write_csv_atomic(table, target)}")


def _run_named_protocol(m: Model, name: str, output: Path, plot: Path | None) -> None:
    from ..analysis.protocols import run_protocol
    from ..builtin import find_protocol

    result = run_protocol(m, find_protocol(m, name))
    p = result.protocol
    typer.echo(f"wrote {write_csv_atomic(result.to_dataframe(), output)}")
    _write_path_checks(result.path_checks, output)
    k = int(np.argmax(p.direction * result.moment))
    typer.echo(f"{p.name}: peak {result.moment[k]:+.2f} N m at {p.sweep} "
               f"{result.angles_deg[k]:g} deg")
    if plot is not None:
        curves = {n: result.muscle_moment[:, j] for j, n in enumerate(result.muscle_names)
                  if np.any(result.muscle_moment[:, j] != 0)}
        curves["total"] = result.moment
        plot_curves(result.angles_deg, curves, xlabel=f"{p.sweep} (deg)",
                    ylabel=f"moment about {p.coordinate} (N m)",
                    title=f"{m.name}: {p.name}", path=plot, emphasis=("total",))
        typer.echo(f"wrote {plot}")
    if not result.converged:
        typer.echo(f"warning: {p.name}: not every fibre equilibrated", err=True)
        raise typer.Exit(1)


REPORTS = {"holzbaur": "Holzbaur, Murray & Delp 2005 (seed 002): moment arms, isometric "
                       "strength shoulder to finger, joint coupling, model vs paper"}


@command(app)
def report(
    name: str = typer.Argument(..., help=f"Which report: {', '.join(REPORTS)}."),
    model: str = typer.Argument(..., help=MODEL_HELP),
    output: Path = typer.Option(Path("holzbaur-report"), *OUTPUT, help="Folder for the results."),
    opensim: Path = typer.Option(None, help="Folder written by bench/opensim_holzbaur_worker.py "
                                 "(OpenSim's values, added beside the model's)."),
    exclude: list[str] = typer.Option([], help="Leave a muscle out, e.g. ECU_post-surgery of "
                                      "wrist.osim (then make OpenSim's request without it "
                                      "too). Repeatable."),
    scapula_fixed: bool = typer.Option(False, help="Also shoulder moment arms with the girdle "
                                       "held (the paper's Fig. 2 method; a second compile)."),
):
    """A paper's analyses re-made on a model: CSV tables, figures and report.md in one folder.

    Example: brachium report holzbaur ../shared/reference/models/MOBL_ARMS_41.osim --output hz
    """
    if name not in REPORTS:
        raise InputError(f"unknown report '{name}'; available: "
                         + "; ".join(f"{k} ({v})" for k, v in REPORTS.items()))
    from ..analysis.holzbaur_report import OpenSimValues, write_holzbaur_report

    output = output_folder(output)
    m = load_model(model)
    values = None if opensim is None else OpenSimValues.read(opensim)
    result = write_holzbaur_report(m, output, opensim=values, exclude=exclude,
                                   scapula_fixed=scapula_fixed, progress=typer.echo)
    for path in result.files:
        typer.echo(f"wrote {path}")
    if result.unavailable:
        typer.echo(f"not available for this model (reasons in report.md): "
                   f"{', '.join(result.unavailable)}")
    if not result.success:
        typer.echo(f"warning: {result.message}", err=True)
        raise typer.Exit(1)


@command(app)
def demo(output: Path = typer.Option(Path("brachium-demo"), *OUTPUT,
                                     help="Folder for the results.")):
    """The built-in elbow joint complex: moment arms, the 8 isometric torque-angle protocols,
    fibre-length ranges and the minimum-time ballistic movement, as CSV, figures and a summary
    (offline, about a minute).

    Example: brachium demo --output demo-results
    """
    from ..demo import run_demo

    summary = run_demo(output, progress=typer.echo)
    typer.echo(summary.read_text())
    typer.echo(f"wrote {summary}")


@command(app)
def ballistic(
    model: str = typer.Argument("ejc", help=MODEL_HELP),
    output: Path = typer.Option(Path("ballistic"), *OUTPUT, help="Folder for the results."),
    start: list[str] = typer.Option([], help="Start coordinate in degrees, e.g. --start "
                                    "elbow_flexion=10 (repeatable; default: ejc's 10°, -50°)."),
    end: list[str] = typer.Option([], help="End coordinate in degrees (default: ejc's 80°, 40°)."),
    nodes: int = typer.Option(50, help="Collocation intervals."),
    tendons: str = typer.Option("rigid", help="'rigid' or 'compliant' (fibre lengths as "
                                "states, implicit force balance)."),
    free: str = typer.Option(None, help="Coordinates that move, comma separated: the others are "
                             "locked and only the muscles crossing these kept."),
    fit_order: int = typer.Option(None, help="Replace the paths by polynomials of this order "
                                  "fitted over the free coordinates (smooth for IPOPT)."),
    paths: str = typer.Option("model", help="With --fit-order, the paths fitted: " + PATHS_HELP),
):
    """Seed 000's minimum-time movement from rest to rest (direct collocation, IPOPT): states,
    excitations, activations, forces and the paper-style figure.

    Example: brachium ballistic ejc --start elbow_flexion=10 --start pro_sup=-50 --end
    elbow_flexion=80 --end pro_sup=40 --output ballistic

    Example: brachium ballistic MOBL_ARMS_41.osim --free elbow_flexion,pro_sup --fit-order 4
    --output ballistic-mobl
    """
    from ..optimal_control.ballistic import ballistic as run

    check_path_mode(paths)
    if tendons not in ("rigid", "compliant"):
        raise InputError(f"--tendons '{tendons}': expected 'rigid' or 'compliant'")
    if not 2 <= nodes <= MAX_NODES:
        raise InputError(f"--nodes {nodes}: between 2 and {MAX_NODES} collocation intervals")
    output = output_folder(output)
    m = load_model(model)
    parse = lambda items, option: {k: float(np.radians(v)) for k, v in  # noqa: E731
                                   parse_assignments(items, option).items()} or None
    solution, written = run(m, output, start=parse(start, "--start"), end=parse(end, "--end"),
                            nodes=nodes, muscle_dynamics=tendons,
                            free=[s.strip() for s in free.split(",")] if free else None,
                            fit_order=fit_order, paths=paths)
    typer.echo(f"IPOPT: {solution.status}, {solution.iterations} iterations; t_f = "
               f"{solution.final_time:.4f} s")
    if solution.path_checks is not None:
        solution.path_checks.warn()
    typer.echo(f"wrote {len(written)} files to {output}")
    if not solution.success:
        typer.echo(f"failed: {solution.violations}", err=True)
        raise typer.Exit(1)


@command(app)
def reach(
    model: str = typer.Argument(..., help=MODEL_HELP),
    task: str = typer.Argument("flexion", help="'flexion' or 'abduction' to 90°."),
    output: Path = typer.Option(Path("reach"), *OUTPUT, help="Folder for the results."),
    duration: float = typer.Option(1.0, help="Movement time (s)."),
    nodes: int = typer.Option(20, help="Collocation intervals."),
    cone: bool = typer.Option(True, help="Keep the glenohumeral reaction inside the glenoid's "
                              "stability cone at every node."),
    fit_order: int = typer.Option(4, help="Order of the polynomials fitted to the paths and "
                                  "lines of action over the task's postures."),
    paths: str = typer.Option("model", help="The paths fitted: " + PATHS_HELP),
):
    """Seed 001's tasks as optimal control on MoBL-ARMS: the arm raised from rest at the side to
    rest at 90° of flexion or abduction with the least effort, the shoulder and the elbow free,
    optionally with the glenohumeral stability cone held at every node; states, excitations,
    forces, the reaction and stability ratio per node, and a figure.

    Example: brachium reach MOBL_ARMS_41.osim abduction --output reach-abduction
    """
    from ..optimal_control.reaching import TASKS, reaching, write_reaching

    check_path_mode(paths)
    if task not in TASKS:
        raise InputError(f"task '{task}': expected one of {sorted(TASKS)}")
    if not 2 <= nodes <= MAX_NODES:
        raise InputError(f"--nodes {nodes}: between 2 and {MAX_NODES} collocation intervals")
    output = output_folder(output)
    result = reaching(load_model(model), task, duration=duration, nodes=nodes, cone=cone,
                      fit_order=fit_order, paths=paths)
    solution = result.solution
    written = write_reaching(result, output)
    typer.echo(f"IPOPT: {solution.status}, {solution.iterations} iterations; effort "
               f"{solution.objective:.4g}; least stability ratio "
               f"{result.minimum_stability_ratio:.3f}")
    typer.echo(f"wrote {len(written)} files to {output}")
    if not solution.success:
        typer.echo(f"failed: {solution.violations}", err=True)
        raise typer.Exit(1)


@command(app)
def calibrate(
    model: str = typer.Argument(..., help=MODEL_HELP),
    data: Path = typer.Argument(..., help="CSV: protocol, angle_deg, torque_Nm."),
    muscles: str = typer.Option(..., help="Muscles to fit, comma separated."),
    force: str = typer.Option("proportional", help="'proportional' (one F_o factor) or 'free'."),
    bounds: float = typer.Option(0.5, help="Each parameter stays within (1 ± bounds) x initial."),
    output: Path = typer.Option(Path("calibration"), *OUTPUT, help="Folder for the results."),
):
    """Fit optimal fibre length, tendon slack length and peak isometric force of chosen muscles
    to measured isometric torque-angle curves (protocols: built-in names such as
    flexion_supinated for ejc, or 'coordinate+@other=deg').

    Example: brachium calibrate ejc torques.csv --muscles BIC,BRA,BRD,PRT --output fit
    """
    from ..analysis.calibration import calibrate as fit
    from ..analysis.calibration import read_torque_curves
    from ..builtin import protocols_for

    output = output_folder(output)
    m = load_model(model)
    curves = read_torque_curves(data, m, protocols_for(m))
    result = fit(m, curves, [s.strip() for s in muscles.split(",")], force=force, bounds=bounds)
    written = result.write(output)
    typer.echo(result.errors.to_string(index=False))
    lo, hi = result.fiber_length_range
    typer.echo(f"fitted muscles' normalised fibre length: {lo:.3f} .. {hi:.3f}")
    for path in written:
        typer.echo(f"wrote {path}")
    if not result.success:
        typer.echo(f"warning: {result.message}", err=True)
        raise typer.Exit(1)


@command(app, "fit-paths")
def fit_paths_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    order: int = typer.Option(4, help="Polynomial order: the largest sum of exponents in a term."),
    samples: int = typer.Option(2000, help="Random postures fitted, within the coordinates' "
                                "ranges."),
    postures: Path = typer.Option(None, help="CSV of postures to fit instead (coordinate "
                                  "columns, deg)."),
    motion: Path = typer.Option(None, help="A motion (.mot/.sto) to fit around instead: "
                                "postures drawn near its frames, within --spread."),
    spread: float = typer.Option(10.0, help="How far (deg) around the motion's frames."),
    seed: int = typer.Option(0, help="Seed of the random postures."),
    paths: str = typer.Option("model", help=PATHS_HELP),
    output: Path = typer.Option(Path("path-fit"), *OUTPUT, help="Folder for the results."),
):
    """Fit every muscle's path with a polynomial of the coordinates it crosses (its length and,
    as its derivative, its moment arms); write the fit (fit.json), its errors at postures not
    fitted (errors.csv) and, for an .osim model, the model with OpenSim FunctionBasedPaths
    (<name>_fitted.osim), which OpenSim and Moco load.

    Example: brachium fit-paths arm26.osim --order 5 --output fit
    """
    from ..analysis.path_fit import fit_paths

    check_path_mode(paths)
    output = output_folder(output)
    m = load_model(model)
    _has_muscles(m)
    given = None if postures is None else read_postures(m, postures)
    fit = fit_paths(m, order=order, samples=samples, postures=given, motion=motion,
                    spread=float(np.radians(spread)), seed=seed, paths=paths)
    written = fit.write(output)
    written.append(fit.save(output / "fit.json"))
    if m.source.endswith(".osim"):
        written.append(fit.write_osim(m, m.source, output / f"{Path(m.source).stem}_fitted.osim"))
    typer.echo(fit.errors.round(4).to_string(index=False))
    for path in written:
        typer.echo(f"wrote {path}")


def _has_muscles(model: Model) -> None:
    if not model.muscles:
        raise InputError(f"model '{model.name}' has no muscles"
                         + (f" (disabled: {list(model.disabled_forces)})"
                            if model.disabled_forces else ""))


from . import cache as _cache  # noqa: E402,F401  (registers cache info|clear|warm)
from . import emg as _emg  # noqa: E402,F401  (registers emg process)
from . import load_sharing as _load_sharing  # noqa: E402,F401  (registers so)
from . import motion as _motion  # noqa: E402,F401  (registers ik, id, forward)
from . import opensim_compat as _opensim_compat  # noqa: E402,F401  (registers opensim-compat)
