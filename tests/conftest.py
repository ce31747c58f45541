"""Shared fixtures: where the reference data lives, and skips that CI turns into failures.

Tests that need ``../shared/reference`` (OpenSim models and outputs) skip on a user's machine
when it is absent; with BRACHIUM_REQUIRE_REFERENCE=1 (set by .ci/run) they fail instead.
Likewise tests that need the ``opensim`` package and BRACHIUM_REQUIRE_OPENSIM=1.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
REFERENCE = Path(os.environ.get("BRACHIUM_REFERENCE", REPO.parent / "shared" / "reference"))


def _require(flag: str) -> bool:
    return os.environ.get(flag, "") not in ("", "0")


@pytest.fixture(scope="session")
def reference() -> Path:
    """The shared reference folder (models/, opensim/, arm26/)."""
    if not (REFERENCE / "models" / "arm26.osim").is_file():
        message = f"reference data not found at {REFERENCE} (set BRACHIUM_REFERENCE)"
        if _require("BRACHIUM_REQUIRE_REFERENCE"):
            pytest.fail(message)
        pytest.skip(message)
    return REFERENCE


@pytest.fixture(scope="session")
def arm26(reference):
    import brachium

    return brachium.load_model(reference / "models" / "arm26.osim")


@pytest.fixture(scope="session")
def opensim_python() -> str:
    """A Python that can import opensim, for cross-checks run in a separate process (opensim's
    bundled libcasadi cannot share a process with the casadi wheel); skipped, or failed in CI,
    if opensim is not installed."""
    probe = subprocess.run([sys.executable, "-c", "import opensim"], capture_output=True)
    if probe.returncode != 0:
        message = "opensim is not installed (pip install 'brachium[opensim]')"
        if _require("BRACHIUM_REQUIRE_OPENSIM"):
            pytest.fail(message)
        pytest.skip(message)
    return sys.executable
