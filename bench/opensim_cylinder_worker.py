"""OpenSim 4.6 oracle for a segment over a cylinder in a path with several wraps, in its own
process.

Each segment is a path actuator with two ground points, the cylinder (in ground at the origin)
and a second, tiny sphere far away, so that OpenSim treats the path as multi-wrap (its axial
tangent-point iteration runs).

    python bench/opensim_cylinder_worker.py cases.npz out.npy

cases.npz holds ``radius``, ``length`` (K,), ``quadrant`` (K,), ``p1`` and ``p2`` (K, N, 3), in
m; out.npy gets the lengths (K, N).
"""

import sys

import numpy as np
import opensim as osim
from opensim_model import segment_lengths


def case_lengths(radius, length, quadrant, starts, ends) -> list[float]:
    cylinder = osim.WrapCylinder()
    cylinder.setName("cylinder")
    cylinder.set_radius(float(radius))
    cylinder.set_length(float(length))
    cylinder.set_quadrant(str(quadrant))
    far = osim.WrapSphere()
    far.setName("far")
    far.set_radius(1e-4)
    far.set_translation(osim.Vec3(10, 10, 10))
    return segment_lengths([cylinder, far], starts, ends)


def main(cases_path, out_path):
    osim.Logger.setLevelString("error")
    cases = np.load(cases_path)
    out = [case_lengths(*row) for row in zip(cases["radius"], cases["length"], cases["quadrant"],
                                             cases["p1"], cases["p2"], strict=True)]
    np.save(out_path, np.array(out))


if __name__ == "__main__":
    main(*sys.argv[1:])
