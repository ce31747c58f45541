"""Golden file: arm26 path lengths recomputed from OpenSim 4.6's own final wrapped path.

OpenSim's GeometryPath::getLength can disagree with the path it has just built (TRIlong at
shoulder 90 deg: reported 329.51 mm, while its own final points and surface arcs sum to
325.73 mm): the reported value is not the length of the path. This script records, for the
postures of ../shared/reference/opensim/arm26_geometry.csv and arm26_momentarm_fdcheck.csv,
both the reported length and the sum over OpenSim's current path (straight segments between
consecutive points, the wrap point's surface length between the two points of one wrap), and
-dL/dq by central differences (h = 0.01 deg) of that sum.

Run (needs `pip install opensim==4.6`; not importable beside casadi in one process):
    python tests/validation/golden/make_arm26_path_lengths.py ../shared/reference/models/arm26.osim
"""

import csv
import math
import sys
from pathlib import Path

import opensim as osim

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "bench"))
from opensim_geometry_worker import path_sum  # noqa: E402

H = math.radians(0.01)


def main(model_path):
    osim.Logger.setLevelString("error")
    model = osim.Model(model_path)
    state = model.initSystem()
    coords = [model.getCoordinateSet().get(i) for i in range(2)]
    muscles = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]

    def at(q):
        for c, v in zip(coords, q, strict=True):
            c.setValue(state, v, False)
        model.realizePosition(state)

    rows = []
    for sh in (0.0, 45.0, 90.0):
        for el in range(0, 131, 5):
            q = [math.radians(sh), math.radians(el)]
            at(q)
            base = {m.getName(): (m.getLength(state), path_sum(m.getGeometryPath(), state))
                    for m in muscles}
            for k, cname in enumerate(("r_shoulder_elev", "r_elbow_flex")):
                plus, minus = list(q), list(q)
                plus[k] += H
                minus[k] -= H
                at(plus)
                lp = {m.getName(): path_sum(m.getGeometryPath(), state) for m in muscles}
                at(minus)
                lm = {m.getName(): path_sum(m.getGeometryPath(), state) for m in muscles}
                for m in muscles:
                    n = m.getName()
                    rows.append([sh, float(el), n, cname, base[n][0], base[n][1],
                                 -(lp[n] - lm[n]) / (2 * H)])
    out = Path(__file__).with_name("arm26_path_lengths.csv")
    with out.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["shoulder_deg", "elbow_deg", "muscle", "coord", "reported_length",
                    "path_length", "minus_dL_dq_path_fd"])
        for r in rows:
            w.writerow([f"{v:.12g}" if isinstance(v, float) else v for v in r])
    print("wrote", out, len(rows), "rows")


if __name__ == "__main__":
    main(sys.argv[1])
