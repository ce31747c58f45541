"""docs/performance.md is what the benchmarks recorded (bench/results/*.json): written by
``python bench/run_all.py``, never by hand, so its tables cannot drift from the benchmarks."""

from __future__ import annotations

import importlib.util
import json
import sys

from .conftest import REPO


def _run_all():
    if str(REPO / "bench") not in sys.path:       # as when run from bench/: its results module
        sys.path.insert(0, str(REPO / "bench"))
    spec = importlib.util.spec_from_file_location("run_all", REPO / "bench" / "run_all.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_page_is_rendered_from_the_records():
    run_all = _run_all()
    assert (REPO / "docs" / "performance.md").read_text() == run_all.render(), (
        "docs/performance.md differs from bench/results/*.json: run python bench/run_all.py "
        "--markdown (or the benchmarks)")


def test_every_benchmark_has_a_record_with_its_machine():
    run_all = _run_all()
    names = {path.stem for path in (REPO / "bench" / "results").glob("*.json")}
    assert set(run_all.ORDER) <= names, f"no record yet: {sorted(set(run_all.ORDER) - names)}"
    for name in names:
        record = json.loads((REPO / "bench" / "results" / f"{name}.json").read_text())
        assert record["machine"]["cpu"] and record["machine"]["date"], name
        script = record["command"].split()[1]
        assert (REPO / script).is_file(), f"{name}: {script} is not a benchmark here"
        assert all(len(row) == len(record["columns"]) for row in record["rows"]), name
