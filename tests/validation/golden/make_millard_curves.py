"""Golden file: OpenSim 4.6's Millard curve objects (ActiveForceLengthCurve, FiberForceLengthCurve,
TendonForceLengthCurve, ForceVelocityCurve, ForceVelocityInverseCurve) evaluated, value and first
derivative, on a grid that runs past both ends of each curve's domain plus every segment join
and points 1e-9 either side of it (millard_curves.json). Parameter sets: OpenSim's defaults,
MoBL-ARMS's (every muscle of MOBL_ARMS_41.osim has the same), and others off the defaults,
including fibre and tendon curves whose optional properties OpenSim computes.

The joins come from brachium's control points, so this runs in the dev environment and starts
OpenSim in its own process (bench/opensim_curves_worker.py; needs `pip install opensim==4.6`):

    python tests/validation/golden/make_millard_curves.py
"""

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from brachium.model import (
    ActiveForceLengthCurve,
    FiberForceLengthCurve,
    ForceVelocityCurve,
    TendonForceLengthCurve,
)
from brachium.muscle import millard2012

HERE = Path(__file__).resolve().parent
WORKER = HERE.parents[2] / "bench" / "opensim_curves_worker.py"
GRID_POINTS = 60

# (OpenSim class, constructor arguments in dataclass field order, grid range)
CASES = [
    ("ActiveForceLengthCurve", [0.4441, 0.73, 1.8123, 0.8616, 0.1], (0.0, 2.2)),
    ("ActiveForceLengthCurve", [0.4327, 0.728, 1.595, 0.4613, 0.0], (0.0, 2.2)),
    ("ActiveForceLengthCurve", [0.5, 0.8, 1.6, 0.3, 0.05], (0.0, 2.2)),
    ("FiberForceLengthCurve", [0.0, 0.6405, 0.0751, 6.3163, 0.6658], (0.8, 1.9)),
    ("FiberForceLengthCurve", [-0.05, 0.5], (0.8, 1.9)),
    ("TendonForceLengthCurve", [0.033, 37.393, 0.2255, 0.4504], (0.98, 1.06)),
    ("TendonForceLengthCurve", [0.049], (0.98, 1.08)),
    ("ForceVelocityCurve", [0.0, 0.25, 5.0, 0.0, 0.15, 1.4, 0.6, 0.9], (-1.3, 1.3)),
    ("ForceVelocityCurve", [0.05, 0.2, 4.0, 0.05, 0.1, 1.6, 0.3, 0.7], (-1.3, 1.3)),
    ("ForceVelocityInverseCurve", [0.125, 0.25, 5.0, 0.075, 0.15, 1.4, 0.6, 0.9], (-0.2, 1.6)),
]


def brachium_curve(name, args):
    """brachium's curve for an OpenSim class and its constructor arguments."""
    if name == "ActiveForceLengthCurve":
        return millard2012.active_force_length_curve(ActiveForceLengthCurve(*args))
    if name == "FiberForceLengthCurve":
        return millard2012.fiber_force_length_curve(FiberForceLengthCurve(*args))
    if name == "TendonForceLengthCurve":
        return millard2012.tendon_force_length_curve(TendonForceLengthCurve(*args))
    return millard2012.force_velocity_curve(ForceVelocityCurve(*args),
                                            inverse=name == "ForceVelocityInverseCurve")


def main():
    cases = []
    for name, args, (lo, hi) in CASES:
        joins = np.unique(brachium_curve(name, args).x_points[:, [0, 5]])
        x = np.concatenate([np.linspace(lo, hi, GRID_POINTS), joins, joins - 1e-9, joins + 1e-9])
        cases.append({"curve": name, "args": args, "x": np.sort(x).tolist()})
    with tempfile.TemporaryDirectory() as tmp:
        inp, out = Path(tmp) / "cases.json", Path(tmp) / "out.json"
        inp.write_text(json.dumps(cases))
        subprocess.run([sys.executable, str(WORKER), str(inp), str(out)], check=True)
        (HERE / "millard_curves.json").write_text(out.read_text())


if __name__ == "__main__":
    main()
