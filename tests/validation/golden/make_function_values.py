"""Golden file: OpenSim 4.6's SimmSpline and PiecewiseLinearFunction values, inside and outside
their knots, for random knot sets of 2-8 points (function_values.json).

Run (needs `pip install opensim==4.6`):  python tests/validation/golden/make_function_values.py
"""

import json
from pathlib import Path

import numpy as np
import opensim as osim

rng = np.random.default_rng(0)
rows = []
for n in (2, 3, 4, 5, 8):
    x = np.sort(rng.uniform(-2, 2, n)) + np.arange(n) * 0.05
    y = rng.normal(size=n)
    u = np.linspace(x[0] - 0.7, x[-1] + 0.7, 41)
    row = {"x": x.tolist(), "y": y.tolist(), "u": u.tolist()}
    for cls in ("SimmSpline", "PiecewiseLinearFunction"):
        f = getattr(osim, cls)()
        for a, b in zip(x, y, strict=True):
            f.addPoint(float(a), float(b))
        v = osim.Vector(1, 0.0)
        values = []
        for t in u:
            v.set(0, float(t))
            values.append(f.calcValue(v))
        row[cls] = values
    rows.append(row)
Path(__file__).with_name("function_values.json").write_text(json.dumps(rows))
