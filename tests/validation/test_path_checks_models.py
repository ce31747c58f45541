"""Path checks on the real models: MoBL-ARMS at random postures of its 7 independent
coordinates (1,000 here; 50,000 with machine code in the slow test, ``pytest -m slow``), arm26
and wrist.osim at 5,000.

After the checks no length is outside [straight path - 1 mm, 1.5 x straight path], none is
non-finite or negative, and every changed pair is flagged with a reason and the repair. On
arm26 and wrist.osim nothing is repaired; arm26's one moment-arm flag (BIClong about the
shoulder, 0.18-0.40 m at shoulder elevation near -78 deg) is the true derivative of its
ellipsoid-wrapped path, as central differences of the length show.
"""

import warnings

import numpy as np
import pytest

from brachium.analysis.geometry import checked_geometry, raw_geometry
from brachium.compile import compile_model, sample_postures
from brachium.path_checks import ARM_BOUND, LONGER, MOMENT_ARM, SHORTER, _straight_lengths

INDEPENDENT = ("elv_angle", "shoulder_elv", "shoulder_rot", "elbow_flexion", "pro_sup",
               "deviation", "flexion")


def mobl_postures(model, n: int, seed: int = 24) -> np.ndarray:
    """n postures, the 7 independent coordinates uniform in their ranges, the rest default."""
    lo = np.array([model.coordinate(c).range[0] for c in INDEPENDENT])
    hi = np.array([model.coordinate(c).range[1] for c in INDEPENDENT])
    q = np.tile([c.default_value for c in model.coordinates], (n, 1))
    q[:, [model.coordinate_index(c) for c in INDEPENDENT]] = \
        lo + (hi - lo) * np.random.default_rng(seed).random((n, len(INDEPENDENT)))
    return q


def outside_band(lengths, straight) -> np.ndarray:
    """(N, M): not finite, negative, or outside [straight - SHORTER, LONGER x straight]."""
    with np.errstate(invalid="ignore"):
        inside = (lengths >= straight - SHORTER) & (lengths <= LONGER * straight)
    return ~(np.isfinite(lengths) & inside) | ~(lengths > 0)


def assert_checked(model, q, raw, raw_arms, geometry) -> dict:
    """The issue's conditions; returns the counts before and after."""
    straight = _straight_lengths(model, q)
    before, after = outside_band(raw, straight), outside_band(geometry.lengths, straight)
    checks = geometry.checks
    assert not after.any(), np.argwhere(after)[:5]
    changed = (geometry.lengths != raw) & ~(np.isnan(geometry.lengths) & np.isnan(raw))
    np.testing.assert_array_equal(checks.repaired, before)
    assert not (changed & ~checks.repaired).any()
    flags = checks.flags[checks.flags["check"] != MOMENT_ARM]
    assert (flags["repair"] != "").all() and (flags["check"] != "").all()
    kept = ~checks.repaired
    np.testing.assert_array_equal(geometry.moment_arms[kept], raw_arms[kept])
    arms = checks.flags[checks.flags["check"] == MOMENT_ARM]
    assert (arms["value"].abs() > ARM_BOUND).all()
    return {"pairs outside before": int(before.sum()), "postures before": int(before.any(1).sum()),
            "after": int(after.sum()), "moment-arm flags": len(arms)}


def test_mobl_no_impossible_length_left(mobl_model):
    q = mobl_postures(mobl_model, 1000)
    compiled = compile_model(mobl_model)
    raw, raw_arms = raw_geometry(compiled, q)
    geometry = checked_geometry(compiled, q)
    counts = assert_checked(mobl_model, q, raw, raw_arms, geometry)
    print(counts, *geometry.checks.lines(), sep="\n")
    assert counts["pairs outside before"] > 500          # measured 669 at 580 postures
    assert {"SUP", "TMIN", "INFSP", "DELT3"} <= set(geometry.checks.flags["muscle"])


def test_mobl_surface_crossings_found_and_repaired_clear(mobl_model):
    """With ``surfaces=True`` the built paths that run through their own wrap surfaces are
    flagged; each is repaired with a candidate clear of every surface of the muscle, or keeps
    its path where none is (the flag says so)."""
    from brachium.path.crossings import crossed_surfaces
    from brachium.path_checks import NOT_CLEAR, THROUGH

    q = mobl_postures(mobl_model, 300, seed=5)
    compiled = compile_model(mobl_model)
    raw, raw_arms = raw_geometry(compiled, q)
    geometry = checked_geometry(compiled, q, surfaces=True)
    flags = geometry.checks.flags
    through = flags[flags["check"] == THROUGH]
    print(through.groupby(["muscle", "surface", "repair"]).size())
    assert len(through) > 10 and (through["surface"] != "").all()
    assert not any(NOT_CLEAR in r for r in through["repair"])
    for muscle, rows in through.groupby("muscle"):
        m = mobl_model.muscle_names.index(muscle)
        frames = rows["frame"].to_numpy(int)
        assert (crossed_surfaces(mobl_model, m, q[frames]) == rows["surface"].to_numpy()).all()
        changed = geometry.lengths[frames, m] != raw[frames, m]
        np.testing.assert_array_equal(changed, (rows["repair"] != "").to_numpy())
    straight = _straight_lengths(mobl_model, q)
    assert not outside_band(geometry.lengths, straight).any()


def test_mobl_stalled_torus_searches_stall_in_minpack_too(mobl_model):
    """The torus searches flagged as stalled (|R dR/du| of the kept search above 1e-8 m) stall in
    MINPACK itself: scipy's leastsq (lmdif) with OpenSim's settings, on the same segment, stops
    where R dR/du (central differences) is not zero either, in one direction or both."""
    from scipy.optimize import leastsq

    from brachium.path.built_path import built_path
    from brachium.path_checks import STALLED
    from tests.test_lmdif import SETTINGS, _torus_residual

    q = mobl_postures(mobl_model, 1000)
    flags = checked_geometry(compile_model(mobl_model), q, surfaces=True).checks.flags
    stalled = flags[flags["check"] == STALLED]
    print(stalled.groupby("muscle").size())
    assert len(stalled) >= 10 and set(stalled["muscle"]) <= {"ECU", "EDCL", "INFSP"}  # 18 + 1
    for row in stalled.head(6).itertuples():
        m = mobl_model.muscle_names.index(row.muscle)
        path = built_path(mobl_model, m, q[[row.frame]])
        j = next(k for k, w in enumerate(path.wraps) if w.wrap_object == row.surface)
        first = int(np.nonzero((path.owners == j) & path.firsts)[0][0])
        rank = path.rank[0]
        ends = [path.local(j, path.positions[:, path.order[0, rank[first] + step]])[0]
                for step in (-1, 2)]
        radius = mobl_model.wrap_object(row.surface).outer_radius
        worst = 0.0
        for a, b in (ends, ends[::-1]):
            residual = _torus_residual(a, b, radius)
            u = leastsq(lambda x, f=residual: [float(f(x[0]))], [0.0], gtol=0.0, maxfev=500,
                        epsfcn=0.0, **SETTINGS)[0][0]
            slope = (float(residual(u + 1e-7)) - float(residual(u - 1e-7))) / 2e-7
            worst = max(worst, abs(float(residual(u)) * slope))
        assert worst > 1e-8, (row.frame, row.muscle, worst)


@pytest.mark.slow
def test_mobl_50000_postures_with_machine_code(mobl_model):
    """The issue's sample: 50,000 postures, jit=True (about 16 minutes to compile on 2 cores
    when the cache is empty); run with ``pytest -m slow``."""
    q = mobl_postures(mobl_model, 50_000)
    compiled = compile_model(mobl_model, jit=True)
    raw, raw_arms = raw_geometry(compiled, q)
    geometry = checked_geometry(compiled, q)
    counts = assert_checked(mobl_model, q, raw, raw_arms, geometry)
    print(counts, *geometry.checks.lines(), sep="\n")
    assert counts["pairs outside before"] > 30_000      # measured 33,208 at 28,387 postures


@pytest.mark.parametrize("name", ["arm26", "wrist"])
def test_arm26_and_wrist_need_no_repair(reference, name):
    from brachium import load_model

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = load_model(reference / "models" / f"{name}.osim")
    q = sample_postures(model, 5000, seed=1)
    compiled = compile_model(model)
    raw, raw_arms = raw_geometry(compiled, q)
    geometry = checked_geometry(compiled, q)
    assert_checked(model, q, raw, raw_arms, geometry)
    assert not geometry.checks.repaired.any()
    arms = geometry.checks.flags
    assert set(arms["check"]) <= {MOMENT_ARM}
    if name == "wrist":
        assert arms.empty
        return
    assert set(zip(arms["muscle"], arms["coordinate"], strict=True)) == \
        {("BIClong", "r_shoulder_elev")}                       # 6 of 5,000 postures
    shoulder = model.coordinate_index("r_shoulder_elev")
    assert (np.degrees(q[arms["frame"], shoulder]) < -75).all()
    m, h = model.muscle_names.index("BIClong"), 1e-6
    for frame, value in zip(arms["frame"], arms["value"], strict=True):
        ends = np.repeat(q[[frame]], 2, axis=0)
        ends[:, shoulder] += [h, -h]
        lengths = raw_geometry(compiled, ends, with_moment_arms=False)[:, m]
        assert value == pytest.approx(-(lengths[0] - lengths[1]) / (2 * h), rel=1e-3)
