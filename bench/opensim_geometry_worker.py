"""OpenSim 4.6 half of bench/geometry.py, run in its own process.

opensim's bundled libcasadi (3.7) and the casadi wheel cannot be loaded into one Python process,
so the benchmark starts this worker: it reads postures (N, C) from an .npy file, times lengths +
computeMomentArm about every coordinate for every muscle, writes (N, M, 1 + C) to an .npy file
and prints the wall time in seconds.

    python bench/opensim_geometry_worker.py MODEL.osim postures.npy out.npy
"""

import sys
import time

import numpy as np
import opensim as osim


def main(model_path, postures_path, out_path):
    osim.Logger.setLevelString("error")
    model = osim.Model(model_path)
    state = model.initSystem()
    coord_set = model.getCoordinateSet()
    coords = [coord_set.get(i) for i in range(coord_set.getSize())]
    muscles = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]
    q = np.load(postures_path)
    out = np.zeros((len(q), len(muscles), 1 + len(coords)))
    start = time.perf_counter()
    for n, posture in enumerate(q):
        for c, value in zip(coords, posture, strict=True):
            c.setValue(state, float(value), False)
        model.realizePosition(state)
        for j, m in enumerate(muscles):
            out[n, j, 0] = m.getGeometryPath().getLength(state)
            for k, c in enumerate(coords):
                out[n, j, 1 + k] = m.computeMomentArm(state, c)
    print(time.perf_counter() - start)
    np.save(out_path, out)


if __name__ == "__main__":
    main(*sys.argv[1:4])
