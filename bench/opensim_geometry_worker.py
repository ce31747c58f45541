"""OpenSim 4.6 half of bench/geometry.py, run in its own process.

opensim's bundled libcasadi (3.7) and the casadi wheel cannot be loaded into one Python process,
so the benchmark starts this worker: it reads postures (N, C) from an .npy file, times lengths +
computeMomentArm about every coordinate for every muscle, writes (N, M, 1 + C) to an .npy file
and prints the wall time in seconds. With --path-length it also writes out_path.npy (N, M): the
length of the path OpenSim has built (its points and surface arcs), which can differ from the
length it reports. Models with coordinate couplers are assembled (accuracy 1e-12) after the
coordinates are set, so dependent coordinates follow the independent ones.

    python bench/opensim_geometry_worker.py MODEL.osim postures.npy out.npy [--path-length]
"""

import sys
import time

import numpy as np
import opensim as osim
from opensim_model import open_model


def path_sum(path, state) -> float:
    """Length of OpenSim's current path: straight segments between consecutive points, and the
    surface length stored on a wrap's second point between the two points of one wrap (m)."""
    points = path.getCurrentPath(state)
    total, previous = 0.0, None
    for k in range(points.getSize()):
        point = points.get(k)
        g = point.getParentFrame().findStationLocationInGround(state, point.getLocation(state))
        here = np.array([g[0], g[1], g[2]])
        wrap = osim.PathWrapPoint.safeDownCast(point)
        if previous is not None:
            second = wrap is not None and wrap.getWrapLength(state) > 0.0
            total += wrap.getWrapLength(state) if second else float(np.linalg.norm(here - previous))
        previous = here
    return total


def main(model_path, postures_path, out_path, *flags):
    model, state, coords, muscles = open_model(model_path)
    coupled = model.getConstraintSet().getSize() > 0
    q = np.load(postures_path)
    out = np.zeros((len(q), len(muscles), 1 + len(coords)))
    start = time.perf_counter()
    for n, posture in enumerate(q):
        for c, value in zip(coords, posture, strict=True):
            c.setValue(state, float(value), False)
        if coupled:
            model.assemble(state)        # dependent coordinates follow their couplers
        model.realizePosition(state)
        for j, m in enumerate(muscles):
            out[n, j, 0] = m.getLength(state)        # any path kind (FunctionBasedPath too)
            for k, c in enumerate(coords):
                out[n, j, 1 + k] = m.computeMomentArm(state, c)
    print(time.perf_counter() - start)
    np.save(out_path, out)
    if "--path-length" in flags:
        sums = np.zeros((len(q), len(muscles)))
        for n, posture in enumerate(q):
            for c, value in zip(coords, posture, strict=True):
                c.setValue(state, float(value), False)
            if coupled:
                model.assemble(state)
            model.realizePosition(state)
            sums[n] = [path_sum(m.getGeometryPath(), state) for m in muscles]
        np.save(str(out_path).removesuffix(".npy") + "_path.npy", sums)


if __name__ == "__main__":
    main(*sys.argv[1:])
