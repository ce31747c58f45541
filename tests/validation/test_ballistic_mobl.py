"""Seed 000's minimum-time ballistic movement on MoBL-ARMS: the elbow and forearm free (from
rest at 10 deg flexion, -50 deg pro_sup to rest at 80 deg, 40 deg), the other coordinates locked,
the 32 muscles that cross them, their paths fitted by polynomials of the two (order 4). With
MoBL-ARMS's own wrapping paths IPOPT stops at the first evaluation (a NaN in the constraint
Jacobian where a wrap is singular); on the fitted paths it solves from the default guess.
Oracles: the boundary conditions, forward simulation of the solution's excitations, and seed
000's tri-phasic pattern."""

import warnings

import numpy as np
import pandas as pd
import pytest

import brachium
from brachium.model import FunctionBasedPath
from brachium.optimal_control.ballistic import EJC_END, EJC_START, ballistic
from brachium.optimal_control.reduced import with_free_coordinates

from ..test_optimal_control import _bursts, replay

FREE = ["elbow_flexion", "pro_sup"]
FLEXORS, EXTENSORS = ["BIClong", "BICshort", "BRA", "BRD"], ["TRIlong", "TRIlat", "TRImed", "ANC"]


@pytest.fixture(scope="module")
def run(reference, tmp_path_factory):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mobl = brachium.load_model(reference / "models" / "MOBL_ARMS_41.osim")
        out = tmp_path_factory.mktemp("ballistic-mobl")
        solution, written = ballistic(mobl, out, free=FREE, fit_order=4)
    return mobl, solution, out


def test_the_reduced_model_keeps_the_muscles_that_cross_the_elbow_and_forearm(run):
    mobl, _, out = run
    reduced = with_free_coordinates(mobl, FREE)
    assert [c.name for c in reduced.coordinates if not c.locked
            and c.name in reduced.independent_coordinate_names] == FREE
    assert len(reduced.muscles) == 32
    assert {"BIClong", "TRIlong", "SUP", "PQ", "ECRL", "FDSL"} <= set(reduced.muscle_names)
    assert not {"DELT1", "PECM1", "FPL", "APL"} & set(reduced.muscle_names)
    errors = pd.read_csv(out / "path_fit_errors.csv").set_index("muscle")
    assert (errors.drop(index="SUP")["length_rms_mm"] < 0.5).all()      # measured <= 0.44
    assert errors.loc["BRA", "coordinates"] == "elbow_flexion"


def test_solves_rest_to_rest(run):
    _, solution, out = run
    assert solution.status == "Solve_Succeeded"
    first, last = solution.states.iloc[0], solution.states.iloc[-1]
    for name in FREE:
        assert abs(first[name] - EJC_START[name]) < 1e-6 and abs(first[f"{name}_u"]) < 1e-6
        assert abs(last[name] - EJC_END[name]) < 1e-6 and abs(last[f"{name}_u"]) < 1e-6
    assert 0.15 < solution.final_time < 0.3                  # measured 0.222 s
    summary = pd.read_csv(out / "summary.csv").iloc[0]
    assert summary.muscles == 32 and summary.status == "Solve_Succeeded"


def test_replay_by_forward_simulation(run):
    """The solution's excitations, simulated on the model it was solved on (the fitted paths,
    De Groote-Fregly muscles), end at the target."""
    _, solution, _ = run
    model = solution.model
    assert all(isinstance(m.path, FunctionBasedPath) for m in model.muscles)
    run = replay(solution, FREE)
    assert run.success
    end = run.states.iloc[-1]
    for name in FREE:
        assert abs(np.degrees(end[name] - EJC_END[name])) < 1.0   # measured 0.02 deg


def test_tri_phasic_pattern(run):
    _, solution, _ = run
    t = solution.controls.index.to_numpy()
    flexor = solution.controls[FLEXORS].max(axis=1).to_numpy()
    extensor = solution.controls[EXTENSORS].max(axis=1).to_numpy()
    flexor_bursts, extensor_bursts = _bursts(flexor, t), _bursts(extensor, t)
    agonist = flexor_bursts[0]
    assert agonist[0] == t[0]                                # the agonists first
    antagonist = next(b for b in extensor_bursts if b[0] > agonist[0])
    assert 0.5 * t[-1] < antagonist[0] < t[-1]               # the braking burst, late
    assert extensor[t < 0.5 * t[-1]].max() < 0.1             # no extensor before it
    assert any(b[1] > antagonist[0] for b in flexor_bursts[1:]) or \
        flexor[t > antagonist[0]].max() > 0.5                # the agonists again at the end
