"""OpenSim 4.6's values for the Holzbaur et al. (2005) analyses, in their own process (opensim's
bundled libcasadi and the casadi wheel cannot share one).

    python bench/opensim_holzbaur_worker.py MODEL.osim request.json OUT_DIR

request.json (made by brachium.analysis.holzbaur.opensim_request):
  protocols: [{name, coordinate, direction, sweep, angles_deg, held_deg, activation, net}]
  postures:  [{name, posture_deg, coordinates, hold}]   (moment-arm table postures; hold:
             coordinates whose couplers are also held, e.g. ["shoulder_elv"]: scapula fixed)
  step_deg:  central-difference step for moment arms
  muscles:   the muscles to use (those of the brachium model the request was made from, e.g.
             without wrist.osim's ECU_post-surgery); the others are left out

Writes, and prints the wall time (s):
  OUT_DIR/curves.csv       protocol, sweep, angle_deg, moment_Nm (the layout of
                           brachium.analysis.holzbaur.curves_table), jumps
  OUT_DIR/muscles.csv      protocol, angle_deg, muscle, length_m, moment_arm_mm, tendon_force_N,
                           normalized_fiber_length, summed, jump (per muscle and posture)
  OUT_DIR/moment_arms.csv  posture, coordinate, muscle, length_m, moment_arm_mm,
                           compute_moment_arm_mm, jump, held_moment_arm_mm (with "hold")

OpenSim's wrapping fails at some postures of MoBL-ARMS and wrist.osim (../shared/reference/
README.md): the path switches branch within the difference step, so its length has no
derivative there. Each muscle is checked with OpenSim's own numbers: a jump where the forward
and backward differences of its length differ by more than JUMP_MM. ``jumps`` lists the muscles
with one ("LAT3;TMAJ"): their moment arm, and whether they act in the protocol's direction, are
not defined there, so neither is OpenSim's moment (comparisons skip it).

Per posture: every coordinate at its default, then the held and swept ones (deg); coordinates
unclamped; with coordinate couplers the model is assembled at accuracy 1e-12 so dependent
coordinates follow. Moments: every muscle at the activation given, speeds zero,
equilibrateMuscles, then tendon force x moment arm. The moment arm is -dL/dq by central
differences of OpenSim's own path lengths (re-assembled at q +- step): computeMomentArm is not
-dL/dq for MoBL-ARMS paths with moving path points or active wraps (see
../shared/reference/README.md), so it is written beside, not used. A protocol sums the muscles
whose moment arm points in its direction (by more than CROSSING_MM), or every muscle if "net".
"""

import csv
import json
import math
import sys
import time
from pathlib import Path

import opensim as osim

JUMP_MM = 1.0
CROSSING_MM = 1e-3      # a smaller difference quotient is round-off: the muscle does not act


class Posturer:
    """Sets a model's coordinates from degree values and evaluates lengths."""

    def __init__(self, model_path: str, muscles=None):
        osim.Logger.setLevelString("error")
        self.model = osim.Model(model_path)
        self.model.set_assembly_accuracy(1e-12)
        coord_set = self.model.getCoordinateSet()
        self.coords = {coord_set.get(i).getName(): coord_set.get(i)
                       for i in range(coord_set.getSize())}
        for c in self.coords.values():
            c.setDefaultClamped(False)
        self.state = self.model.initSystem()
        self.coupled = self.model.getConstraintSet().getSize() > 0
        forces = self.model.getMuscles()
        self.muscles = [forces.get(i) for i in range(forces.getSize())
                        if muscles is None or forces.get(i).getName() in muscles]

    def set(self, values_deg: dict) -> None:
        for name, c in self.coords.items():
            value = values_deg.get(name)
            radians = c.getDefaultValue() if value is None else math.radians(value)
            c.setValue(self.state, radians, False)
            c.setSpeedValue(self.state, 0.0)
        if self.coupled:
            self.model.assemble(self.state)
        self.model.realizePosition(self.state)

    def lengths(self) -> list:
        return [m.getGeometryPath().getLength(self.state) for m in self.muscles]

    def moment_arms(self, values_deg: dict, coordinate: str, step_deg: float):
        """Lengths (m) at the posture, -dL/dq (m) of every muscle about ``coordinate``, and
        whether the two one-sided differences disagree (a jump). Central differences inside
        the coordinate's range; at an end of it (e.g. shoulder_elv = 0, where MoBL-ARMS's
        moving path points have a corner) second-order one-sided ones into the range."""
        here = values_deg[coordinate]
        c = self.coords[coordinate]
        lo, hi = math.degrees(c.getRangeMin()), math.degrees(c.getRangeMax())
        side = 1 if here - step_deg < lo - 1e-9 else -1 if here + step_deg > hi + 1e-9 else 0
        offsets = (-1, 0, 1) if side == 0 else (0, side, 2 * side)
        lengths = []
        for k in offsets:
            self.set({**values_deg, coordinate: here + k * step_deg})
            lengths.append(self.lengths())
        self.set(values_deg)
        h = math.radians(step_deg)
        arms, jumps = [], []
        for a, b, d in zip(*lengths, strict=True):
            if side == 0:
                arms.append(-(d - a) / (2 * h))
            else:
                arms.append(-side * (-3 * a + 4 * b - d) / (2 * h))
            jumps.append(abs((d - b) - (b - a)) / h > JUMP_MM / 1000)
        middle = lengths[1] if side == 0 else lengths[0]
        return middle, arms, jumps

    def tendon_forces(self, values_deg: dict, activation: float) -> list:
        self.set(values_deg)
        for m in self.muscles:
            m.setActivation(self.state, activation)
        try:
            self.model.equilibrateMuscles(self.state)
        except RuntimeError:            # one muscle failed: equilibrate the others one by one
            for m in self.muscles:
                try:
                    m.equilibrate(self.state)
                except RuntimeError:
                    pass
        self.model.realizeDynamics(self.state)
        return [m.getTendonForce(self.state) for m in self.muscles]


def run_protocol(posturer: Posturer, protocol: dict, step_deg: float):
    """Rows of curves.csv and of muscles.csv for one protocol."""
    curves, muscles = [], []
    for angle in protocol["angles_deg"]:
        values = {**protocol["held_deg"], protocol["sweep"]: angle}
        lengths, arms, jumps = posturer.moment_arms(values, protocol["coordinate"], step_deg)
        forces = posturer.tendon_forces(values, protocol["activation"])
        moment, jumped = 0.0, []
        for m, length, r, jump, f in zip(posturer.muscles, lengths, arms, jumps, forces,
                                         strict=True):
            summed = protocol["net"] or protocol["direction"] * r > CROSSING_MM / 1000
            moment += f * r if summed else 0.0
            jumped += [m.getName()] if jump else []      # summed or not: r is not defined
            muscles.append((protocol["name"], angle, m.getName(), length, 1000 * r, f,
                            m.getNormalizedFiberLength(posturer.state), int(summed), int(jump)))
        curves.append((protocol["name"], protocol["sweep"], angle, moment, ";".join(jumped)))
    return curves, muscles


def held_moment_arms(posturer: Posturer, posture: dict, coordinate: str, step_deg: float):
    """-dL/dq with the couplers driven by posture["hold"] not enforced and their dependent
    coordinates held where the couplers put them at the posture (e.g. the scapula fixed)."""
    posturer.set(posture["posture_deg"])
    values = {n: math.degrees(c.getValue(posturer.state)) for n, c in posturer.coords.items()}
    constraints = posturer.model.getConstraintSet()
    held = []
    for i in range(constraints.getSize()):
        coupler = osim.CoordinateCouplerConstraint.safeDownCast(constraints.get(i))
        names = coupler.getIndependentCoordinateNames() if coupler is not None else None
        if names is not None and set(names.get(k) for k in range(names.getSize())) & set(
                posture["hold"]):
            held.append(coupler)
            coupler.setIsEnforced(posturer.state, False)
    try:
        return posturer.moment_arms(values, coordinate, step_deg)[1]
    finally:
        for coupler in held:
            coupler.setIsEnforced(posturer.state, True)


def posture_moment_arms(posturer: Posturer, posture: dict, step_deg: float) -> list:
    rows = []
    for coordinate in posture["coordinates"]:
        held = (held_moment_arms(posturer, posture, coordinate, step_deg) if posture.get("hold")
                else [math.nan] * len(posturer.muscles))
        lengths, arms, jumps = posturer.moment_arms(posture["posture_deg"], coordinate, step_deg)
        c = posturer.coords[coordinate]
        for m, length, r, jump, h in zip(posturer.muscles, lengths, arms, jumps, held,
                                         strict=True):
            reported = m.computeMomentArm(posturer.state, c)
            rows.append((posture["name"], coordinate, m.getName(), length, 1000 * r,
                         1000 * reported, int(jump), 1000 * h))
    return rows


def write(path: Path, header: tuple, rows: list) -> None:
    tmp = path.with_suffix(".tmp")
    with open(tmp, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        writer.writerows(rows)
    tmp.replace(path)


def main(model_path, request_path, out_dir):
    request = json.loads(Path(request_path).read_text())
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    posturer = Posturer(model_path, request.get("muscles"))
    step = float(request.get("step_deg", 0.01))
    curves, muscles = [], []
    for protocol in request.get("protocols", []):
        rows = run_protocol(posturer, protocol, step)
        curves += rows[0]
        muscles += rows[1]
    arms = [row for p in request.get("postures", []) for row in posture_moment_arms(posturer, p,
                                                                                     step)]
    write(out / "curves.csv", ("protocol", "sweep", "angle_deg", "moment_Nm", "jumps"), curves)
    write(out / "muscles.csv", ("protocol", "angle_deg", "muscle", "length_m", "moment_arm_mm",
                                "tendon_force_N", "normalized_fiber_length", "summed", "jump"),
          muscles)
    write(out / "moment_arms.csv", ("posture", "coordinate", "muscle", "length_m",
                                    "moment_arm_mm", "compute_moment_arm_mm", "jump",
                                    "held_moment_arm_mm"), arms)
    print(time.perf_counter() - start)


if __name__ == "__main__":
    main(*sys.argv[1:4])
