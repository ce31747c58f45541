"""Seed 000's minimum-time ballistic movement on the built-in ejc model (direct collocation,
IPOPT): converged, boundary conditions met, the tri-phasic agonist–antagonist–agonist pattern,
synergists not lumped, and an independent replay by forward simulation."""

from dataclasses import replace

import numpy as np
import pytest

import brachium
from brachium.errors import InputError
from brachium.optimal_control import OptimalControlProblem, minimum_time, solve
from brachium.optimal_control.ballistic import EJC_END, EJC_START

FLEXORS, EXTENSORS = ["BRA", "BRD"], ["TRI", "ANC"]


@pytest.fixture(scope="module")
def ejc():
    return brachium.load_model("ejc")


@pytest.fixture(scope="module")
def solution(ejc):
    return minimum_time(ejc, EJC_START, EJC_END, nodes=20)


def test_solves_with_the_boundary_conditions(solution):
    assert solution.success and solution.status == "Solve_Succeeded"
    first, last = solution.states.iloc[0], solution.states.iloc[-1]
    # measured 0: the boundary conditions are bounds, which IPOPT keeps exactly
    for name, value in EJC_START.items():
        assert abs(first[name] - value) < 1e-12 and abs(first[f"{name}_u"]) < 1e-12
    for name, value in EJC_END.items():
        assert abs(last[name] - value) < 1e-12 and abs(last[f"{name}_u"]) < 1e-12
    assert 0.05 < solution.final_time < 0.5


def _bursts(signal, times, level=0.5):
    """(start, end) times of the runs where ``signal`` exceeds ``level``."""
    on = np.r_[False, signal > level, False]
    edges = np.flatnonzero(np.diff(on.astype(int)))
    return [(times[a], times[b - 1]) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def test_tri_phasic_pattern(solution):
    t = solution.controls.index.to_numpy()
    flexor = solution.controls[FLEXORS].mean(axis=1).to_numpy()
    extensor = solution.controls[EXTENSORS].mean(axis=1).to_numpy()
    flexor_bursts, extensor_bursts = _bursts(flexor, t), _bursts(extensor, t)
    assert flexor_bursts and extensor_bursts
    agonist = flexor_bursts[0]
    assert agonist[0] == t[0]                              # the agonist burst comes first
    antagonist = next(b for b in extensor_bursts if b[0] > agonist[0])
    assert antagonist[0] >= agonist[1]                      # after the flexor burst
    assert any(b[0] > antagonist[0] for b in flexor_bursts)  # second agonist burst before the end


def test_synergists_are_not_lumped(solution):
    forces = solution.forces[["BIC", "BRA", "BRD"]].to_numpy()
    normalised = forces / np.abs(forces).max(axis=0)
    for i, j in ((0, 1), (0, 2), (1, 2)):
        assert np.abs(normalised[:, i] - normalised[:, j]).max() > 0.2


def replay(solution, coordinates):
    """The solution's excitations simulated on the model it was solved on, from its first
    state at rest (tight tolerances)."""
    start = solution.states.iloc[0]
    initial = {"q": [start[c] for c in coordinates], "qdot": [0.0] * len(coordinates),
               "activation": [start[f"{m}.activation"] for m in solution.model.muscle_names]}
    return brachium.simulate(solution.model, solution.controls, t_end=solution.final_time,
                             initial=initial, step=solution.final_time / 30, rtol=1e-8,
                             atol=1e-10)


def test_replay_by_forward_simulation(ejc, solution):
    from brachium.muscle.replace import degroote_muscles

    assert solution.model == degroote_muscles(ejc)
    run = replay(solution, list(EJC_START))
    assert run.success
    end = run.states.iloc[-1]
    for name, value in EJC_END.items():
        assert abs(np.degrees(end[name] - value)) < 1.0


def test_bad_input(ejc):
    with pytest.raises(InputError, match="outside its range"):
        minimum_time(ejc, {"elbow_flexion": -0.5, "pro_sup": 0.0}, EJC_END)
    with pytest.raises(InputError, match="not a free coordinate"):
        minimum_time(ejc, {"wrist": 0.0}, EJC_END)
    from brachium.muscle.replace import degroote_muscles

    with pytest.raises(InputError, match="compliant tendons are transcribed for De Groote"):
        OptimalControlProblem(ejc).check()                 # ejc's own Thelen muscles
    problem = OptimalControlProblem(degroote_muscles(ejc), bounds={"elbow_flexion": (1.0, 0.5)})
    with pytest.raises(InputError, match="lower above upper"):
        solve(problem)
    lone = brachium.Model("lone", ejc.bodies, ejc.joints, muscles=(ejc.muscle("PRQ"),),
                          wrap_objects=ejc.wrap_objects)
    with pytest.raises(InputError, match="no muscle .* crosses coordinate 'elbow_flexion'"):
        OptimalControlProblem(degroote_muscles(lone), initial={"elbow_flexion": 0.2}).check()


def test_cli_rejects_a_start_outside_the_range(tmp_path):
    from typer.testing import CliRunner

    from brachium.cli.main import app

    result = CliRunner().invoke(app, ["ballistic", "ejc", "--start", "elbow_flexion=-30",
                                      "--out", str(tmp_path)])
    assert result.exit_code == 2 and "outside its range" in result.output


def test_cli_reach_rejects_an_unknown_task(tmp_path):
    from typer.testing import CliRunner

    from brachium.cli.main import app

    result = CliRunner().invoke(app, ["reach", "ejc", "waving", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "task 'waving': expected one of" in result.output
    result = CliRunner().invoke(app, ["reach", "ejc", "flexion", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "model 'ejc' has no joint 'unrothum'" in result.output


def test_a_failed_solve_is_reported(ejc):
    """Too little time to get there: IPOPT fails, the solution says so and where."""
    from brachium.muscle.replace import degroote_muscles
    from brachium.optimal_control import require_success

    start = {**EJC_START, "elbow_flexion_u": 0.0, "pro_sup_u": 0.0}
    end = {**EJC_END, "elbow_flexion_u": 0.0, "pro_sup_u": 0.0}
    problem = OptimalControlProblem(degroote_muscles(ejc), final_time=0.01, initial=start,
                                    final=end, nodes=5, scheme="trapezoidal")
    failed = solve(problem, options={"ipopt.max_iter": 30})
    assert not failed.success and failed.status != "Solve_Succeeded"
    assert failed.violations
    with pytest.raises(InputError, match="IPOPT: .* Try more nodes"):
        require_success(failed)
    compliant = replace(problem, model=degroote_muscles(ejc, rigid_tendon=False,
                                                        fiber_damping=0.01),
                        rest_acceleration=True)
    report = solve(compliant, options={"ipopt.max_iter": 5}).violations
    assert "largest dynamics defect" in report and "on interval" in report
    assert "acceleration at rest off by" in report and "fibre force balance of" in report


def test_tracking_the_excitations_of_a_solution_recovers_its_motion(ejc, solution):
    """EMG tracking: with the final time fixed at the solution's and its initial state, tracking
    its excitations (no other objective) is solved exactly by its own trajectory."""
    from brachium.muscle.replace import degroote_muscles

    t = solution.controls.index.to_numpy()
    tracking = {m: (t, solution.controls[m].to_numpy(), 1.0) for m in solution.controls}
    problem = OptimalControlProblem(degroote_muscles(ejc), final_time=solution.final_time,
                                    initial=solution.states.iloc[0].to_dict(), time_weight=0.0,
                                    tracking=tracking, nodes=len(t) - 1)
    tracked = solve(problem)
    assert tracked.success
    # measured 5e-5 (controls) and 2.4e-4 (coordinates): IPOPT's stopping tolerance
    assert np.abs(tracked.controls.to_numpy() - solution.controls.to_numpy()).max() < 3e-4
    coordinates = list(EJC_START)
    assert np.abs(tracked.states[coordinates].to_numpy()
                  - solution.states[coordinates].to_numpy()).max() < 1e-3


def test_tracking_input_is_checked(ejc):
    from brachium.muscle.replace import degroote_muscles

    model = degroote_muscles(ejc)
    with pytest.raises(InputError, match="not a state or a control"):
        OptimalControlProblem(model, tracking={"nope": ([0, 1], [0, 1], 1.0)}).check()
    with pytest.raises(InputError, match="same length"):
        OptimalControlProblem(model, tracking={"BIC": ([0, 1], [0, 1, 2], 1.0)}).check()


@pytest.fixture(scope="module")
def compliant(ejc):
    return minimum_time(ejc, EJC_START, EJC_END, nodes=30, muscle_dynamics="compliant")


def test_compliant_tendons_start_in_isometric_equilibrium(compliant):
    """Fibre lengths are states; the start is seed 000's rest state with each fibre in its
    isometric equilibrium (checked by the independent equilibrium solver)."""
    from brachium.analysis.geometry import evaluate_geometry
    from brachium.compile import compile_model
    from brachium.muscle.equilibrium import solve_isometric_equilibrium

    assert compliant.status == "Solve_Succeeded"
    model, first, last = compliant.model, compliant.states.iloc[0], compliant.states.iloc[-1]
    for name, value in EJC_END.items():       # measured 0: bounds
        assert abs(last[name] - value) < 1e-12 and abs(last[f"{name}_u"]) < 1e-12
    q = np.array([[first[c] for c in EJC_START]])
    lengths = evaluate_geometry(compile_model(model), q)[0]
    a = np.array([[first[f"{m}.activation"] for m in model.muscle_names]])
    state = solve_isometric_equilibrium(list(model.muscles), lengths, a)
    fibres = np.array([first[f"{m}.fiber_length"] for m in model.muscle_names])
    assert np.allclose(fibres, state.fiber_length[0], rtol=2e-9)      # measured 2.2e-10
    velocities = compliant.controls.iloc[0][[f"{m}.normalized_fiber_velocity"
                                             for m in model.muscle_names]]
    assert np.abs(velocities.to_numpy()).max() < 5e-8                  # measured 6.1e-9


def test_compliant_replay_by_forward_simulation(compliant):
    """The explicit fibre dynamics of brachium.simulate (CVODES BDF) under the optimal
    excitations end within 1 degree of the target."""
    model, start = compliant.model, compliant.states.iloc[0]
    initial = {"q": [start[c] for c in EJC_START], "qdot": [0.0, 0.0],
               "activation": [start[f"{m}.activation"] for m in model.muscle_names],
               "fiber_length": [start[f"{m}.fiber_length"] for m in model.muscle_names]}
    run = brachium.simulate(model, compliant.excitations, t_end=compliant.final_time,
                            initial=initial, step=compliant.final_time / 30, rtol=1e-8,
                            atol=1e-10, method="bdf")
    assert run.success
    for name, value in EJC_END.items():
        assert abs(np.degrees(run.states.iloc[-1][name] - value)) < 1.0


@pytest.mark.parametrize("scheme", ["hermite-simpson", "trapezoidal"])
@pytest.mark.parametrize("free_time", [True, False])
def test_assembled_jacobians_match_finite_differences(ejc, scheme, free_time):
    """The custom Jacobians of the defects, rest accelerations and fibre force balances
    (compliant ejc, 3 intervals) against central differences of the constraints."""
    import casadi as ca

    from brachium.muscle.replace import degroote_muscles
    from brachium.optimal_control import constraints

    model = degroote_muscles(ejc, rigid_tendon=False, fiber_damping=0.01)
    problem = OptimalControlProblem(model, nodes=3, scheme=scheme, rest_acceleration=True,
                                    final_time=(0.1, 0.3) if free_time else 0.2)
    system, point = problem.system, constraints.point_jacobian(model)
    layout = constraints.Layout(system.rhs.nnz_in(0), system.rhs.nnz_in(1), 3, free_time)
    from brachium.optimal_control.solution import linear_guess

    rng = np.random.default_rng(7)
    scale = rng.uniform(0.5, 2.0, layout.n_x)
    guess = linear_guess(problem)                  # taut tendons, fibres in equilibrium
    x = guess.x * rng.uniform(0.99, 1.01, guess.x.shape) / scale[:, None]
    u = np.clip(guess.u + rng.uniform(-0.05, 0.05, guess.u.shape), -1, 1)
    z0 = layout.join(x, u, 0.2)
    functions = [constraints.defect_constraints(system.rhs, point, scheme == "hermite-simpson",
                                                scale, layout, 0.2),
                 constraints.rest_accelerations(problem, system.rhs, point, scale, layout),
                 constraints.pointwise(system.residual, scale, layout, "balance")]
    z = ca.MX.sym("z", layout.size)
    for function in functions:
        exact = np.array(ca.Function("J", [z], [ca.jacobian(function(z), z)])(z0))
        step, numeric = 1e-7, np.zeros_like(exact)   # its error is O(step²): 3e-6 relative
        for i in range(layout.size):
            e = np.zeros(layout.size)
            e[i] = step
            numeric[:, i] = (np.array(function(z0 + e)) - np.array(function(z0 - e))).ravel()
        numeric /= 2 * step
        size = np.abs(numeric) + 1e-3 * np.abs(numeric).max()
        assert (np.abs(exact - numeric) / size).max() < 2e-5


def test_cli_ballistic_with_compliant_tendons(tmp_path):
    from typer.testing import CliRunner

    from brachium.cli.main import app
    from brachium.io.storage import read_storage

    runner = CliRunner()
    bad = runner.invoke(app, ["ballistic", "ejc", "--tendons", "stiff", "--out", str(tmp_path)])
    assert bad.exit_code == 2 and "--tendons 'stiff'" in bad.output
    result = runner.invoke(app, ["ballistic", "ejc", "--nodes", "12", "--tendons", "compliant",
                                 "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    states = read_storage(tmp_path / "states.sto")
    assert "BIC.fiber_length" in states.columns
    # measured 2.3e-8 deg: the .sto's 10 significant digits (up to 3e-8 deg here)
    assert abs(np.degrees(states["elbow_flexion"].iloc[-1] - EJC_END["elbow_flexion"])) < 1e-6
    assert (tmp_path / "ballistic.png").stat().st_size > 0


def test_the_rest_state_holds_the_posture_with_the_limit_forces(ejc):
    """Seed 000's rest state where a coordinate limit force acts (a stop at 30 deg of elbow
    flexion, the start at 10 deg): the muscles hold gravity less that force, so the ODE the
    problem integrates starts at zero acceleration (before, 1-4 rad/s^2 on MoBL-ARMS)."""
    from brachium.dynamics import free_coordinates
    from brachium.model import CoordinateLimitForce
    from brachium.motion.muscle_ode import muscle_driven_ode
    from brachium.muscle.replace import degroote_muscles
    from brachium.optimal_control.rest_state import rest_state

    stop = CoordinateLimitForce("stop", "elbow_flexion", 10.0, np.radians(120.0), 10.0,
                                np.radians(30.0))
    model = degroote_muscles(replace(ejc, limit_forces=(stop,)))
    assert brachium.coordinate_limit_forces(model, [[np.radians(10.0), 0.0]], [[0.0, 0.0]]
                                            )[0, 0] > 0.5            # N m: it pushes
    names = free_coordinates(model)
    q = np.array([EJC_START.get(c, model.coordinate(c).default_value) for c in names])
    activations, _ = rest_state(model, q)
    x = np.concatenate([q, np.zeros(len(q)), activations])
    accelerations = np.array(muscle_driven_ode(model).rhs(x, activations)).ravel()
    np.testing.assert_allclose(accelerations[len(q):2 * len(q)], 0.0, atol=1e-9)


def test_a_path_constraint_holds_at_every_node(ejc, solution):
    """The elbow's speed capped at 60 % of the minimum-time movement's peak: the cap holds at
    every node, the movement takes at least the distance over the cap, and longer than
    without it; an impossible cap is reported by its name, row and node."""
    import casadi as ca

    from brachium.muscle.replace import degroote_muscles
    from brachium.optimal_control import PathConstraint

    model = degroote_muscles(ejc)
    names = OptimalControlProblem(model).state_names
    cap = 0.6 * solution.states["elbow_flexion_u"].abs().max()
    x, u = ca.SX.sym("x", len(names)), ca.SX.sym("u", len(OptimalControlProblem(model)
                                                          .control_names))
    speed = ca.Function("speed", [x, u], [x[names.index("elbow_flexion_u")]])
    capped = PathConstraint("elbow speed cap", speed, ("elbow_flexion_u",), -cap, cap)
    start = {**EJC_START, "elbow_flexion_u": 0.0, "pro_sup_u": 0.0}
    end = {**EJC_END, "elbow_flexion_u": 0.0, "pro_sup_u": 0.0}
    problem = OptimalControlProblem(model, initial=start, final=end, rest_acceleration=True,
                                    effort_weight=1e-3, nodes=20, path_constraints=(capped,))
    slow = solve(problem)
    assert slow.status == "Solve_Succeeded"
    assert slow.states["elbow_flexion_u"].abs().max() <= cap + 1e-6
    distance = EJC_END["elbow_flexion"] - EJC_START["elbow_flexion"]
    assert slow.final_time >= distance / cap
    assert slow.final_time > solution.final_time + 0.01
    stuck = replace(problem, final_time=0.5 * distance / cap)
    report = solve(stuck, options={"ipopt.max_iter": 20}).violations
    assert "elbow speed cap (elbow_flexion_u) violated by" in report and "at node" in report
    with pytest.raises(InputError, match="2 rows but 1 labels"):
        PathConstraint("bad", ca.Function("two", [x, u], [x[:2]]), ("one",))
