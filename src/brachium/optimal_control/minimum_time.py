"""Seed 000's minimum-time movement: from rest to rest in the least time, excitations in [0, 1].

Muscles are replaced by De Groote-Fregly muscles (as Moco does; smooth for IPOPT) with rigid
tendons (``muscle_dynamics="rigid"``) or compliant ones (``"compliant"``: fibre lengths are
states, their force balance holds at every node; fibre damping 0.01 as De Groote et al. 2016,
which keeps the fibre velocity defined at zero activation), unless ``"model"`` keeps the
model's own. The
start is at rest (zero speed and acceleration) with the activations (and isometric fibre
lengths) of seed 000's rule (:func:`rest_state.rest_state`); the end is at rest too (zero speed
and acceleration). A
small control-effort term (``effort_weight``) regularises the bang-bang solution. A cheaper
problem solved first gives the initial guess (``coarse=False``: the linear guess): with rigid
tendons a trapezoidal solve on a quarter of the nodes, with compliant ones the rigid-tendon
movement (:func:`solution.compliant_guess`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..dynamics import free_coordinates
from ..errors import InputError
from ..model import Model
from ..muscle.replace import degroote_muscles
from ..validation.units import coordinate_range, coordinate_value
from .problem import OptimalControlProblem
from .rest_state import rest_state
from .solution import Solution, compliant_guess
from .transcription import solve

MUSCLE_DYNAMICS = ("rigid", "compliant", "model")
COMPLIANT_DAMPING = 0.01   # De Groote et al. (2016)'s fibre damping: with a compliant tendon it
                           # keeps the fibre velocity defined at zero activation
EJC_SYNERGISTS = {        # seed 000's groups by each muscle's main action (disjoint; the
    "flexors": ["BIC", "BRA", "BRD"],      # overlapping groups of SPEC §3 chain all muscles
    "extensors": ["TRI", "ANC"],           # but TRI into one 20 % band, which cannot hold
    "pronators": ["PRT", "PRQ"],           # the posture)
}


def minimum_time(model: Model, start: dict[str, float], end: dict[str, float], *,
                 nodes: int = 50, rest: bool = True, muscle_dynamics: str = "rigid",
                 scheme: str = "hermite-simpson", effort_weight: float = 1e-3,
                 final_time: tuple[float, float] = (0.02, 2.0),
                 synergists: dict[str, list[str]] | None = None,
                 initial_activation: str = "rest", coarse: bool = True,
                 options: dict | None = None) -> Solution:
    """Least-time movement of ``model`` from coordinates ``start`` to ``end`` (name → rad or m;
    free coordinates not named are free at the ends). ``initial_activation``: "rest" (seed
    000's rule with ``synergists``; default groups for the ejc model) or "free"."""
    if muscle_dynamics not in MUSCLE_DYNAMICS:
        raise InputError(f"muscle_dynamics '{muscle_dynamics}': expected one of "
                         f"{MUSCLE_DYNAMICS}")
    ocp_model = (model if muscle_dynamics == "model" else degroote_muscles(model)
                 if muscle_dynamics == "rigid" else
                 degroote_muscles(model, rigid_tendon=False, fiber_damping=COMPLIANT_DAMPING))
    initial, final = dict(start), dict(end)
    names = free_coordinates(model)
    for coordinate in (*start, *end):
        if coordinate not in names:
            raise InputError(f"'{coordinate}' is not a free coordinate of model '{model.name}' "
                             f"({names})")
    if rest:
        initial.update({f"{c}_u": 0.0 for c in names})
        final.update({f"{c}_u": 0.0 for c in names})
    if initial_activation == "rest":
        _check_in_range(model, start, "start")
        q0 = np.array([start.get(c, model.coordinate(c).default_value) for c in names])
        groups = synergists if synergists is not None else (
            EJC_SYNERGISTS if set(model.muscle_names) >= {"BIC", "TRI", "SUP", "PRQ"} else {})
        a0, fibres = rest_state(ocp_model, q0, groups)
        initial.update({f"{m}.activation": float(a) for m, a in zip(model.muscle_names, a0,
                                                                     strict=True)})
        compliant = [n for n in OptimalControlProblem(ocp_model).state_names
                     if n.endswith(".fiber_length")]
        initial.update({n: float(v) for n, v in zip(compliant, fibres, strict=True)})
    problem = OptimalControlProblem(ocp_model, final_time=final_time, initial=initial,
                                    final=final, rest_acceleration=rest, time_weight=1.0,
                                    effort_weight=effort_weight, nodes=nodes, scheme=scheme)
    guess = None
    if coarse and muscle_dynamics == "compliant":          # the rigid-tendon movement first
        rigid = minimum_time(model, start, end, nodes=nodes, rest=rest, scheme=scheme,
                             effort_weight=effort_weight, final_time=final_time,
                             synergists=synergists, initial_activation=initial_activation,
                             coarse=False, options=options)
        guess = compliant_guess(problem, rigid) if rigid.success else None
    elif coarse:
        rough = replace(problem, nodes=max(nodes // 4, 5), scheme="trapezoidal")
        first = solve(rough, options=options)
        guess = first if first.success else None
    return solve(problem, guess, options)


def _check_in_range(model, values, what):
    for name, value in values.items():
        coordinate = model.coordinate(name)
        lo, hi = coordinate.range
        if not (np.isfinite(value) and lo <= value <= hi):
            raise InputError(f"{what}: {name} = {coordinate_value(coordinate, value)} is outside "
                             f"its range {coordinate_range(coordinate)}")
