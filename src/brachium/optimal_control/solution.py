"""The result of an optimal control problem, and initial guesses."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..io.storage import write_storage
from ..model import Model
from ..muscle.families import curve_family
from ..path_checks import PathChecks, path_tables, trajectory_checks, with_path_message
from ..results import Result


@dataclass(frozen=True)
class Guess:
    """States x (n_x, N + 1), controls u (n_u, N + 1) on the nodes, and the final time (s)."""

    x: np.ndarray
    u: np.ndarray
    final_time: float


@dataclass(frozen=True)
class Solution(Result):
    """IPOPT's ``status`` (e.g. "Solve_Succeeded"), ``success``, ``iterations``, ``objective``,
    ``final_time`` (s), ``states`` and ``controls`` (excitations, then compliant muscles'
    normalised fibre velocities) per node (DataFrames indexed by time), tendon ``forces`` (N),
    the wall time of transcription and solve (s), where a failed iterate breaks the
    constraints (``violations``), and the problem's ``model`` (after any muscle replacement:
    what ``brachium.simulate`` replays the excitations on)."""

    status: str
    success: bool
    iterations: int
    objective: float
    final_time: float
    states: pd.DataFrame
    controls: pd.DataFrame
    forces: pd.DataFrame
    solve_seconds: float
    violations: str = ""
    model: Model | None = None
    path_checks: PathChecks | None = None
    """Muscle paths that were impossible at nodes of the solution (used as computed)."""

    @classmethod
    def from_values(cls, problem, x, u, t_f, objective, stats, ok, elapsed, violations
                    ) -> Solution:
        """From states x (n_x, N + 1), excitations u (n_u, N + 1) and IPOPT's ``stats``."""
        times = pd.Index(np.linspace(0.0, t_f, problem.nodes + 1), name="time")
        system = problem.system
        forces = np.array(system.tendon.map(x.shape[1])(x)).reshape(-1, x.shape[1])
        muscles = list(problem.model.muscle_names)
        return cls(status=str(stats.get("return_status", "unknown")), success=ok,
                   iterations=int(stats.get("iter_count", -1)), objective=objective,
                   final_time=t_f,
                   states=pd.DataFrame(x.T, index=times, columns=problem.state_names),
                   controls=pd.DataFrame(u.T, index=times, columns=problem.control_names),
                   forces=pd.DataFrame(forces.T, index=times, columns=muscles),
                   solve_seconds=elapsed, violations=violations, model=problem.model,
                   path_checks=trajectory_checks(problem.model, pd.DataFrame(
                       x.T, columns=problem.state_names)))

    @property
    def message(self) -> str:
        """IPOPT's status, and where a failed iterate breaks the constraints."""
        text = f"IPOPT: {self.status} after {self.iterations} iterations"
        text = text if self.success or not self.violations else f"{text}; {self.violations}"
        return with_path_message(text, self.path_checks)

    def to_dataframe(self) -> pd.DataFrame:
        """States per node (index time, s)."""
        return self.states

    def tables(self) -> dict[str, pd.DataFrame]:
        return {"states": self.states, "controls": self.controls, "forces": self.forces,
                **path_tables(self.path_checks)}

    def figures(self, folder: Path) -> list[Path]:
        return [self.plot(folder / "solution.png")]

    def summary(self) -> dict:
        return {"status": self.status, "iterations": self.iterations,
                "final_time_s": self.final_time, "objective": self.objective}

    @property
    def excitations(self) -> pd.DataFrame:
        """The excitations alone (a column per muscle)."""
        return self.controls[list(self.forces.columns)]

    def to_sto(self, folder: str | Path) -> list[Path]:
        """states.sto (radians), controls.sto and forces.sto in ``folder``."""
        folder = Path(folder)
        return [write_storage(self.states, folder / "states.sto", name="states", in_degrees=False),
                write_storage(self.controls, folder / "controls.sto", name="controls"),
                write_storage(self.forces, folder / "forces.sto", name="forces")]

    def plot(self, path: str | Path, groups: dict[str, list[str]] | None = None) -> Path:
        """Coordinates (degrees), excitations and activations, and tendon forces per group."""
        from ..plots import Panel, plot_panels

        t = self.states.index.to_numpy()
        coordinates = [c for c in self.states.columns if f"{c}_u" in self.states.columns]
        panels = [Panel("coordinates", "time (s)", "angle (deg)",
                        [(c, t, np.degrees(self.states[c].to_numpy()), f"C{k}-")
                         for k, c in enumerate(coordinates)])]
        groups = groups or {"muscles": list(self.forces.columns)}
        for title, names in groups.items():
            panels.append(Panel(f"{title}: force", "time (s)", "tendon force (N)",
                                [(n, t, self.forces[n].to_numpy(), f"C{k}-")
                                 for k, n in enumerate(names)]))
            panels.append(Panel(f"{title}: excitation (—), activation (--)", "time (s)", "",
                                [(n, t, self.controls[n].to_numpy(), f"C{k}-")
                                 for k, n in enumerate(names)]
                                + [("", t, self.states[f"{n}.activation"].to_numpy(), f"C{k}--")
                                   for k, n in enumerate(names)]))
        return plot_panels(panels, path, columns=3)

    def as_guess(self) -> Guess:
        return Guess(self.states.to_numpy().T, self.controls.to_numpy().T, self.final_time)


def linear_guess(problem) -> Guess:
    """States linear from the initial to the final values (a state given at one end only is
    held there; one given at neither, midway in its bounds; a fibre length not given at both
    ends, the isometric equilibrium along the guessed motion and activations), excitations 0.1,
    fibre velocities from the fibre lengths' rates, the final time mid-range."""
    lower, upper = problem.state_bounds()
    names = problem.state_names
    middle = np.where(np.isfinite(lower) & np.isfinite(upper), (lower + upper) / 2,
                      np.where(np.isfinite(lower), lower, 0.0))
    for i, name in enumerate(names):
        if name.endswith(".activation"):
            middle[i] = 0.1
        if name.endswith("_u"):
            middle[i] = 0.0
    start = np.array([problem.initial.get(n, problem.final.get(n, middle[i]))
                      for i, n in enumerate(names)])
    end = np.array([problem.final.get(n, start[i]) for i, n in enumerate(names)])
    tau = np.linspace(0, 1, problem.nodes + 1)
    x = start[:, None] + (end - start)[:, None] * tau
    t = problem.final_time
    t_f = float(np.mean(t)) if isinstance(t, tuple) else float(t)
    speeds = [i for i, n in enumerate(names) if n.endswith("_u")]
    for i in speeds:                       # the speeds of the linear path
        coordinate = names.index(names[i][:-2])
        x[i] = (end[coordinate] - start[coordinate]) / t_f
    _equilibrium_fiber_lengths(problem, x, lower, upper)
    u = np.zeros((len(problem.control_names), problem.nodes + 1))
    m = len(problem.model.muscles)
    u[:m] = 0.1
    u[m:] = _velocity_guess(problem, x, t_f)
    return Guess(x, u, t_f)


def _equilibrium_fiber_lengths(problem, x, lower, upper) -> None:
    """Fill the fibre-length rows of ``x`` not given at both ends with the isometric
    equilibrium fibre lengths at the guessed postures and activations (within the bounds)."""
    from ..muscle.equilibrium import solve_isometric_equilibrium

    names = problem.state_names
    rows = [i for i, n in enumerate(names) if n.endswith(".fiber_length")
            and not (n in problem.initial and n in problem.final)]
    if not rows:
        return
    muscles = [problem.model.muscle(names[i].removesuffix(".fiber_length")) for i in rows]
    lengths = _mt_lengths(problem, x, muscles)
    activation = np.array([x[names.index(f"{m.name}.activation")] for m in muscles]).T
    state = solve_isometric_equilibrium(muscles, lengths, activation)
    for k, i in enumerate(rows):
        x[i] = np.clip(state.fiber_length[:, k], lower[i], upper[i])


def _mt_lengths(problem, x, muscles) -> np.ndarray:
    """Muscle-tendon lengths (N + 1, len(muscles)) at the postures of states ``x``."""
    from ..analysis.geometry import evaluate_geometry
    from ..compile import compile_model
    from ..dynamics import compile_dynamics

    model = problem.model
    n = len([c for c in problem.state_names if c.endswith("_u")])
    full = compile_dynamics(model).full_coordinates(model, x[:n].T)
    lengths = evaluate_geometry(compile_model(model), full)[0]
    return lengths[:, [model.muscle_names.index(m.name) for m in muscles]]


def _velocity_guess(problem, x, t_f) -> np.ndarray:
    """Normalised fibre velocities (C, N + 1): the rates of the fibre-length rows of ``x``."""
    names, m = problem.state_names, len(problem.model.muscles)
    times = np.linspace(0.0, t_f, problem.nodes + 1)
    rows = []
    for name in problem.control_names[m:]:
        muscle = problem.model.muscle(name.removesuffix(".normalized_fiber_velocity"))
        rate = np.gradient(x[names.index(f"{muscle.name}.fiber_length")], times)
        rows.append(np.clip(rate / curve_family(muscle).velocity_unit(muscle), -1.0, 1.0))
    return np.array(rows).reshape(-1, problem.nodes + 1)


def compliant_guess(problem, rigid: Solution) -> Guess:
    """A guess for a compliant-tendon ``problem`` from a rigid-tendon solution of the same
    movement: its coordinates, speeds, activations and excitations, and the fibre lengths at
    which the tendons carry its tendon forces (the tendon curve inverted), their rates as the
    fibre velocities."""
    from ..muscle import degroote2016
    from ..muscle.pennation import fiber_length_from_projection

    old = np.linspace(0, 1, len(rigid.states))
    new = np.linspace(0, 1, problem.nodes + 1)
    resample = lambda v: np.interp(new, old, v)  # noqa: E731
    names, lower, upper = problem.state_names, *problem.state_bounds()
    x = np.zeros((len(names), problem.nodes + 1))
    for i, name in enumerate(names):
        if name in rigid.states:
            x[i] = resample(rigid.states[name].to_numpy())
    fibres = [i for i, n in enumerate(names) if n.endswith(".fiber_length")]
    muscles = [problem.model.muscle(names[i].removesuffix(".fiber_length")) for i in fibres]
    lengths = _mt_lengths(problem, x, muscles)
    for k, (i, muscle) in enumerate(zip(fibres, muscles, strict=True)):
        force = np.maximum(resample(rigid.forces[muscle.name].to_numpy()), 0.0)
        strain = degroote2016.tendon_strain(force / muscle.max_isometric_force, muscle.curves)
        along = lengths[:, k] - muscle.tendon_slack_length * (1.0 + strain)
        x[i] = np.clip(fiber_length_from_projection(along, muscle.fiber_width), lower[i],
                       upper[i])
    m = len(problem.model.muscles)
    u = np.zeros((len(problem.control_names), problem.nodes + 1))
    u[:m] = [resample(rigid.controls[name].to_numpy()) for name in problem.model.muscle_names]
    u[m:] = _velocity_guess(problem, x, rigid.final_time)
    return Guess(x, u, rigid.final_time)


def guess_from(problem, solution: Solution | Guess) -> Guess:
    """A guess on ``problem``'s nodes from another solution (interpolated in normalised time)."""
    guess = solution.as_guess() if isinstance(solution, Solution) else solution
    old = np.linspace(0, 1, guess.x.shape[1])
    new = np.linspace(0, 1, problem.nodes + 1)
    resample = lambda v: np.array([np.interp(new, old, row) for row in v])  # noqa: E731
    return Guess(resample(guess.x), resample(guess.u), guess.final_time)
