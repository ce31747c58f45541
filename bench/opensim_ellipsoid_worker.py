"""OpenSim 4.6 oracle for single-segment ellipsoid wrapping, run in its own process.

For each case (ellipsoid semi-axes, quadrant, method) and each of its segments, a path actuator
with two ground points and that one ellipsoid (in ground at the origin) gives OpenSim's length.

    python bench/opensim_ellipsoid_worker.py cases.npz out.npy

cases.npz holds ``dimensions`` (K, 3), ``quadrant`` (K,), ``method`` (K,), ``p1`` and ``p2``
(K, N, 3), in m; out.npy gets the lengths (K, N).
"""

import sys

import numpy as np
import opensim as osim
from opensim_model import segment_lengths


def case_lengths(dimensions, quadrant, method, starts, ends) -> list[float]:
    ellipsoid = osim.WrapEllipsoid()
    ellipsoid.setName("ellipsoid")
    ellipsoid.set_dimensions(osim.Vec3(*dimensions))
    ellipsoid.set_quadrant(str(quadrant))
    return segment_lengths([ellipsoid], starts, ends, str(method))


def main(cases_path, out_path):
    osim.Logger.setLevelString("error")
    cases = np.load(cases_path)
    out = [case_lengths(*row) for row in zip(cases["dimensions"], cases["quadrant"],
                                             cases["method"], cases["p1"], cases["p2"],
                                             strict=True)]
    np.save(out_path, np.array(out))


if __name__ == "__main__":
    main(*sys.argv[1:])
