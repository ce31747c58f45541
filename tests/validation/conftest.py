"""Shared fixtures of the validation tests: models that are slow to compile, loaded once."""

import datetime
import functools
import json
import os
import platform
import tempfile
import warnings
from pathlib import Path

import pytest

import brachium


@pytest.fixture(scope="session")
def mobl_model(reference):
    """MoBL-ARMS 4.1 (../shared/reference/models/MOBL_ARMS_41.osim), read once; its compiled
    functions are cached per model, so tests sharing it compile it once (about a minute)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")        # unsupported CoordinateLimitForces are skipped
        return brachium.load_model(reference / "models" / "MOBL_ARMS_41.osim")


@pytest.fixture(scope="session")
def wrist_model(reference):
    """OpenSim's wrist model (../shared/reference/models/wrist.osim), read once."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return brachium.load_model(reference / "models" / "wrist.osim")


# --- the Validation page's table (docs/validation.md), from what these tests measure ---------

RECORD = Path(__file__).with_name("measured.json")
RECORDING = "BRACHIUM_RECORD_VALIDATION"
_measured: list[dict] = []


def recording() -> bool:
    return os.environ.get(RECORDING, "") not in ("", "0")


@pytest.fixture
def measured(request):
    """``measured(quantity, value, oracle=..., tolerance=...)``: one row of the Validation
    page's table, from the test that checks it. Under BRACHIUM_RECORD_VALIDATION=1 the session
    writes the rows to tests/validation/measured.json (``python docs/evidence.py`` then renders
    the page's table); otherwise each row must be in that record with the same oracle and
    tolerance, so a changed check cannot leave the page behind."""
    test = f"{request.node.path.relative_to(Path(__file__).parents[2])}::{request.node.name}"

    def record(quantity: str, value: str, *, oracle: str, tolerance: str) -> None:
        row = {"quantity": quantity, "oracle": oracle, "tolerance": tolerance, "measured": value,
               "test": test}
        _measured.append(row)
        if recording():
            return
        old = _recorded().get((test, quantity))
        assert old is not None and (old["oracle"], old["tolerance"]) == (oracle, tolerance), (
            f"{test}: '{quantity}' is not in {RECORD.name} as checked here; renew it: "
            f"{RECORDING}=1 python -m pytest tests/validation, then python docs/evidence.py")

    return record


@functools.cache
def _recorded() -> dict[tuple[str, str], dict]:
    """The record's rows by (test, quantity), read once per session."""
    try:
        rows = json.loads(RECORD.read_text())["rows"]
    except FileNotFoundError:
        return {}
    return {(r["test"], r["quantity"]): r for r in rows}


def pytest_sessionfinish(session, exitstatus):
    if not (recording() and _measured and exitstatus == 0):
        return
    rows = dict(_recorded())
    rows.update({(r["test"], r["quantity"]): r for r in _measured})
    data = {"date": datetime.date.today().isoformat(), "machine": platform.platform(),
            "rows": sorted(rows.values(), key=lambda r: (r["test"], r["quantity"]))}
    with tempfile.NamedTemporaryFile("w", dir=RECORD.parent, delete=False, suffix=".tmp") as out:
        json.dump(data, out, indent=1, ensure_ascii=False)
    os.replace(out.name, RECORD)
