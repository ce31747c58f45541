"""EMG-assisted load sharing (seed 001) on arm26 along the CMC kinematics, with two muscles'
"EMG" taken from CMC's excitations (BIClong, TRIlong: an agonist-antagonist pair)."""

import numpy as np
import pandas as pd
import pytest

from brachium.io.storage import read_storage
from brachium.load_sharing.static_optimization import static_optimization


@pytest.fixture(scope="module")
def cmc(reference):
    folder = reference / "arm26" / "OutputReference" / "ComputedMuscleControl" / "Results"
    motion = read_storage(folder / "arm26_Kinematics_q.sto").iloc[::8]       # 121 frames
    emg = read_storage(folder / "arm26_controls.sto")[["BIClong", "TRIlong"]]
    return motion, emg


@pytest.fixture(scope="module")
def runs(arm26, cmc):
    motion, emg = cmc
    return (static_optimization(arm26, motion), static_optimization(arm26, motion, emg=emg))


def test_eals_is_feasible_at_the_minimal_epsilon(arm26, cmc, runs):
    motion, emg = cmc
    sls, eals = runs
    assert not sls.failures and not eals.failures
    assert 0 < eals.epsilon < 1
    assert np.abs(eals.residuals.to_numpy()).max() <= 1e-11              # N·m; measured 2e-14
    force, driven = eals.forces[["BIClong", "TRIlong"]], eals.emg_forces[["BIClong", "TRIlong"]]
    assert (force <= (1 + eals.epsilon) * driven + 1e-6).all().all()
    assert (force >= (1 - eals.epsilon) * driven - 1e-6).all().all()
    tighter = static_optimization(arm26, motion, emg=emg, epsilon=eals.epsilon - 1e-4)
    assert tighter.failures                       # ε − tolerance is infeasible somewhere
    assert "model too weak" in tighter.failures[0].message
    assert len(tighter.forces) == len(motion)     # other frames kept
    assert tighter.solved.sum() == len(motion) - len(tighter.failures)


def test_eals_raises_co_contraction(runs):
    sls, eals = runs
    flexors, extensors = ["BIClong", "BICshort", "BRA"], ["TRIlong", "TRIlat", "TRImed"]
    co = lambda r: np.minimum(r.forces[flexors].sum(axis=1), r.forces[extensors].sum(axis=1))  # noqa: E731
    assert co(eals).mean() > 1.5 * co(sls).mean()


def test_emg_gaps_and_bad_channels(arm26, cmc):
    motion, emg = cmc
    gappy = emg.copy()
    t = gappy.index.to_numpy()
    gappy.loc[(t > 0.3) & (t < 0.33), "BIClong"] = np.nan          # short: interpolated
    gappy.loc[(t > 0.6) & (t < 0.8), "TRIlong"] = np.nan           # long: bounds released
    result = static_optimization(arm26, motion, emg=gappy, epsilon=0.5)
    released = {w.frame for w in result.warnings}
    assert len(released) >= 20                                      # measured 25 frames
    times = result.problem.times
    assert released == set(np.flatnonzero((times > 0.6) & (times < 0.8)))
    assert all("TRIlong" in w.message for w in result.warnings)
    assert not result.failures
    with pytest.raises(Exception, match=r"\['BIC'\] name no muscle"):
        static_optimization(arm26, motion, emg=pd.DataFrame({"BIC": emg["BIClong"]}))



EMG = ["BIClong", "TRIlong"]


def _active_set(run):
    """Per frame: which EMG muscles sit on (1 ± ε) F^EMG, which others on their bounds."""
    f, F = run.forces[EMG].to_numpy(), run.emg_forces[EMG].to_numpy()
    eps = run.epsilon
    on_emg = (np.abs(f - (1 + eps) * F) < 1e-6) | (np.abs(f - (1 - eps) * F) < 1e-6)
    others = [n for n in run.problem.names if n not in EMG]
    columns = [run.problem.names.index(n) for n in others]
    x = run.activations[others].to_numpy()
    lower, upper = run.problem.lower[:, columns], run.problem.upper[:, columns]
    return np.hstack([on_emg, (np.abs(x - lower) < 1e-9) | (np.abs(x - upper) < 1e-9)])


def test_sensitivity_agrees_with_re_solved_problems(arm26, cmc):
    """First-order KKT force changes for EMG + 1 SD against solving again with EMG + 1 SD, at
    the frames where the active set (muscles at a bound, EMG bounds included) does not change."""
    motion, emg = cmc
    sd = pd.DataFrame(0.01, index=emg.index, columns=emg.columns)
    base = static_optimization(arm26, motion, emg=emg, epsilon=0.4, emg_sd=sd)
    raised = static_optimization(arm26, motion, emg=(emg + sd).clip(0, 1), epsilon=0.4)
    same = (_active_set(base) == _active_set(raised)).all(axis=1)
    assert same.sum() > 60
    predicted = base.sensitivity["plus"].to_numpy()[same]
    actual = (raised.forces - base.forces).to_numpy()[same]
    assert np.abs(actual).max() > 1.0                           # the EMG change matters (N)
    # measured 4e-14 of the largest change: first order is exact for a fixed active set
    np.testing.assert_allclose(predicted, actual, atol=1e-12 * np.abs(actual).max())


def test_reaction_sensitivity_agrees_with_re_solved_problems(arm26, cmc):
    """The joint reactions are affine in the forces, so their first-order change is exact for
    the first-order force change: against the reactions of the re-solved problem."""
    motion, emg = cmc
    sd = pd.DataFrame(0.01, index=emg.index, columns=emg.columns)
    base = static_optimization(arm26, motion, emg=emg, epsilon=0.4, emg_sd=sd)
    raised = static_optimization(arm26, motion, emg=(emg + sd).clip(0, 1), epsilon=0.4)
    same = (_active_set(base) == _active_set(raised)).all(axis=1)
    assert same.sum() > 60                                      # measured 119 of 121
    change = base.reaction_sensitivity(arm26, ["r_elbow"])["plus"].to_numpy()[same]
    actual = (raised.joint_reactions(arm26, ["r_elbow"]) -
              base.joint_reactions(arm26, ["r_elbow"])).to_numpy()[same]
    assert np.abs(actual).max() > 1.0
    np.testing.assert_allclose(change, actual,
                               atol=1e-12 * np.abs(actual).max())   # measured 2e-14 of it
