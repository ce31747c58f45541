"""OpenSim 4.6 body origins in ground at given postures, in its own process (opensim and the
casadi wheel cannot share one). For models with coordinate couplers, the independent
coordinates are set and the model assembled at accuracy 1e-12 (see ../shared/reference/README).

    python bench/opensim_kinematics_worker.py MODEL.osim postures.npy out.npy
postures: (N, C) in the model's coordinate order (rad/m); out: (N, B, 3) for the BodySet order.
"""

import sys

import numpy as np
from opensim_model import open_model


def main(model_path, postures_path, out_path):
    model, state, coords, _ = open_model(model_path)
    bodies = [model.getBodySet().get(i) for i in range(model.getBodySet().getSize())]
    q = np.load(postures_path)
    out = np.zeros((len(q), len(bodies), 3))
    for n, posture in enumerate(q):
        for c, value in zip(coords, posture, strict=True):
            if not c.get_locked():
                c.setValue(state, float(value), False)
        model.assemble(state)
        model.realizePosition(state)
        for b, body in enumerate(bodies):
            p = body.getPositionInGround(state)
            out[n, b] = p[0], p[1], p[2]
    np.save(out_path, out)


if __name__ == "__main__":
    main(*sys.argv[1:4])
