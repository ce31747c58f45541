"""Run every benchmark (brachium and OpenSim 4.6 in the same run) and write docs/performance.md
from their records (bench/results/*.json), so that the page shows what they measured.

Run:  python bench/run_all.py                  # every benchmark, then the page (about 40 min here)
      python bench/run_all.py --only geometry,forward
      python bench/run_all.py --markdown       # only the page, from the records there are
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from results import markdown_table

HERE = Path(__file__).resolve().parent
PAGE = HERE.parent / "docs" / "performance.md"
RESULTS = HERE / "results"
BENCHES = {
    "cold_start": ["cold_start.py"],
    "geometry": ["geometry.py"],
    "mobl_geometry": ["mobl_geometry.py"],
    "static_optimization": ["static_optimization.py", "--mobl"],
    "ik_id": ["ik_id.py"],
    "forward": ["forward.py"],
    "strength": ["strength.py"],
    "ballistic": ["ballistic.py"],
    "path_fit": ["path_fit.py"],
    "qp_solvers": ["qp_solvers.py"],
}
"""Benchmark -> its command line (scripts in bench/); each writes one or more records."""
ORDER = ["cold_start", "geometry", "mobl_geometry", "static_optimization",
         "static_optimization_mobl", "ik_id", "forward", "strength", "ballistic", "path_fit",
         "qp_solvers"]
"""The records in the page's order."""

INTRO = """# Performance

Each table is the last run of one benchmark in `bench/`, which times brachium and OpenSim 4.6
on the same work in the same run (OpenSim in a worker process of its own). Ratios are
OpenSim's time over brachium's. First calls, in fresh processes, come first; the tables after
them time the work inside one process, where "first call" includes building (and with
`jit=True` compiling) the model's functions.

This page is written by `python bench/run_all.py` (every benchmark, then the page; about 40
minutes on the project machine) from the records the benchmarks leave in
`bench/results/*.json`; `python bench/run_all.py --markdown` writes it again from the records
alone, and a test checks that the page is what the records say. Rerun one benchmark with the
command under its table. Earlier measurements are in the [changelog](changelog.md).
"""


def records() -> list[dict]:
    found = {path.stem: json.loads(path.read_text()) for path in sorted(RESULTS.glob("*.json"))}
    return [found[name] for name in ORDER if name in found] + [
        record for name, record in found.items() if name not in ORDER]


def render() -> str:
    parts = [INTRO]
    for record in records():
        m = record["machine"]
        versions = ", ".join(f"{k} {m[k]}" for k in ("brachium", "casadi", "opensim") if m.get(k))
        parts.append(f"## {record['title']}\n\n`{record['command']}`: {m['date']}, {m['cpu']}, "
                     f"{m['cores']} cores, {m['system']}, Python {m['python']}, {versions}.\n")
        parts.append(markdown_table(record["columns"], record["rows"]) + "\n")
        if record["notes"]:
            parts.append("\n".join(f"- {note}" for note in record["notes"]) + "\n")
    return "\n".join(parts)


def write_page() -> None:
    with tempfile.NamedTemporaryFile("w", dir=PAGE.parent, delete=False, suffix=".tmp") as out:
        out.write(render())
    os.replace(out.name, PAGE)
    print(f"wrote {PAGE}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", help="comma-separated benchmarks: " + ", ".join(BENCHES))
    parser.add_argument("--markdown", action="store_true", help="only write the page")
    parser.add_argument("--reference", type=Path)
    args = parser.parse_args()
    if not args.markdown:
        names = args.only.split(",") if args.only else list(BENCHES)
        unknown = sorted(set(names) - set(BENCHES))
        if unknown:
            sys.exit(f"unknown benchmark(s) {unknown}; choose from {', '.join(BENCHES)}")
        for name in names:
            script, *options = BENCHES[name]
            if args.reference:
                options += ["--reference", str(args.reference)]
            print(f"== {name}", flush=True)
            done = subprocess.run([sys.executable, script, *options], cwd=HERE)
            if done.returncode != 0:
                sys.exit(f"{name} failed (exit {done.returncode}); the page is not written")
    write_page()


if __name__ == "__main__":
    main()
