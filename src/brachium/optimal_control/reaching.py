"""Seed 001's tasks as optimal control: the arm raised from rest at the side to rest at 90°
of flexion or abduction in a given time, with the least effort ∫ Σ e² dt, the shoulder and the
elbow free, optionally with the glenohumeral reaction held inside the glenoid's stability cone at
every node (:mod:`.stability`). The start is at rest with seed 000's rest activations (the least
squared stresses that hold the arm against gravity, :func:`.rest_state.rest_state`, inside the
cone where it is imposed): left free, they would be effort the objective does not count.

The model is reduced to the free coordinates (:func:`.reduced.with_free_coordinates`), and its
paths and the crossing muscles' lines of action are fitted by polynomials over the box the task
spans (each free coordinate between its start and end values, widened by ``margin``, within its
range); the coordinates are bounded to that box, so the fits are never used outside it. Muscles
are De Groote-Fregly muscles with rigid tendons.

Coordinates and signs are MoBL-ARMS's (Holzbaur et al. 2005): ``elv_angle`` the plane of
elevation (0° abduction, 90° flexion), ``shoulder_elv`` the elevation.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from ..analysis.path_fit import PathFit, fit_paths
from ..dynamics import free_coordinates
from ..errors import BrachiumWarning, InputError
from ..io.atomic import results_folder
from ..io.tables import write_csv_atomic
from ..load_sharing.stability import Glenoid
from ..model import Model
from ..muscle.pennation import fiber_length_from_projection
from ..muscle.replace import degroote_muscles
from ..validation.paths import output_folder
from ..validation.units import coordinate_value
from .problem import FIBER_LENGTH_RANGE, OptimalControlProblem
from .reduced import with_fitted_paths, with_free_coordinates
from .rest_state import rest_state
from .solution import Solution
from .stability import (
    LineOfAction,
    fit_lines_of_action,
    stability_along,
    stability_constraint,
    static_cone_rows,
)
from .transcription import solve

FREE = ("elv_angle", "shoulder_elv", "shoulder_rot", "elbow_flexion")
"""MoBL-ARMS's shoulder and elbow coordinates."""
AT_SIDE = {"shoulder_elv": 0.0, "shoulder_rot": 0.0, "elbow_flexion": math.radians(10.0)}
TASKS = {"flexion": {"elv_angle": math.radians(90.0), "shoulder_elv": math.radians(90.0)},
         "abduction": {"elv_angle": 0.0, "shoulder_elv": math.radians(60.0)}}
"""The end postures of seed 001's two tasks (the start: the arm at the side, ``AT_SIDE``, in
the task's plane); coordinates not named keep their start values. Abduction ends at 60°:
MoBL-ARMS's muscles cannot hold coronal abduction at rest from about 65° (the rest state's QP
is infeasible at 70°, 75° and 90° with the model's own paths, without the cone)."""
IPOPT_REACHING = {"ipopt.limited_memory_max_history": 30}
"""Over the defaults: a longer quasi-Newton memory (flexion on 20 nodes: 108 iterations to
Solve_Succeeded, where the default 6 stalls at "acceptable" after 132)."""


@dataclass(frozen=True)
class Reaching:
    """A solved reaching task: the optimal control ``solution``, the path fit, the lines of
    action fitted at the ``glenoid``, and per node the glenohumeral reaction and stability
    ratio (``stability``: columns fx, fy, fz (N, scapula frame), compression (N),
    stability_ratio), computed whether or not the ``cone`` was imposed."""

    solution: Solution
    fit: PathFit
    lines: tuple[LineOfAction, ...]
    stability: pd.DataFrame
    cone: bool
    glenoid: Glenoid

    @property
    def minimum_stability_ratio(self) -> float:
        return float(self.stability["stability_ratio"].min())


def reaching(model: Model, task: str | dict, *, duration: float = 1.0, nodes: int = 20,
             cone: bool = True, glenoid: Glenoid | None = None, start: dict | None = None,
             free: tuple[str, ...] = FREE, fit_order: int = 4, samples: int = 600,
             margin: float = math.radians(15.0), options: dict | None = None,
             paths: str = "model") -> Reaching:
    """Raise the arm of ``model`` (MoBL-ARMS) from rest at ``start`` to rest at ``task`` ("flexion",
    "abduction" or coordinates by name, rad) in ``duration`` s with the least effort, on
    ``nodes`` intervals; ``cone``: the glenohumeral reaction kept inside ``glenoid``'s cone
    (default :meth:`Glenoid.from_tubercles`) at every node; ``paths``: the muscle paths fitted
    are the model's, or (``"smooth"``) the smooth ones (:func:`brachium.fit_paths`)."""
    end = dict(TASKS[task]) if isinstance(task, str) and task in TASKS else task
    if not isinstance(end, dict):
        raise InputError(f"task '{task}': expected one of {sorted(TASKS)} or coordinates")
    if not duration > 0 or nodes < 2:
        raise InputError(f"duration must be > 0 s and nodes >= 2, got {duration}, {nodes}")
    glenoid = glenoid or Glenoid.from_tubercles(model)
    reduced = with_free_coordinates(model, list(free))
    begin = {**{c: reduced.coordinate(c).default_value for c in free},
             **{c: v for c, v in AT_SIDE.items() if c in free},
             **{c: v for c, v in end.items() if c == "elv_angle"}, **(start or {})}
    end = {**begin, **end}
    box = _task_box(reduced, free, begin, end, margin)
    postures = _box_postures(reduced, box, samples, corners=(begin, end))
    box = {c: (float(postures[:, reduced.coordinate_index(c)].min()),     # what the fits cover
               float(postures[:, reduced.coordinate_index(c)].max())) for c in free}
    fit = fit_paths(reduced, order=fit_order, postures=postures, paths=paths)
    reduced = _within_curves(reduced, fit, postures)
    lines = fit_lines_of_action(reduced, glenoid.joint, postures, fit_order)
    ocp_model = degroote_muscles(with_fitted_paths(reduced, fit))
    problem = _problem(ocp_model, glenoid if cone else None, lines, begin, end, box,
                       duration, nodes)
    options = {**IPOPT_REACHING, **(options or {})}
    coarse = solve(replace(problem, nodes=max(nodes // 4, 5), scheme="trapezoidal"),
                   options=options)
    solution = solve(problem, coarse if coarse.success else None, options)
    table = stability_along(ocp_model, glenoid, lines, solution.states, solution.controls)
    return Reaching(solution, fit, lines, table, cone, glenoid)


def _problem(model: Model, glenoid: Glenoid | None, lines, begin: dict, end: dict, box: dict,
             duration: float, nodes: int) -> OptimalControlProblem:
    """Least effort from rest at ``begin`` (rest activations) to rest at ``end`` within
    ``box``, inside ``glenoid``'s cone where given."""
    at_rest = _held_at_rest(model, glenoid, lines, begin, "start")
    _held_at_rest(model, glenoid, lines, end, "end")
    still = {f"{c}_u": 0.0 for c in box}
    activations = {f"{m}.activation": float(a)
                   for m, a in zip(model.muscle_names, at_rest, strict=True)}
    constraints = () if glenoid is None else (stability_constraint(model, glenoid, lines),)
    return OptimalControlProblem(model, final_time=duration, bounds=box, rest_acceleration=True,
                                 time_weight=0.0, effort_weight=1.0, nodes=nodes,
                                 path_constraints=constraints,
                                 initial={**begin, **still, **activations},
                                 final={**end, **still})


def _held_at_rest(model: Model, glenoid: Glenoid | None, lines, posture: dict, what: str
                  ) -> np.ndarray:
    """Seed 000's rest activations at ``posture`` (inside ``glenoid``'s cone where given), or
    an InputError naming the posture the muscles cannot hold at rest (on MoBL-ARMS: coronal
    abduction above about 60°)."""
    names = free_coordinates(model)
    q = np.array([posture[c] for c in names])
    rows = None if glenoid is None else static_cone_rows(model, glenoid, lines, q)
    try:
        return rest_state(model, q, force_rows=rows)[0]
    except InputError:
        shown = ", ".join(f"{c} = {coordinate_value(model.coordinate(c), v)}"
                          for c, v in zip(names, q, strict=True))
        cone = " inside the stability cone" if glenoid is not None else ""
        raise InputError(f"reaching on {model.name}: its muscles cannot hold the {what} "
                         f"posture ({shown}) at rest{cone}; choose another") from None


def _task_box(model: Model, free, begin: dict, end: dict, margin: float) -> dict:
    """Per free coordinate, (lower, upper): between its start and end values, widened by
    ``margin``, within its range; an InputError names a value outside the range."""
    box = {}
    for name in free:
        coordinate = model.coordinate(name)
        lo, hi = coordinate.range
        for what, value in (("start", begin[name]), ("end", end[name])):
            if not (math.isfinite(value) and lo <= value <= hi):
                raise InputError(f"{what}: {name} = {coordinate_value(coordinate, value)} is "
                                 f"outside its range")
        box[name] = (max(lo, min(begin[name], end[name]) - margin),
                     min(hi, max(begin[name], end[name]) + margin))
    return box


def _box_postures(model: Model, box: dict, samples: int, seed: int = 0,
                  corners: tuple[dict, ...] = ()) -> np.ndarray:
    """(samples, C) postures uniform in ``box``, the other coordinates at their defaults, after
    the postures ``corners`` (coordinates by name)."""
    rng = np.random.default_rng(seed)
    q = np.tile([c.default_value for c in model.coordinates], (samples + len(corners), 1))
    for name, (lo, hi) in box.items():
        column = model.coordinate_index(name)
        q[:len(corners), column] = [corner[name] for corner in corners]
        q[len(corners):, column] = lo + (hi - lo) * rng.random(samples)
    return q


def _within_curves(model: Model, fit: PathFit, q: np.ndarray) -> Model:
    """``model`` without the muscles whose rigid-tendon fibres leave the De Groote-Fregly
    curves' span (:data:`.problem.FIBER_LENGTH_RANGE`) at postures ``q`` (on MoBL-ARMS, EDCM
    at 2.2 optimal fibre lengths with the hand locked at its default), each named in a
    warning: their passive force would be extrapolated (thousands of newtons). Lengths from
    the paths' ``fit``."""
    lengths = fit.lengths_and_moment_arms(model, q)[0]
    kept, dropped = [], []
    for m, muscle in enumerate(model.muscles):
        fibre = fiber_length_from_projection(lengths[:, m] - muscle.tendon_slack_length,
                                             muscle.fiber_width) / muscle.optimal_fiber_length
        low, high = float(np.nanmin(fibre)), float(np.nanmax(fibre))
        inside = FIBER_LENGTH_RANGE[0] <= low and high <= FIBER_LENGTH_RANGE[1]
        if inside:
            kept.append(muscle)
        else:
            dropped.append(f"{muscle.name} ({low:.2f} to {high:.2f})")
    if dropped:
        warnings.warn(f"reaching on {model.name}: left out {', '.join(dropped)}, whose fibres "
                      f"leave {FIBER_LENGTH_RANGE[0]} to {FIBER_LENGTH_RANGE[1]} optimal "
                      "fibre lengths in the task's postures", BrachiumWarning, stacklevel=3)
    if not kept:
        raise InputError(f"reaching on {model.name}: no muscle stays within the fibre curves")
    return replace(model, muscles=tuple(kept))


def write_reaching(result: Reaching, out: str | Path) -> list[Path]:
    """states/controls/forces .sto, stability.csv, path_fit_errors.csv, summary.csv and the
    figure in ``out``."""
    out = output_folder(out)
    s = result.solution
    summary = {"status": s.status, "iterations": s.iterations, "objective": s.objective,
               "duration_s": s.final_time, "solve_seconds": s.solve_seconds, "cone": result.cone,
               "minimum_stability_ratio": result.minimum_stability_ratio,
               "peak_reaction_N": float(np.linalg.norm(result.stability[["fx", "fy", "fz"]],
                                                       axis=1).max()),
               "muscles": len(s.model.muscles)}
    with results_folder(out) as staging:
        written = s.to_sto(staging)
        written.append(write_csv_atomic(result.stability, staging / "stability.csv"))
        written.append(write_csv_atomic(result.fit.errors, staging / "path_fit_errors.csv"))
        written.append(write_csv_atomic(pd.DataFrame([summary]), staging / "summary.csv"))
        written.append(s.plot(staging / "reaching.png"))
    return [out / path.relative_to(staging) for path in written]
