"""Oracles for the corpus's right answers: OpenSim's own outputs in ``../shared/reference`` and
clean runs of the same work on the unmodified files (computed once per session)."""

from __future__ import annotations

import functools
import os
import stat
from pathlib import Path

import numpy as np
import pandas as pd

import brachium
from brachium.io import read_storage

from . import files as f

ID_FILTERED = "arm26/OutputReference/InverseDynamics/FilteredResults/arm26_InverseDynamics.sto"
ID_UNFILTERED = "arm26/OutputReference/InverseDynamics/UnfilteredResults/arm26_InverseDynamics.sto"
ID_DROPPED_RMS = 0.05      # N·m: the bound for ID with every 5th frame dropped


class Context:
    """A case's files, its own output folder, and the session's oracles."""

    def __init__(self, files, out: Path, oracles: Oracles):
        self.files, self.out, self.oracles = files, out, oracles

    def path(self, name: str) -> Path:
        return Path(self.files[name])


class Oracles:
    """Clean runs on the reference files, once each."""

    def __init__(self, reference: Path):
        self.reference = reference

    @functools.cached_property
    def arm26(self):
        return brachium.load_model(self.reference / f.ARM26)

    @functools.cached_property
    def motion(self) -> pd.DataFrame:
        return read_storage(self.reference / f.IK_MOT)

    @functools.cached_property
    def inverse_dynamics(self) -> pd.DataFrame:
        return brachium.inverse_dynamics(self.arm26, self.motion)

    def opensim(self, relative: str) -> pd.DataFrame:
        return read_storage(self.reference / relative)


def id_matches(reference, atol: float, output: str = "id.sto", rows=None):
    """The written inverse dynamics equal ``reference(context)`` (at its times, or ``rows``)
    within ``atol`` N·m RMS per coordinate."""
    def check(result, context):
        ours = read_storage(context.out / output)
        theirs = reference(context)
        if rows is not None:
            theirs = theirs.iloc[rows(len(theirs))]
        theirs = theirs.loc[[t for t in theirs.index if np.isclose(ours.index, t, atol=1e-6).any()]]
        assert len(theirs) >= 6 and len(ours) == len(theirs), (len(ours), len(theirs))
        error = ours.to_numpy() - theirs.to_numpy()
        rms = np.sqrt((error**2).mean(axis=0))
        assert (rms < atol).all(), rms
    return check


def clean_id(context):
    return context.oracles.inverse_dynamics


def opensim_unfiltered(context):
    return context.oracles.opensim(ID_UNFILTERED)


def opensim_filtered(context):
    return context.oracles.opensim(ID_FILTERED)


def files_written(*names: str):
    def check(result, context):
        for name in names:
            path = context.out / name
            assert path.is_file(), f"{path} missing"
    return check


def nothing_written(result, context):
    assert not context.out.exists() or not any(context.out.iterdir()), \
        f"{context.out} holds {sorted(p.name for p in context.out.iterdir())}"


def mode_follows_umask(*names: str):
    """The files have 0666 less the umask (the corpus runs with umask 022: 0644)."""
    def check(result, context):
        umask = os.umask(0)
        os.umask(umask)
        for name in names:
            mode = stat.S_IMODE((context.out / name).stat().st_mode)
            assert mode == 0o666 & ~umask, oct(mode)
    return check


def table_close(name: str, reference, atol: float):
    """``context.out / name`` (a .sto or .csv) equals ``reference(context)`` within atol."""
    def check(result, context):
        path = context.out / name
        ours = read_storage(path) if path.suffix in (".sto", ".mot") else pd.read_csv(path)
        theirs = reference(context)
        np.testing.assert_allclose(ours.to_numpy(float), theirs.to_numpy(float), atol=atol)
    return check


def output_has(*patterns: str):
    def check(result, context):
        for pattern in patterns:
            assert pattern in result.output, f"{pattern!r} not in:\n{result.output}"
    return check


def at_most_warnings(count: int):
    """Repeated warnings are summarised: no more than ``count`` warning lines."""
    def check(result, context):
        lines = [line for line in result.output.splitlines() if line.startswith("warning: ")]
        assert len(lines) <= count, "\n".join(lines)
    return check
