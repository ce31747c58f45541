"""OpenSim 4.6 half of bench/mobl_geometry.py, run in its own process (opensim's libcasadi and
the casadi wheel cannot share one without ``brachium opensim-compat``); bench/cold_start.py
times the same loop (``run``).

Times, per posture of the named independent coordinates: set them, assemble the coupled ones,
realize positions, all muscle lengths, and ``computeMomentArm`` of every muscle about the
named coordinates listed in ``ARMS`` (all of them, or only ``elbow_flexion``). Also times
model load + ``initSystem``. Prints a JSON line of times (s).

    python bench/opensim_mobl_worker.py MODEL.osim postures.npy names.txt
"""

import json
import sys
import time

import numpy as np
import opensim as osim


def run(model, state, coords, muscles, postures, arm_coords) -> float:
    start = time.perf_counter()
    for posture in postures:
        for c, value in zip(coords, posture, strict=True):
            c.setValue(state, float(value), False)
        model.assemble(state)
        model.realizePosition(state)
        for m in muscles:
            m.getLength(state)
            for c in arm_coords:
                m.computeMomentArm(state, c)
    return time.perf_counter() - start


def main(model_path, postures_path, names_path):
    osim.Logger.setLevelString("error")
    start = time.perf_counter()
    model = osim.Model(model_path)
    state = model.initSystem()
    load = time.perf_counter() - start
    coord_set = model.getCoordinateSet()
    coords = [coord_set.get(n) for n in open(names_path).read().split()]
    muscles = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]
    postures = np.load(postures_path)
    elbow = [coord_set.get("elbow_flexion")]
    times = {"load_init_s": load,
             "lengths_s": run(model, state, coords, muscles, postures, []),
             "elbow_arms_s": run(model, state, coords, muscles, postures, elbow),
             "all_arms_s": run(model, state, coords, muscles, postures, coords)}
    print(json.dumps(times))


if __name__ == "__main__":
    main(*sys.argv[1:])
