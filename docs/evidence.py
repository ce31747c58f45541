"""Write the Validation page's table (docs/validation.md, between its markers) from what the
validation tests measured (tests/validation/measured.json, written by
``BRACHIUM_RECORD_VALIDATION=1 python -m pytest tests/validation``).

Run:  python docs/evidence.py
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RECORD = ROOT / "tests" / "validation" / "measured.json"
PAGE = ROOT / "docs" / "validation.md"
BEGIN = "<!-- measured: written by python docs/evidence.py from tests/validation/measured.json -->"
END = "<!-- end of measured -->"


def table() -> str:
    """The Markdown table: quantity, oracle, tolerance, measured, test."""
    record = json.loads(RECORD.read_text())
    lines = [f"Measured {record['date']} ({record['machine']}) by the tests named.", "",
             "| quantity | oracle | tolerance | measured | test |", "|---|---|---|---|---|"]
    for row in record["rows"]:
        lines.append(f"| {row['quantity']} | {row['oracle']} | {row['tolerance']} | "
                     f"{row['measured']} | `{row['test']}` |")
    return "\n".join(lines)


def rendered(page: str) -> str:
    """``page`` with the text between the markers replaced by :func:`table`."""
    before, rest = page.split(BEGIN, 1)
    _, after = rest.split(END, 1)
    return f"{before}{BEGIN}\n{table()}\n{END}{after}"


def main():
    text = rendered(PAGE.read_text())
    with tempfile.NamedTemporaryFile("w", dir=PAGE.parent, delete=False, suffix=".tmp") as out:
        out.write(text)
    os.replace(out.name, PAGE)
    print(f"wrote {PAGE}")


if __name__ == "__main__":
    main()
