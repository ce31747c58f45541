"""Shared fixtures: where the reference data lives, and skips that CI turns into failures.

Tests that need ``../shared/reference`` (OpenSim models and outputs) skip on a user's machine
when it is absent; with BRACHIUM_REQUIRE_REFERENCE=1 (set by .ci/run) they fail instead.
Likewise tests that need the ``opensim`` package and BRACHIUM_REQUIRE_OPENSIM=1, and tests of
native code (a C compiler, four-lane AVX2 code, CasADi's CVODES plugin) and
BRACHIUM_REQUIRE_JIT=1, which also makes the library raise where ``jit=True`` would fall back
to the virtual machine (``native.shared_library.jit_fallback``); the session then starts by saying which of
the three is missing. The documentation site's tests (the docs extra, Chromium) fail instead of
skipping under BRACHIUM_REQUIRE_DOCS=1.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
REFERENCE = Path(os.environ.get("BRACHIUM_REFERENCE", REPO.parent / "shared" / "reference"))


def _require(flag: str) -> bool:
    return os.environ.get(flag, "") not in ("", "0")


def _skip_or_fail(flag: str, message: str):
    if _require(flag):
        pytest.fail(f"{message} ({flag} is set)")
    pytest.skip(message)


def missing_native_code() -> list[str]:
    """What ``jit=True`` needs that this machine lacks (empty where it has it all)."""
    from brachium.motion import cvodes_adams
    from brachium.native import compiler
    from brachium.native.simd import simd_available

    missing = []
    if compiler() is None:
        missing.append("a C compiler (gcc, cc or clang) on PATH")
    if not simd_available():
        missing.append("four-lane machine code (x86-64 with AVX2, a C compiler, glibc's libmvec)")
    if not cvodes_adams.available():
        missing.append("CasADi's CVODES plugin libraries with the SUNDIALS 2.x interface")
    return missing


def pytest_sessionstart(session):
    if _require("BRACHIUM_REQUIRE_JIT") and (missing := missing_native_code()):
        pytest.exit("BRACHIUM_REQUIRE_JIT is set but this machine lacks: " + "; ".join(missing),
                    returncode=3)


@pytest.fixture(scope="session")
def c_compiler():
    """Skip (fail under BRACHIUM_REQUIRE_JIT) without a C compiler."""
    from brachium.native import compiler

    if compiler() is None:
        _skip_or_fail("BRACHIUM_REQUIRE_JIT", "no C compiler (gcc, cc or clang) on PATH")


@pytest.fixture(scope="session")
def simd(c_compiler):
    """Skip (fail under BRACHIUM_REQUIRE_JIT) where four-lane AVX2 code cannot be built."""
    from brachium.native.simd import simd_available

    if not simd_available():
        _skip_or_fail("BRACHIUM_REQUIRE_JIT", "no four-lane machine code (x86-64 with AVX2 and "
                      "glibc's libmvec needed)")


@pytest.fixture(scope="session")
def cvodes_plugin(c_compiler):
    """Skip (fail under BRACHIUM_REQUIRE_JIT) without CasADi's CVODES plugin libraries."""
    from brachium.motion import cvodes_adams

    if not cvodes_adams.available():
        _skip_or_fail("BRACHIUM_REQUIRE_JIT", "CasADi's CVODES plugin libraries "
                      f"{cvodes_adams.PLUGIN} with the SUNDIALS 2.x interface not found")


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
def arm26_bra(arm26):
    """arm26 with BRA alone (over its cylinder): for compiled forward simulation, whose
    right-hand side compiles in seconds instead of the whole model's 70-90 s."""
    from dataclasses import replace

    return replace(arm26, muscles=(arm26.muscle("BRA"),))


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


def opensim_geometry(opensim_python: str, model_file: Path, q: np.ndarray, folder: Path
                     ) -> np.ndarray:
    """OpenSim 4.6's lengths and moment arms (N, M, 1 + C) of the model file at postures q
    (N, C), from bench/opensim_geometry_worker.py run in its own process."""
    np.save(folder / "q.npy", q)
    subprocess.run([opensim_python, str(REPO / "bench" / "opensim_geometry_worker.py"),
                    str(model_file), str(folder / "q.npy"), str(folder / "out.npy")],
                   check=True, capture_output=True)
    return np.load(folder / "out.npy")
