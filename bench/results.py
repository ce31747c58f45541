"""Benchmark results as records: each benchmark prints its table and keeps it in
bench/results/<name>.json (with the machine and the command), and ``bench/run_all.py`` writes
docs/performance.md from those records, so the page shows what the benchmarks measured.

Imported as ``results`` when a script runs from bench/."""

from __future__ import annotations

import datetime
import importlib.metadata
import json
import os
import platform
import sys
import tempfile
from pathlib import Path

RESULTS = Path(__file__).with_name("results")


def machine() -> dict:
    """What the numbers were measured on."""
    cpu = next((line.split(":", 1)[1].strip() for line in _cpuinfo() if line.startswith(
        "model name")), platform.processor() or platform.machine())
    return {"cpu": cpu, "cores": os.cpu_count(), "system": f"{platform.system()} "
            f"{platform.machine()}", "python": platform.python_version(),
            "brachium": _version("brachium"), "casadi": _version("casadi"),
            "opensim": _version("opensim"), "date": datetime.date.today().isoformat()}


def publish(name: str, title: str, columns: list[str], rows: list[list], *,
            notes: list[str] = ()) -> Path:
    """Print the table (Markdown) and keep it as bench/results/``name``.json (atomically)."""
    rows = [[_cell(value) for value in row] for row in rows]
    print(f"\n{title}\n\n" + markdown_table(columns, rows))
    for note in notes:
        print(f"- {note}")
    record = {"name": name, "title": title, "command": command(), "machine": machine(),
              "columns": columns, "rows": rows, "notes": list(notes)}
    RESULTS.mkdir(exist_ok=True)
    with tempfile.NamedTemporaryFile("w", dir=RESULTS, delete=False, suffix=".tmp") as out:
        json.dump(record, out, indent=1, ensure_ascii=False)
    target = RESULTS / f"{name}.json"
    os.replace(out.name, target)
    return target


def markdown_table(columns: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def ratio(theirs: float | None, ours: float | None) -> str:
    """OpenSim's time over brachium's, e.g. '32.1×' ('—' where either is missing)."""
    if not theirs or not ours:
        return "—"
    return times(theirs / ours)


def times(value: float) -> str:
    """A ratio as '32.1×', '226×' or '0.034×' (two significant digits below 0.1)."""
    if value >= 100:
        return f"{value:.0f}×"
    return f"{value:.1f}×" if value >= 0.1 else f"{value:.2g}×"


def seconds(value: float | None) -> str:
    """A duration with a sensible unit."""
    if value is None:
        return "—"
    if value >= 1:
        return f"{value:.2f} s"
    if value >= 1e-3:
        return f"{value * 1e3:.2f} ms"
    return f"{value * 1e6:.2f} µs"


def command() -> str:
    script = Path(sys.argv[0]).resolve()
    try:
        script = script.relative_to(Path(__file__).resolve().parents[1])
    except ValueError:
        pass
    return " ".join(["python", str(script), *sys.argv[1:]])


def _cell(value) -> str:
    return value if isinstance(value, str) else f"{value:g}" if isinstance(value, float) else str(
        value)


def _version(package: str) -> str | None:
    try:
        return importlib.metadata.version(package)
    except importlib.metadata.PackageNotFoundError:
        return None


def _cpuinfo() -> list[str]:
    try:
        return Path("/proc/cpuinfo").read_text().splitlines()
    except OSError:
        return []
