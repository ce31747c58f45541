"""OpenSim 4.6 oracle for lengths and moment arms of a coupled model, run in its own process.

For each posture of the named coordinates (the others at their defaults, dependent coordinates
assembled through the model's constraints at accuracy 1e-12) it records every muscle's reported
length, the length of the path OpenSim built (``path_sum``), the full assembled coordinate
vector, and the reported lengths with each named coordinate moved by -h and +h and the model
re-assembled, for central differences. ``computeMomentArm`` is not used: it is wrong on paths
with moving points (see ../shared/reference/README.md).

    python bench/opensim_fd_worker.py MODEL.osim postures.npy names.txt out.npz [h]

Writes out.npz with ``length`` (N, M), ``path_length`` (N, M), ``q`` (N, C),
``stencil`` (N, M, K, 2), ``ligament_length`` and ``ligament_tension`` (N, L), the built path's
points in ground ``path_points`` (N, M, P, 3; NaN past its end) with the index of the wrap each
belongs to in the muscle's wrap set ``path_owner`` (N, M, P; -1 for path points, -2 past the end),
the index in the path point set of each path point or (wrap points) the one that follows
``path_index`` (N, M, P), and ``muscles``, ``coordinates``, ``ligaments``; prints the wall time in seconds.
"""

import sys
import time

import numpy as np
import opensim as osim
from opensim_geometry_worker import path_sum
from opensim_model import open_model

MAX_POINTS = 24


def path_points(path, state) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Ground locations of OpenSim's current path points, the wrap (index in the path's wrap
    set, -1: a path point) each belongs to and the index of the path point it is or precedes,
    padded to MAX_POINTS."""
    where, owner = np.full((MAX_POINTS, 3), np.nan), np.full(MAX_POINTS, -2)
    index = np.full(MAX_POINTS, -1)
    wraps = path.getWrapSet()
    names = [wraps.get(k).getWrapObjectName() for k in range(wraps.getSize())]
    original = path.getPathPointSet()
    order = [original.get(k).getName() for k in range(original.getSize())]
    points = path.getCurrentPath(state)
    for k in reversed(range(points.getSize())):
        point = points.get(k)
        g = point.getParentFrame().findStationLocationInGround(state, point.getLocation(state))
        where[k] = [g[0], g[1], g[2]]
        wrap = osim.PathWrapPoint.safeDownCast(point)
        owner[k] = -1 if wrap is None else names.index(wrap.getWrapObject().getName())
        index[k] = order.index(point.getName()) if wrap is None else index[k + 1]
    return where, owner, index


def main(model_path, postures_path, names_path, out_path, h="1e-4"):
    h = float(h)
    model, state, all_coords, muscles = open_model(model_path)
    names = open(names_path).read().split()
    coords = [model.getCoordinateSet().get(name) for name in names]
    ligaments = [osim.Ligament.safeDownCast(model.getForceSet().get(i))
                 for i in range(model.getForceSet().getSize())]
    ligaments = [lig for lig in ligaments if lig is not None]
    postures = np.load(postures_path)
    n, m, k = len(postures), len(muscles), len(coords)
    length, built = np.zeros((n, m)), np.zeros((n, m))
    q_full, stencil = np.zeros((n, len(all_coords))), np.zeros((n, m, k, 2))
    lig_length, lig_tension = np.zeros((n, len(ligaments))), np.zeros((n, len(ligaments)))
    points, owners = np.zeros((n, m, MAX_POINTS, 3)), np.zeros((n, m, MAX_POINTS), int)
    indices = np.zeros((n, m, MAX_POINTS), int)

    def pose(values):
        for c in all_coords:
            c.setValue(state, c.getDefaultValue(), False)
        for c, value in zip(coords, values, strict=True):
            c.setValue(state, float(value), False)
        model.assemble(state)
        model.realizePosition(state)

    start = time.perf_counter()
    for i, posture in enumerate(postures):
        pose(posture)
        length[i] = [mu.getLength(state) for mu in muscles]
        built[i] = [path_sum(mu.getGeometryPath(), state) for mu in muscles]
        for j, mu in enumerate(muscles):
            points[i, j], owners[i, j], indices[i, j] = path_points(mu.getGeometryPath(), state)
        q_full[i] = [c.getValue(state) for c in all_coords]
        lig_length[i] = [lig.getLength(state) for lig in ligaments]
        lig_tension[i] = [lig.getTension(state) for lig in ligaments]
        for j in range(k):
            for s, step in enumerate((-h, h)):
                moved = np.array(posture, float)
                moved[j] += step
                pose(moved)
                stencil[i, :, j, s] = [mu.getLength(state) for mu in muscles]
    print(time.perf_counter() - start)
    np.savez(out_path, length=length, path_length=built, q=q_full, stencil=stencil,
             path_points=points, path_owner=owners, path_index=indices,
             ligament_length=lig_length, ligament_tension=lig_tension,
             ligaments=np.array([lig.getName() for lig in ligaments]),
             muscles=np.array([mu.getName() for mu in muscles]),
             coordinates=np.array([c.getName() for c in all_coords]))


if __name__ == "__main__":
    main(*sys.argv[1:])
