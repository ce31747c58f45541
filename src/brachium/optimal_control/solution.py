"""The result of an optimal control problem, and initial guesses."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..io.storage import write_storage
from ..model import Model
from ..muscle.families import curve_family


@dataclass(frozen=True)
class Guess:
    """States x (n_x, N + 1), controls u (n_u, N + 1) on the nodes, and the final time (s)."""

    x: np.ndarray
    u: np.ndarray
    final_time: float


@dataclass(frozen=True)
class Solution:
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
                   solve_seconds=elapsed, violations=violations, model=problem.model)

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
    ends, the rigid-tendon fibre length along the guessed motion), excitations 0.1, fibre
    velocities 0, the final time mid-range."""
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
    _rigid_fiber_lengths(problem, x, lower, upper)
    u = np.zeros((len(problem.control_names), problem.nodes + 1))
    m = len(problem.model.muscles)
    u[:m] = 0.1
    for k, name in enumerate(problem.control_names[m:]):       # the fibre lengths' rates
        muscle = problem.model.muscle(name.split(".")[0])
        rate = np.gradient(x[names.index(f"{muscle.name}.fiber_length")], tau * t_f)
        u[m + k] = np.clip(rate / curve_family(muscle).velocity_unit(muscle), -1.0, 1.0)
    return Guess(x, u, t_f)


def _rigid_fiber_lengths(problem, x, lower, upper) -> None:
    """Fill the fibre-length rows of ``x`` not given at both ends with the fibre length a rigid
    tendon would leave at the guessed postures (within the bounds)."""
    from ..analysis.geometry import evaluate_geometry
    from ..compile import compile_model
    from ..dynamics import compile_dynamics
    from ..muscle.pennation import fiber_length_from_projection

    model, names = problem.model, problem.state_names
    rows = [i for i, n in enumerate(names) if n.endswith(".fiber_length")
            and not (n in problem.initial and n in problem.final)]
    if not rows:
        return
    n = len([c for c in names if c.endswith("_u")])
    full = compile_dynamics(model).full_coordinates(model, x[:n].T)
    lengths = evaluate_geometry(compile_model(model), full)[0]          # (N + 1, M)
    for i in rows:
        muscle = model.muscle(names[i].removesuffix(".fiber_length"))
        j = model.muscle_names.index(muscle.name)
        spanned = fiber_length_from_projection(lengths[:, j] - muscle.tendon_slack_length,
                                               muscle.fiber_width)
        x[i] = np.clip(spanned, lower[i], upper[i])


def guess_from(problem, solution: Solution | Guess) -> Guess:
    """A guess on ``problem``'s nodes from another solution (interpolated in normalised time)."""
    guess = solution.as_guess() if isinstance(solution, Solution) else solution
    old = np.linspace(0, 1, guess.x.shape[1])
    new = np.linspace(0, 1, problem.nodes + 1)
    resample = lambda v: np.array([np.interp(new, old, row) for row in v])  # noqa: E731
    return Guess(resample(guess.x), resample(guess.u), guess.final_time)
