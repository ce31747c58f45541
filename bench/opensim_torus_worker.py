"""OpenSim 4.6 oracle for single-segment torus wrapping, run in its own process.

For each case (inner and outer radius, quadrant) and each of its segments, a path actuator with
two ground points and that one torus (in ground at the origin) gives OpenSim's length.

    python bench/opensim_torus_worker.py cases.npz out.npy

cases.npz holds ``inner``, ``outer`` and ``quadrant`` (K,), ``p1`` and ``p2`` (K, N, 3), in m;
out.npy gets the lengths (K, N).
"""

import sys

import numpy as np
import opensim as osim
from opensim_model import segment_lengths


def case_lengths(inner, outer, quadrant, starts, ends) -> list[float]:
    torus = osim.WrapTorus()
    torus.setName("torus")
    torus.set_inner_radius(float(inner))
    torus.set_outer_radius(float(outer))
    torus.set_quadrant(str(quadrant))
    return segment_lengths([torus], starts, ends)


def main(cases_path, out_path):
    osim.Logger.setLevelString("error")
    cases = np.load(cases_path)
    out = [case_lengths(*row) for row in zip(cases["inner"], cases["outer"], cases["quadrant"],
                                             cases["p1"], cases["p2"], strict=True)]
    np.save(out_path, np.array(out))


if __name__ == "__main__":
    main(*sys.argv[1:])
