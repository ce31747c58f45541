"""OpenSim 4.6's Millard curve objects evaluated at given points, in their own process (opensim
and the casadi wheel cannot share one).

Reads a JSON list of cases {"curve": class name, "args": constructor arguments, "x": points}
and writes the same list with "value" and "derivative" (first) added. Classes:
ActiveForceLengthCurve, ForceVelocityCurve, ForceVelocityInverseCurve (OpenSim's full
constructors), FiberForceLengthCurve and TendonForceLengthCurve (full constructor, or only the
strains, leaving the optional properties to OpenSim). With --model MODEL.osim the cases may
instead name {"muscle": name, "curve": class name}: that muscle's own curve object, as the loaded
model uses it.

    python bench/opensim_curves_worker.py cases.json out.json [--model MODEL.osim]
"""

import json
import sys

import opensim as osim


def build(case, muscles):
    if "muscle" in case:
        muscle = osim.Millard2012EquilibriumMuscle.safeDownCast(muscles.get(case["muscle"]))
        return getattr(muscle, f"get_{case['curve']}")()
    cls, args = getattr(osim, case["curve"]), case["args"]
    if case["curve"] == "FiberForceLengthCurve" and len(args) == 2:
        curve = cls()
        curve.setCurveStrains(*args)
        return curve
    return cls(*args)


def main(cases_path, out_path, *flags):
    osim.Logger.setLevelString("error")
    muscles = None
    if "--model" in flags:
        model = osim.Model(flags[flags.index("--model") + 1])
        model.initSystem()
        muscles = model.getMuscles()
    cases = json.loads(open(cases_path).read())
    for case in cases:
        curve = build(case, muscles)
        case["value"] = [curve.calcValue(float(x)) for x in case["x"]]
        case["derivative"] = [curve.calcDerivative(float(x), 1) for x in case["x"]]
    with open(out_path, "w") as out:
        json.dump(cases, out)


if __name__ == "__main__":
    main(*sys.argv[1:])
