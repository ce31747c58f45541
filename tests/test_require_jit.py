"""BRACHIUM_REQUIRE_JIT: native code that cannot be built is an error, never a silent fallback
to the virtual machine, and a test session on such a machine fails at once, naming what is
missing."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings

import numpy as np
import pytest

import brachium
from brachium import native
from brachium.compile import compile_model
from brachium.errors import BrachiumWarning, SolverError

from .conftest import REPO
from .test_geometry import hinge_model


@pytest.fixture
def no_compiler(monkeypatch):
    monkeypatch.setattr(native, "compiler", lambda: None)
    monkeypatch.setattr("brachium.compile.compiler", lambda: None)
    monkeypatch.setattr("brachium.compile.simd_available", lambda: False)
    compile_model.cache_clear()
    yield
    compile_model.cache_clear()


def test_without_a_compiler_jit_warns_and_gives_the_same_numbers(no_compiler, monkeypatch):
    monkeypatch.delenv(native.REQUIRE_JIT, raising=False)
    model, q = hinge_model(), np.linspace(0, 2, 7)[:, None]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        arms = brachium.moment_arms(model, q, jit=True)
    assert compile_model(model, jit=True).backend == "vm"
    assert [str(w.message) for w in caught if w.category is BrachiumWarning] == [
        "jit=True: no C compiler (gcc, cc or clang) on PATH; muscle geometry runs on CasADi's "
        "virtual machine (same numbers, slower)"]
    np.testing.assert_array_equal(arms, brachium.moment_arms(model, q, jit=False))


def test_without_a_compiler_jit_is_an_error_where_required(no_compiler, monkeypatch):
    monkeypatch.setenv(native.REQUIRE_JIT, "1")
    with pytest.raises(SolverError, match=r"no C compiler .*\(BRACHIUM_REQUIRE_JIT is set\)"):
        brachium.moment_arms(hinge_model(), [[0.5]], jit=True)


def test_a_session_without_native_code_fails_at_once_naming_what_is_missing(tmp_path):
    """A C compiler is looked up on PATH: with an empty PATH, pytest stops before any test with
    exit code 3 and the list."""
    environment = {**os.environ, "PATH": str(tmp_path), "BRACHIUM_REQUIRE_JIT": "1"}
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                           "tests/test_functions.py"], cwd=REPO, env=environment,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 3, done.stdout + done.stderr
    assert ("BRACHIUM_REQUIRE_JIT is set but this machine lacks: a C compiler (gcc, cc or clang) "
            "on PATH; four-lane machine code") in done.stdout + done.stderr
