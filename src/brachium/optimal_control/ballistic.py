"""``brachium ballistic``: seed 000's problem on a model, written as tables and figures.

Defaults for the built-in ejc model (SPEC §5): from rest at 10° elbow flexion and 50°
supination to rest at 80° flexion and 40° pronation, inside the joint ranges.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..io.atomic import results_folder
from ..io.tables import write_csv_atomic
from ..model import Model
from ..validation.paths import output_folder
from .minimum_time import minimum_time
from .reduced import fitted, with_free_coordinates
from .solution import Solution

EJC_START = {"elbow_flexion": float(np.radians(10.0)), "pro_sup": float(np.radians(-50.0))}
EJC_END = {"elbow_flexion": float(np.radians(80.0)), "pro_sup": float(np.radians(40.0))}
EJC_GROUPS = {"flexors": ["BIC", "BIClong", "BICshort", "BRA", "BRD"],
              "extensors": ["TRI", "TRIlong", "TRIlat", "TRImed", "ANC"],
              "forearm": ["SUP", "PRT", "PRQ", "PT", "PQ"]}
"""The figure's muscle groups, by ejc's and MoBL-ARMS's names (those a model has)."""


def ballistic(model: Model, out: str | Path, *, start: dict | None = None,
              end: dict | None = None, nodes: int = 50, groups: dict | None = None,
              muscle_dynamics: str = "rigid", free: list[str] | None = None,
              fit_order: int | None = None, paths: str = "model"
              ) -> tuple[Solution, list[Path]]:
    """Solve and write states, controls, forces (.sto), a summary CSV and the paper-style
    figure (joint angles; flexor, extensor and forearm forces; excitations and activations).
    ``muscle_dynamics``: "rigid" or "compliant" tendons (:func:`minimum_time`). ``free``: the
    coordinates that move, the others locked and only the muscles that cross them kept
    (:func:`.reduced.with_free_coordinates`; default: the model as it is); ``fit_order``: the
    paths replaced by polynomials of that order fitted over the free coordinates' ranges (their
    errors written as ``path_fit_errors.csv``), to the model's paths or (``paths="smooth"``) to
    the smooth ones."""
    fit = None
    if free:
        model = with_free_coordinates(model, free)
    if fit_order is not None:
        model, fit = fitted(model, fit_order, paths=paths)
    solution = minimum_time(model, start or EJC_START, end or EJC_END, nodes=nodes,
                            muscle_dynamics=muscle_dynamics)
    out = output_folder(out)
    summary = {"status": solution.status, "iterations": solution.iterations,
               "final_time_s": solution.final_time, "objective": solution.objective,
               "solve_seconds": solution.solve_seconds, "muscle_dynamics": muscle_dynamics,
               "muscles": len(model.muscles)}
    present = {k: [m for m in v if m in model.muscle_names]
               for k, v in (groups or EJC_GROUPS).items()}
    with results_folder(out) as staging:
        written = solution.to_sto(staging)
        written.append(write_csv_atomic(pd.DataFrame([summary]), staging / "summary.csv"))
        if fit is not None:
            written.append(write_csv_atomic(fit.errors, staging / "path_fit_errors.csv"))
        written.append(solution.plot(staging / "ballistic.png",
                                     {k: v for k, v in present.items() if v}))
    return solution, [out / path.relative_to(staging) for path in written]
