"""Golden file: OpenSim Moco 4.6's minimum-time arm26 elbow flexion with compliant tendons.

The problem of bench/moco_min_time_worker.py --compliant (shoulder welded, DeGrooteFregly2016
muscles with implicit compliant tendons, fibre damping 0, activation smoothing 0.1, t_f +
0.01 ∫Σe² dt, 40 Hermite-Simpson intervals, rest at 0.1 rad to rest at 1.6 rad, activations and
tendon forces free at both ends). Moco takes about 20 minutes on 2 cores (512 IPOPT
iterations), so the test compares against this file rather than running Moco. Records Moco's
summary (final time, iterations, status, solve time) and each muscle's activation, normalised
tendon force and fibre length (m) at the first and last mesh points.

Run (needs `pip install opensim==4.6`):
    python tests/validation/golden/make_moco_min_time_compliant.py ../shared/reference/models/arm26.osim
or, from a worker run already made:  ... --csv moco.csv --summary summary.json
"""

import argparse
import csv
import json
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
WORKER = HERE.parents[2] / "bench" / "moco_min_time_worker.py"
FIELDS = ("activation", "normalized_tendon_force", "fiber_length")


def run_worker(model: str, work: Path) -> tuple[Path, dict]:
    done = subprocess.run([sys.executable, str(WORKER), "--model", model, "--intervals", "40",
                           "--compliant", "--out", str(work / "moco.csv")], cwd=work,
                          capture_output=True, text=True, check=True)
    return work / "moco.csv", json.loads(done.stdout.strip().splitlines()[-1])


def golden(table: Path, summary: dict) -> dict:
    rows = list(csv.DictReader(table.open()))
    muscles = [k.removesuffix(".fiber_length") for k in rows[0] if k.endswith(".fiber_length")]
    ends = {"start": rows[0], "end": rows[-1]}
    return {**{k: summary[k] for k in ("final_time", "iterations", "status", "solve_seconds",
                                       "intervals")},
            **{where: {m: {f: float(row[f"{m}.{f}"]) for f in FIELDS} for m in muscles}
               for where, row in ends.items()}}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("model", nargs="?")
    parser.add_argument("--csv", type=Path)
    parser.add_argument("--summary", type=Path)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as work:
        if args.csv:
            table, summary = args.csv, json.loads(args.summary.read_text())
        else:
            table, summary = run_worker(args.model, Path(work))
        data = golden(table, summary)
    (HERE / "moco_min_time_compliant.json").write_text(json.dumps(data, indent=1) + "\n")


if __name__ == "__main__":
    main()
