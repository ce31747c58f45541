"""OpenSim Moco minimum-time elbow flexion on arm26 (MocoCasADiSolver), run in its own process
(opensim and the casadi wheel cannot share one).

MODEL (arm26) reduced to the elbow: the shoulder is held at r_shoulder_elev's default value (0).
Moco refuses locked coordinates ("Moco does not support locked coordinates"), so the r_shoulder
joint is replaced by a WeldJoint between the same two offset frames; at q = 0 its transform is the
identity, so this is the locked joint's kinematics and dynamics. The muscles become
DeGrooteFregly2016Muscle (``replaceMuscles``) with rigid tendons, passive fiber force on, fiber
damping 0 and activation_dynamics_smoothing = --smoothing (0.1 is Moco's default, 10 its advice);
no reserve actuators. Problem: t0 = 0, tf in [0.01, 1]; elbow angle in the model's range, from
0.1 to 1.6 rad, speed in [-50, 50] rad/s, at rest at both ends; activations in [0, 1] with free
ends; excitations in [0, 1]. Cost: tf + --effort * integral of the sum of squared excitations.
MocoCasADiSolver: --intervals mesh intervals, Hermite-Simpson, IPOPT, Moco's defaults otherwise
(initial guess from the bounds). IPOPT's log goes to stderr.

--compliant keeps the tendons compliant instead (everything else as above): each muscle gets
ignore_tendon_compliance false and tendon_compliance_dynamics_mode "implicit", so Moco adds the
state ``<muscle>/normalized_tendon_force`` and the variable
``<muscle>/implicitderiv_normalized_tendon_force`` (its time derivative, enforced by an implicit
residual equation). The normalized tendon forces are bounded by a state info pattern on
``/forceset/.*/normalized_tendon_force`` with Moco's default range, [0, 5]
(DeGrooteFregly2016Muscle.getMin/MaxNormalizedTendonForce, which its statebounds_ output gives
Moco), free at both ends; the derivatives keep MocoCasADiSolver's
implicit_auxiliary_derivative_bounds, [-1000, 1000] by default (the values in force go to stderr).

Writes the solution as Moco returns it (mesh points and Hermite-Simpson midpoints) as a CSV:
``time r_elbow_flex r_elbow_flex_u`` then ``<muscle>.activation <muscle>.excitation`` per muscle
(with --compliant also ``<muscle>.normalized_tendon_force <muscle>.fiber_length`` after each
muscle's excitation; fiber_length in m, from muscle.getFiberLength after realizePosition of each
state of ``osim.StatesTrajectory.createFromStatesTable`` over ``solution.exportToStatesTable()``),
and prints a one-line JSON summary on stdout (final_time, objective, iterations, status,
solve_seconds: wall time of ``study.solve()``, intervals, smoothing; with --compliant also
compliant: true).

    python bench/moco_min_time_worker.py [--model arm26.osim] [--smoothing 0.1]
        [--effort 0.01] [--intervals 40] [--compliant] --out out.csv
"""

import argparse
import contextlib
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
import opensim as osim
from opensim_model import write_rows_atomic

DEFAULT_MODEL = "/work/shared/reference/models/arm26.osim"
SHOULDER_JOINT = "r_shoulder"
SHOULDER = "r_shoulder_elev"
ELBOW = "/jointset/r_elbow/r_elbow_flex"
Q_START, Q_END = 0.1, 1.6
SPEED_BOUNDS = (-50.0, 50.0)
FINAL_TIME_BOUNDS = (0.01, 1.0)
# Moco's default range of normalized_tendon_force (the muscle's statebounds_ output): [0, 5].
TENDON_FORCE_BOUNDS = (osim.DeGrooteFregly2016Muscle.getMinNormalizedTendonForce(),
                       osim.DeGrooteFregly2016Muscle.getMaxNormalizedTendonForce())


def weld_shoulder(model):
    """Holds r_shoulder_elev at its default value by welding its joint (Moco rejects locks)."""
    coordinate = model.getCoordinateSet().get(SHOULDER)
    if coordinate.getDefaultValue() != 0.0:
        sys.exit(f"{SHOULDER} default value {coordinate.getDefaultValue()} is not 0: the weld "
                 "would not reproduce the locked joint")
    osim.ModelFactory.replaceJointWithWeldJoint(model, SHOULDER_JOINT)


def build_model(path, smoothing, compliant=False):
    """Returns (model, elbow range (min, max), muscle names); ``compliant``: implicit compliant
    tendons instead of rigid ones."""
    model = osim.Model(str(path))
    model.finalizeConnections()
    weld_shoulder(model)
    osim.DeGrooteFregly2016Muscle.replaceMuscles(model)
    names = []
    muscles = model.updMuscles()
    for k in range(muscles.getSize()):
        muscle = osim.DeGrooteFregly2016Muscle.safeDownCast(muscles.get(k))
        if muscle is None:
            sys.exit(f"muscle {muscles.get(k).getName()} is not a DeGrooteFregly2016Muscle")
        if compliant:
            muscle.set_ignore_tendon_compliance(False)
            muscle.set_tendon_compliance_dynamics_mode("implicit")
        else:
            muscle.set_ignore_tendon_compliance(True)
        muscle.set_ignore_passive_fiber_force(False)
        muscle.set_fiber_damping(0.0)
        muscle.set_activation_dynamics_smoothing(float(smoothing))
        names.append(muscle.getName())
    model.finalizeFromProperties()
    model.finalizeConnections()
    model.initSystem()
    elbow = model.getCoordinateSet().get(ELBOW.rsplit("/", 1)[1])
    return model, (elbow.getRangeMin(), elbow.getRangeMax()), names


def build_study(model, elbow_range, effort, intervals, compliant=False):
    study = osim.MocoStudy()
    study.setName("min_time_elbow")
    problem = study.updProblem()
    problem.setModelAsCopy(model)
    problem.setTimeBounds(osim.MocoInitialBounds(0.0), osim.MocoFinalBounds(*FINAL_TIME_BOUNDS))
    problem.setStateInfo(f"{ELBOW}/value", list(elbow_range), Q_START, Q_END)
    problem.setStateInfo(f"{ELBOW}/speed", list(SPEED_BOUNDS), 0.0, 0.0)
    problem.setStateInfoPattern("/forceset/.*/activation", [0.0, 1.0], [], [])
    if compliant:
        problem.setStateInfoPattern("/forceset/.*/normalized_tendon_force",
                                    list(TENDON_FORCE_BOUNDS), [], [])
    problem.setControlInfoPattern("/forceset/.*", [0.0, 1.0], [], [])
    problem.addGoal(osim.MocoFinalTimeGoal("time", 1.0))
    problem.addGoal(osim.MocoControlGoal("effort", float(effort)))
    solver = study.initCasADiSolver()
    solver.set_num_mesh_intervals(int(intervals))
    solver.set_transcription_scheme("hermite-simpson")
    solver.set_optim_solver("ipopt")
    return study


@contextlib.contextmanager
def stdout_to_stderr():
    """Sends what C++ (Moco, IPOPT) writes to fd 1 to stderr, keeping stdout for the JSON."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def solve(study):
    """Returns (solution, wall time of ``solve`` in s); a failed solution is unsealed."""
    with stdout_to_stderr():
        began = time.perf_counter()
        solution = study.solve()
        elapsed = time.perf_counter() - began
    if solution.isSealed():
        solution.unseal()
    return solution, elapsed


def fiber_lengths(model, solution, muscles):
    """Fibre length (m) of each muscle at each time of ``solution``: its states put into
    ``model``'s states (StatesTrajectory from exportToStatesTable), realizePosition, then
    getFiberLength (computed from the muscle-tendon length and normalized_tendon_force)."""
    table = solution.exportToStatesTable()
    trajectory = osim.StatesTrajectory.createFromStatesTable(model, table, False, True)
    forceset = model.getMuscles()
    chosen = [forceset.get(name) for name in muscles]
    lengths = {name: [] for name in muscles}
    for k in range(trajectory.getSize()):
        state = trajectory.get(k)
        model.realizePosition(state)
        for name, muscle in zip(muscles, chosen, strict=True):
            lengths[name].append(muscle.getFiberLength(state))
    return lengths


def columns(solution, muscles, model=None):
    """Returns (labels, list of column arrays) of the CSV; with ``model`` (--compliant) also each
    muscle's normalized_tendon_force and fiber_length."""
    labels = ["time", "r_elbow_flex", "r_elbow_flex_u"]
    data = [solution.getTimeMat(), solution.getStateMat(f"{ELBOW}/value"),
            solution.getStateMat(f"{ELBOW}/speed")]
    lengths = fiber_lengths(model, solution, muscles) if model is not None else None
    for name in muscles:
        labels += [f"{name}.activation", f"{name}.excitation"]
        data += [solution.getStateMat(f"/forceset/{name}/activation"),
                 solution.getControlMat(f"/forceset/{name}")]
        if lengths is not None:
            labels += [f"{name}.normalized_tendon_force", f"{name}.fiber_length"]
            data += [solution.getStateMat(f"/forceset/{name}/normalized_tendon_force"),
                     np.asarray(lengths[name])]
    return labels, [column.ravel() for column in data]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--model", default=DEFAULT_MODEL)
    parser.add_argument("--smoothing", type=float, default=0.1,
                        help="DeGrooteFregly2016Muscle activation_dynamics_smoothing")
    parser.add_argument("--effort", type=float, default=0.01, help="MocoControlGoal weight")
    parser.add_argument("--intervals", type=int, default=40, help="num_mesh_intervals")
    parser.add_argument("--compliant", action="store_true",
                        help="compliant tendons, implicit tendon dynamics (default: rigid)")
    parser.add_argument("--out", required=True)
    args = parser.parse_args(argv)
    osim.Logger.setLevelString("error")
    osim.Logger.removeFileSink()        # Moco would write opensim.log into the cwd
    model, elbow_range, muscles = build_model(Path(args.model).resolve(), args.smoothing,
                                              args.compliant)
    print(f"elbow range {elbow_range[0]!r} {elbow_range[1]!r}", file=sys.stderr)
    study = build_study(model, elbow_range, args.effort, args.intervals, args.compliant)
    if args.compliant:
        solver = osim.MocoCasADiSolver.safeDownCast(study.updSolver())
        derivative = solver.get_implicit_auxiliary_derivative_bounds()
        print(f"normalized_tendon_force bounds {list(TENDON_FORCE_BOUNDS)!r}; "
              "implicitderiv_normalized_tendon_force bounds "
              f"{[derivative.getLower(), derivative.getUpper()]!r}", file=sys.stderr)
    solution, elapsed = solve(study)
    for name in solution.getObjectiveTermNames():
        print(f"objective term {name} {solution.getObjectiveTerm(name)!r}", file=sys.stderr)
    labels, data = columns(solution, muscles, model if args.compliant else None)
    write_rows_atomic(args.out, labels, zip(*data, strict=True))
    summary = {"final_time": solution.getFinalTime(), "objective": solution.getObjective(),
               "iterations": solution.getNumIterations(), "status": solution.getStatus(),
               "solve_seconds": elapsed, "intervals": args.intervals,
               "smoothing": args.smoothing}
    if args.compliant:
        summary["compliant"] = True
    print(json.dumps(summary))
    if not solution.success():
        sys.exit(1)


if __name__ == "__main__":
    main()
