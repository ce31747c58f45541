"""Maximum isometric tendon forces of Millard2012EquilibriumMuscle (MoBL-ARMS, 50 muscles) and
Schutte1993Muscle_Deprecated (wrist.osim, 25 muscles) against OpenSim 4.6 run live
(bench/opensim_muscle_worker.py): at random postures of the independent coordinates OpenSim
assembles the coupled ones (accuracy 1e-12), zeroes the speeds, sets activation 1 and
equilibrates every muscle. brachium's equilibrium is fed OpenSim's own muscle-tendon lengths, so
path and wrapping differences do not enter.

Entries where OpenSim's result is not sane are skipped and counted: no force (its solve threw),
a non-finite length, or a fibre longer than twice optimal (MoBL-ARMS's wrapping fails at many
postures, see ../shared/reference/README.md).

Tolerances: the requirement is 1 % of OpenSim's tendon force. Millard: also within 1e-7 of max
isometric force (measured 1.5e-8: both solves stop near 1e-8 F_max). Schutte: OpenSim's solve
stops once fibre and tendon differ by 0.01 N, so small forces are allowed 0.05 N (measured
0.012 N).
"""

import subprocess
from pathlib import Path

import numpy as np
import pytest

import brachium
from brachium.model import Millard2012Curves
from brachium.muscle import solve_isometric_equilibrium

WORKER = Path(__file__).resolve().parents[2] / "bench" / "opensim_muscle_worker.py"
POSTURES = 200
FORCE_REL = 1e-2
MILLARD_FMAX_REL = 1e-7
SCHUTTE_ABS = 0.05               # N
MODELS = {
    "MOBL_ARMS_41.osim": ("elv_angle", "shoulder_elv", "shoulder_rot", "elbow_flexion",
                          "pro_sup", "deviation", "flexion"),
    "wrist.osim": ("elbow_flexion", "pro_sup", "deviation", "flexion"),
}


def _load(path):
    return brachium.load_model(path)


def _postures(model, swept, n, seed):
    q = np.tile([c.default_value for c in model.coordinates], (n, 1))
    rng = np.random.default_rng(seed)
    for name in swept:
        lo, hi = model.coordinate(name).range
        q[:, model.coordinate_index(name)] = lo + (hi - lo) * rng.random(n)
    return q


def _opensim(opensim_python, path, q, tmp_path):
    np.save(tmp_path / "q.npy", q)
    subprocess.run([opensim_python, str(WORKER), str(path), str(tmp_path / "q.npy"),
                    str(tmp_path / "out.npz")], check=True, capture_output=True)
    return np.load(tmp_path / "out.npz")


def _sane(model, oracle):
    lo = np.array([m.optimal_fiber_length for m in model.muscles])
    sane = (np.isfinite(oracle["tendon_force"]) & np.isfinite(oracle["length"])
            & (oracle["fiber_length"] < 2 * lo))
    skipped = {model.muscle_names[j]: int(k) for j, k in enumerate((~sane).sum(axis=0)) if k}
    print(f"{model.name}: {(~sane).sum()} of {sane.size} OpenSim results skipped: {skipped}")
    return sane


def _report(model, ours, theirs, sane):
    error = np.where(sane, np.abs(ours - theirs), 0.0)
    rel = np.where(sane & (np.abs(theirs) > 1.0), error / np.maximum(np.abs(theirs), 1.0), 0.0)
    worst = np.unravel_index(rel.argmax(), rel.shape)
    print(f"{model.name}: max |error| {error.max():.3g} N, max relative error (forces > 1 N) "
          f"{rel.max():.3g} ({model.muscle_names[worst[1]]}, posture {worst[0]})")
    return error


@pytest.fixture(scope="module")
def oracles(reference, opensim_python, tmp_path_factory):
    """model file name -> (model, postures, OpenSim's results), each computed once."""
    cache = {}

    def get(name):
        if name not in cache:
            path = reference / "models" / name
            model = _load(path)
            q = _postures(model, MODELS[name], POSTURES, seed=11)
            oracle = _opensim(opensim_python, path, q, tmp_path_factory.mktemp("opensim"))
            assert list(oracle["names"]) == model.muscle_names
            cache[name] = model, q, oracle
        return cache[name]

    return get


@pytest.mark.parametrize("name", list(MODELS))
def test_tendon_force_matches_opensim_at_its_lengths(oracles, name):
    model, _, oracle = oracles(name)
    theirs = oracle["tendon_force"]
    sane = _sane(model, oracle)
    assert sane.mean() > 0.9
    state = solve_isometric_equilibrium(list(model.muscles), oracle["length"], 1.0)
    assert state.converged.all(), state.failures(model.muscle_names)[:5]
    error = _report(model, state.tendon_force, theirs, sane)
    fmax = np.array([m.max_isometric_force for m in model.muscles])
    millard = isinstance(model.muscles[0].curves, Millard2012Curves)
    allowed = np.maximum(FORCE_REL * np.abs(theirs), MILLARD_FMAX_REL * fmax if millard
                         else SCHUTTE_ABS)
    bad = sane & (error > allowed)
    assert not bad.any(), [(model.muscle_names[j], i, theirs[i, j], state.tendon_force[i, j])
                           for i, j in zip(*np.nonzero(bad), strict=True)][:10]
    if millard:
        assert (error <= MILLARD_FMAX_REL * fmax).all()
    else:
        assert error.max() <= SCHUTTE_ABS


def test_wrist_strength_end_to_end(oracles):
    """max_isometric_moment's tendon forces from brachium's own lengths (wrist.osim's geometry
    matches OpenSim's to 1e-5 m; compiling all of MoBL-ARMS's paths takes minutes)."""
    model, q, oracle = oracles("wrist.osim")
    strength = brachium.max_isometric_moment(model, q, "flexion")
    assert strength.success, strength.message
    sane = _sane(model, oracle)
    error = _report(model, strength.tendon_force, oracle["tendon_force"], sane)
    allowed = np.maximum(FORCE_REL * np.abs(oracle["tendon_force"]), SCHUTTE_ABS)
    assert (error <= allowed).all()
    assert strength.group_moment["flexors"].min() > 0 > strength.group_moment["extensors"].max()
