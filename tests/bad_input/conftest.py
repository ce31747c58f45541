"""The bad-input corpus: files made once per session from ../shared/reference, an output folder
per case, and a limit on every case's time (a hang is a failure, not a stuck suite)."""

from __future__ import annotations

import os
import signal
from contextlib import contextmanager

import pytest

from .builders import BUILDERS
from .files import Files
from .oracles import Oracles

CASE_SECONDS = 120


@pytest.fixture(scope="session")
def corpus_files(reference, tmp_path_factory):
    return Files(reference, tmp_path_factory.mktemp("corpus_inputs"), BUILDERS)


@pytest.fixture(scope="session")
def oracles(reference):
    return Oracles(reference)


@pytest.fixture(autouse=True)
def usual_umask():
    """Cases run with the common umask 022, whatever the runner's."""
    previous = os.umask(0o022)
    yield
    os.umask(previous)


@contextmanager
def time_limit(seconds: int = CASE_SECONDS):
    """A case that runs longer than ``seconds`` fails (SIGALRM; main thread)."""
    def expired(signum, frame):
        raise TimeoutError(f"case ran longer than {seconds} s: a hang")
    previous = signal.signal(signal.SIGALRM, expired)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
