"""Impossible muscle paths: detected, repaired and reported per (frame, muscle).

OpenSim's wrap algorithms, which :mod:`brachium.compile` reproduces, fail at some postures: a
tangent search runs off (MoBL-ARMS TMIN −1.2e40 m, where OpenSim's length is NaN), a cylinder
restricted to a quadrant is wrapped almost a full turn (SUP, 2.4 × its straight path). Every
length is checked against the muscle's *straight path* l0, through its active path points with
every wrap left out (wrapping over convex surfaces only ever lengthens a path):

- not finite, or negative;
- shorter than l0 by more than ``SHORTER`` (1 mm);
- longer than ``LONGER`` (1.5) × l0;
- on request (``surfaces=True``), a straight segment running through one of the muscle's own
  wrap surfaces (:mod:`.path.crossings`), and a torus closest-point search that stalled
  (:mod:`.path.torus_searches`: flagged, not changed; the path is OpenSim's).

**Repair rule.** A pair that fails is given the path of a *candidate*: the muscle's path with
fewer wraps (the failed ones left out), or with the quadrant restriction of its wraps lifted
(then each surface is wrapped the shorter way round, as OpenSim wraps an unrestricted one).
Candidates are tried by the number of wraps they keep, most first; among those that pass the
checks at that number and run through none of the muscle's surfaces, the shortest wins (the
shortest path clear of the obstacles is where a taut string lies). Where no candidate is clear,
the same order without the surface test (the label says so); the straight path passes the
length checks always, so every pair whose length failed is repaired. A pair that only ran
through a surface keeps its path where no candidate is clear. Lengths and moment arms are the
chosen candidate's: its branch, its exact derivative. Where OpenSim's path passes the checks
nothing changes.

Moment arms larger than ``ARM_BOUND`` (0.15 m) about a rotational coordinate are flagged with
the coordinate, not changed: where a path switches branch the derivative is that branch's. A
fitted path (a :class:`~.model.FunctionBasedPath` with the ranges it was fitted over) is
flagged with the coordinate wherever a posture lies outside them: the polynomial is
extrapolated there.
"""

from __future__ import annotations

import functools
import itertools
import warnings
from collections import Counter
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from .errors import BrachiumWarning
from .model import FunctionBasedPath, Model
from .path.built_path import built_path
from .path.crossings import crossed_surfaces, crossings
from .path.geometry_path import active_wraps
from .path.torus_searches import stalled_searches

SHORTER = 1e-3      # m below the straight path
LONGER = 1.5        # x the straight path
ARM_BOUND = 0.15    # m, about a rotational coordinate

NOT_FINITE, NEGATIVE, SHORT, LONG = "not finite", "negative", "shorter than its straight path", \
    f"longer than {LONGER} x its straight path"
MOMENT_ARM = f"moment arm above {ARM_BOUND} m"
OUTSIDE = "fitted path outside its fitted range"
STRAIGHT = "straight path (no wrap)"
NO_CANDIDATE = "none possible (straight path not finite)"
NOT_CLEAR = "no candidate clear of the surfaces"
THROUGH = "runs through its wrap surface"
STALLED = "torus closest-point search stalled"
CHECKS = ("", NOT_FINITE, NEGATIVE, SHORT, LONG, THROUGH)
"""The length and surface checks, by the code :func:`check_paths` gives them (0: passed)."""
COLUMNS = ["frame", "muscle", "check", "coordinate", "surface", "value", "straight_length",
           "repair"]


class PathWarning(BrachiumWarning):
    """Muscle paths repaired or flagged at some frames (one line per muscle)."""


@dataclass(frozen=True)
class PathChecks:
    """The flags of one evaluation: ``flags`` has one row per flagged (frame, muscle) (and
    coordinate, for moment arms): ``check`` (the reason), ``surface`` (the one a path runs
    through), ``value`` (the length before repair, m, or the moment arm, m),
    ``straight_length`` (m) and ``repair`` (the candidate used; empty where nothing was
    changed). ``n_frames``: frames checked."""

    muscles: tuple[str, ...]
    n_frames: int
    flags: pd.DataFrame

    @property
    def path_ok(self) -> np.ndarray:
        """(N, M) bool: True where no check flagged the pair."""
        return ~self._mask(self.flags)

    @property
    def repaired(self) -> np.ndarray:
        """(N, M) bool: True where the length and moment arms are a repair's."""
        return self._mask(self.flags[self.flags["repair"] != ""])

    def _mask(self, rows: pd.DataFrame) -> np.ndarray:
        out = np.zeros((self.n_frames, len(self.muscles)), bool)
        index = {name: m for m, name in enumerate(self.muscles)}
        out[rows["frame"].to_numpy(int), [index[n] for n in rows["muscle"]]] = True
        return out

    @property
    def success(self) -> bool:
        """Whether no path needed a repair or a flag."""
        return self.flags.empty

    def lines(self) -> list[str]:
        """One line per muscle and kind of flag, e.g. ``"TMIN: 3 of 1,000 postures repaired:
        negative (3); quadrant of TMIN, TMINhum lifted (3)"``."""
        by_muscle = dict(tuple(self.flags.groupby("muscle", sort=False)))
        return [line for muscle in self.muscles if muscle in by_muscle
                for line in _muscle_lines(muscle, by_muscle[muscle], self.n_frames)]

    @property
    def message(self) -> str:
        """The lines of :meth:`lines` joined, or that every path was plausible."""
        return "; ".join(self.lines()) or f"all paths plausible at {self.n_frames:,} postures"

    def to_dataframe(self) -> pd.DataFrame:
        """One row per (posture, muscle) flagged: frame, muscle, reason, repair."""
        return self.flags

    def frame_messages(self) -> dict[int, str]:
        """Frame -> one line naming its repaired paths and large moment arms."""
        out = {}
        for frame, rows in self.flags.groupby("frame", sort=True):
            parts = [_frame_message(r) for r in rows.itertuples()]
            out[int(frame)] = "; ".join(parts)
        return out

    def warn(self, what: str = "") -> None:
        """One :class:`PathWarning` per line of :meth:`lines`."""
        for line in self.lines():
            warnings.warn(f"{what}{line}", PathWarning, stacklevel=3)


def with_path_message(text: str, checks: PathChecks | None) -> str:
    """``text``, then the checks' lines where any path was repaired or flagged."""
    return text if checks is None or checks.success else f"{text}; {checks.message}"


def path_tables(checks: PathChecks | None) -> dict[str, pd.DataFrame]:
    """``{"path_checks": flags}`` where any path was repaired or flagged, else nothing: the
    table a result's ``write`` adds."""
    return {} if checks is None or checks.success else {"path_checks": checks.flags}


def check_paths(model: Model, q: np.ndarray, lengths: np.ndarray,
                arms: np.ndarray | None = None, *, repair: bool = True, surfaces: bool = False
                ) -> tuple[np.ndarray, np.ndarray | None, PathChecks]:
    """(lengths, moment arms, checks): ``lengths`` (N, M, m) and ``arms`` (N, M, C) at
    postures ``q`` (N, C) with every failed pair repaired (copies; the inputs stay) unless not
    ``repair`` (a simulation has used them as they are), and the flags (see the module
    docstring). ``surfaces``: also check every built path: straight segments through the
    muscle's own wrap surfaces (:mod:`.path.crossings`), torus searches that stalled
    (:mod:`.path.torus_searches`); on MoBL-ARMS about 7 ms a posture on CasADi's virtual
    machine, a quarter of the geometry's own time there."""
    straight = _straight_lengths(model, q)
    codes = _length_codes(lengths, straight)
    crossed, stalled = _built_path_checks(model, q, codes) if surfaces else (None, None)
    if crossed is not None:
        codes[crossed != ""] = CHECKS.index(THROUGH)
    out_lengths, out_arms = lengths.copy(), None if arms is None else arms.copy()
    rows = []
    for m in np.unique(np.nonzero(codes)[1]):
        frames = np.nonzero(codes[:, m])[0]
        repairable = repair and not isinstance(model.muscles[m].path, FunctionBasedPath)
        labels = (_repair_muscle(model, m, q, frames, straight[:, m], codes[:, m], out_lengths,
                                 out_arms) if repairable else [""] * frames.size)
        rows += [(int(n), model.muscles[m].name, CHECKS[codes[n, m]], "",
                  "" if crossed is None else crossed[n, m], float(lengths[n, m]),
                  float(straight[n, m]), label) for n, label in zip(frames, labels, strict=True)]
    if stalled is not None:
        rows += [(int(n), model.muscles[m].name, STALLED, "", stalled[n, m],
                  float(lengths[n, m]), float(straight[n, m]), "")
                 for n, m in zip(*np.nonzero(stalled != ""), strict=True) if codes[n, m] == 0]
    if out_arms is not None:
        rows += _arm_flags(model, out_arms, straight)
    rows += _range_flags(model, q, straight)
    flags = pd.DataFrame(rows, columns=COLUMNS).sort_values(["frame", "muscle"], kind="stable")
    return out_lengths, out_arms, PathChecks(tuple(model.muscle_names), len(q),
                                             flags.reset_index(drop=True))


def _straight_lengths(model: Model, q: np.ndarray) -> np.ndarray:
    from .compile import straight_lengths_at

    return straight_lengths_at(model, q)


def _built_path_checks(model: Model, q: np.ndarray, codes: np.ndarray):
    """(N, M) each: the surface each built path runs through, and the torus whose search
    stalled on it ("" where none), where the length passed."""
    crossed = np.full(codes.shape, "", dtype=object)
    stalled = np.full(codes.shape, "", dtype=object)
    for m in range(len(model.muscles)):
        frames = np.nonzero(codes[:, m] == 0)[0]
        if active_wraps(model, model.muscles[m].path) and frames.size:
            path = built_path(model, m, q[frames])
            crossed[frames, m] = crossings(model, m, path)
            stalled[frames, m] = stalled_searches(model, path)
    return crossed, stalled


def _repair_muscle(model, m, q, frames, straight, codes, lengths, arms) -> list[str]:
    """Repair muscle ``m`` at ``frames`` in ``lengths`` (N, M) and ``arms`` (N, M, C) in
    place; the candidate used per frame ("" where the built path is kept: it only ran through
    a surface, and no candidate is clear of them)."""
    new_lengths, new_arms, labels = repaired_paths(model, m, q[frames], straight[frames])
    keep = np.array([label.endswith(f"({NOT_CLEAR})") for label in labels]) & \
        (codes[frames] == CHECKS.index(THROUGH))
    lengths[frames[~keep], m] = new_lengths[~keep]
    if arms is not None:
        arms[frames[~keep], m] = new_arms[~keep]
    return ["" if k else label for k, label in zip(keep, labels, strict=True)]


def _length_codes(lengths: np.ndarray, straight: np.ndarray) -> np.ndarray:
    """(N, M) int8: the index in :data:`CHECKS` of the failed check per pair, 0 where the
    length passes."""
    codes = np.zeros(lengths.shape, np.int8)
    with np.errstate(invalid="ignore"):
        codes[lengths > LONGER * straight] = CHECKS.index(LONG)
        codes[lengths < straight - SHORTER] = CHECKS.index(SHORT)
        codes[lengths < 0] = CHECKS.index(NEGATIVE)
    codes[~np.isfinite(lengths)] = CHECKS.index(NOT_FINITE)
    return codes


def repaired_paths(model: Model, m: int, q: np.ndarray, straight: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Muscle ``m``'s repaired lengths (F,), moment arms (F, C) and the candidate used, at the
    postures ``q`` (F, C) whose paths failed; ``straight``: their straight-path lengths.
    Candidates that run through one of the muscle's surfaces are taken only where no other
    passes."""
    n_frames, n_coords = q.shape
    lengths, arms = np.full(n_frames, np.nan), np.full((n_frames, n_coords), np.nan)
    labels = [NO_CANDIDATE] * n_frames
    todo = np.ones(n_frames, bool)
    for clear in (True, False):
        for level in _candidate_levels(model, m):
            if not todo.any():
                break
            frames = np.nonzero(todo)[0]
            best = np.full(frames.size, np.inf)
            for label, kept, lifted in level:
                values, derivatives = _candidate(model, m, kept, lifted, q[frames])
                good = (_length_codes(values[:, None], straight[frames, None])[:, 0] == 0) \
                    & (values < best)
                if clear and good.any():
                    at = np.nonzero(good)[0]
                    good[at[_crossings(model, m, q[frames[at]], kept, lifted) != ""]] = False
                best[good] = values[good]
                lengths[frames[good]], arms[frames[good]] = values[good], derivatives[good]
                for k in frames[good]:
                    labels[k] = label if clear else f"{label} ({NOT_CLEAR})"
            todo[frames[np.isfinite(best)]] = False
    return lengths, arms, labels


def _crossings(model: Model, m: int, q: np.ndarray, kept: tuple[int, ...] | None,
               lifted: bool) -> np.ndarray:
    """(F,) the surface each posture's candidate path runs through, "" where none."""
    return crossed_surfaces(model, m, q, kept, _lifted(model, m) if lifted else None)


def _candidate_levels(model: Model, m: int):
    """Lists of (label, kept wraps, quadrants lifted) by the number of wraps kept, most first
    (the full set only with lifted quadrants: as it is, it failed); the straight path last."""
    wraps = active_wraps(model, model.muscles[m].path)
    for size in range(len(wraps), -1, -1):
        level = []
        for kept in itertools.combinations(range(len(wraps)), size):
            left_out = [wraps[i].wrap_object for i in range(len(wraps)) if i not in kept]
            if size == 0:
                level.append((STRAIGHT, kept, False))
            elif size < len(wraps):
                level.append((_label(left_out, False), kept, False))
            restricted = [wraps[i].wrap_object for i in kept
                          if model.wrap_object(wraps[i].wrap_object).quadrant != "all"]
            if restricted:
                level.append((_label(left_out, True, restricted), kept, True))
        yield level


def _label(left_out: list[str], lifted: bool, restricted: list[str] = ()) -> str:
    parts = []
    if left_out:
        parts.append(f"wrap{'s' if len(left_out) > 1 else ''} {', '.join(left_out)} left out")
    if lifted:
        parts.append(f"quadrant of {', '.join(restricted)} lifted")
    return "; ".join(parts)


def _candidate(model: Model, m: int, kept: tuple[int, ...], lifted: bool, q: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
    """(lengths (F,), moment arms (F, C)) of one of muscle ``m``'s candidates at postures q."""
    from .compile import wrap_subset_geometry_at

    if not lifted:
        return wrap_subset_geometry_at(model, m, kept, q)
    return wrap_subset_geometry_at(_lifted(model, m), m, kept, q, original=model)


@functools.lru_cache(maxsize=64)
def _lifted(model: Model, m: int) -> Model:
    """``model`` with the quadrant restriction of muscle ``m``'s wrap objects lifted."""
    names = {w.wrap_object for w in model.muscles[m].path.wraps}
    return replace(model, wrap_objects=tuple(replace(w, quadrant="all") if w.name in names
                                             else w for w in model.wrap_objects))


def _arm_flags(model: Model, arms: np.ndarray, straight: np.ndarray) -> list[tuple]:
    """Flag rows of moment arms above ARM_BOUND about rotational coordinates."""
    rotational = [i for i, c in enumerate(model.coordinates) if c.motion_type == "rotational"]
    with np.errstate(invalid="ignore"):
        large = np.abs(arms[:, :, rotational]) > ARM_BOUND
    return [(int(n), model.muscles[m].name, MOMENT_ARM, model.coordinates[rotational[c]].name,
             "", float(arms[n, m, rotational[c]]), float(straight[n, m]), "")
            for n, m, c in zip(*np.nonzero(large), strict=True)]


def _range_flags(model: Model, q: np.ndarray, straight: np.ndarray) -> list[tuple]:
    """Flag rows of fitted paths at postures outside the ranges they were fitted over, one per
    (frame, muscle, coordinate); ``value``: the coordinate's value (rad or m)."""
    rows = []
    for m, muscle in enumerate(model.muscles):
        path = muscle.path
        if not isinstance(path, FunctionBasedPath) or path.ranges is None:
            continue
        for name, (lo, hi) in zip(path.coordinates, path.ranges, strict=True):
            x = q[:, model.coordinate_index(name)]
            rows += [(int(n), muscle.name, OUTSIDE, name, "", float(x[n]), float(straight[n, m]),
                      "") for n in np.nonzero((x < lo - 1e-12) | (x > hi + 1e-12))[0]]
    return rows


def _muscle_lines(muscle: str, rows: pd.DataFrame, n_frames: int) -> list[str]:
    """The lines of one muscle's flags: repaired paths, paths kept as computed, moment arms,
    fitted paths outside their ranges."""
    out = []
    outside = rows[rows["check"] == OUTSIDE]
    rows = rows[rows["check"] != OUTSIDE]
    lengths = rows[rows["check"] != MOMENT_ARM]
    fixed, kept = lengths[lengths["repair"] != ""], lengths[lengths["repair"] == ""]
    if not fixed.empty:
        out.append(f"{muscle}: {fixed['frame'].nunique():,} of {n_frames:,} postures repaired: "
                   f"{_counts(fixed['check'])}; {_counts(fixed['repair'])}")
    if not kept.empty:
        out.append(f"{muscle}: path not repaired at {kept['frame'].nunique():,} of "
                   f"{n_frames:,} frames: {_counts(kept['check'])} (first: frame "
                   f"{int(kept['frame'].min())})")
    arms = rows[rows["check"] == MOMENT_ARM]
    if not arms.empty:
        worst = arms.loc[arms["value"].abs().idxmax()]
        out.append(f"{muscle}: moment arm above {ARM_BOUND} m at {arms['frame'].nunique():,} of "
                   f"{n_frames:,} postures, about {_counts(arms['coordinate'])} (largest "
                   f"{worst['value']:.3g} m about {worst['coordinate']}, frame "
                   f"{int(worst['frame'])})")
    if not outside.empty:
        out.append(f"{muscle}: {OUTSIDE} at {outside['frame'].nunique():,} of {n_frames:,} "
                   f"postures, in {_counts(outside['coordinate'])} (first: frame "
                   f"{int(outside['frame'].min())})")
    return out


def _frame_message(row) -> str:
    if row.check == OUTSIDE:
        return f"fitted path of {row.muscle} outside its range in {row.coordinate} ({row.value:.4g})"
    if row.check == MOMENT_ARM:
        return (f"moment arm of {row.muscle} about {row.coordinate} {row.value:.3g} m (above "
                f"{ARM_BOUND} m)")
    done = f"repaired: {row.repair}" if row.repair else "not repaired"
    check = f"{row.check} {row.surface}" if row.surface else row.check
    return f"path of {row.muscle} {check} ({row.value:.4g} m), {done}"


def no_flags(model: Model, n_frames: int) -> PathChecks:
    """The checks of ``n_frames`` frames at which nothing was flagged."""
    return PathChecks(tuple(model.muscle_names), n_frames, pd.DataFrame(columns=COLUMNS))


def trajectory_checks(model: Model, table: pd.DataFrame) -> PathChecks:
    """The checks, without repair, of the paths along a table of states (a column per free
    coordinate, rad or m; others at their defaults): what a simulation or an optimal control
    solution went through."""
    from .analysis.geometry import raw_geometry
    from .compile import compile_model

    if not model.muscles or table.empty:
        return no_flags(model, len(table))
    q = np.tile([c.default_value for c in model.coordinates], (len(table), 1))
    for name in table.columns:
        if name in model.coordinate_names:
            q[:, model.coordinate_index(name)] = table[name].to_numpy(float)
    lengths, arms = raw_geometry(compile_model(model), q)
    return check_paths(model, q, lengths, arms, repair=False)[2]


def _counts(values: pd.Series) -> str:
    return ", ".join(f"{name} ({count:,})" for name, count in Counter(values).most_common())
