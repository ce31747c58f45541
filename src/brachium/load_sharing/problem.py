"""The per-frame load-sharing problem as arrays (frames first).

Unknowns x (n = muscles + reserve actuators); forces f = s ∘ x + p (N); per frame

    minimise Σ x²   subject to   A x = b,   lower <= x <= upper,

with A = R diag(s) (R: moment arms about the free coordinates, a unit column per reserve), and
b = τ − R p (τ: inverse-dynamics generalized forces, p: passive muscle forces). The model's
coordinates are its free (independent, unlocked) ones, so the equations of motion hold exactly
with no constraint forces among the unknowns; joint reaction forces follow from f afterwards.

cost="activation" is OpenSim's StaticOptimization: x is activation, s the muscle's strength
(``strength="rigid_tendon"``: its rigid-tendon force at full activation at the frame's length
and speed, OpenSim's ``use_muscle_physiology``; ``"max_isometric"``: F_o), bounds
[minimum activation, 1]. cost="stress" is seed 001's sum of squared stresses with a uniform
specific tension K (PCSA = F_o / K): x = f / F_o, bounds 0 <= f <= K·PCSA = F_o, or the
rigid-tendon strength with ``strength="rigid_tendon"``. ``strength="compliant_tendon"``: the
isometric tendon force at full activation less that at none (``passive=True`` adds the latter).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..analysis.geometry import checked_geometry
from ..compile import compile_model
from ..errors import InputError
from ..model import Model
from ..motion.inverse_dynamics import MotionStates, generalized_force_label
from ..path_checks import PathChecks
from .strength import compliant_tendon_strength, rigid_tendon_strength

COSTS = ("stress", "activation")
STRENGTHS = ("max_isometric", "rigid_tendon", "compliant_tendon")


@dataclass(frozen=True)
class LoadSharingProblem:
    """Arrays of the problem (see the module docstring); ``names``: muscles then reserves."""

    times: np.ndarray            # (N,) s
    coordinates: tuple[str, ...]  # free coordinates (C)
    labels: tuple[str, ...]      # their generalized-force labels
    names: tuple[str, ...]       # unknowns (n)
    n_muscles: int
    moment_arms: np.ndarray      # (N, C, n) m (reserves: 1)
    scale: np.ndarray            # s (N, n)
    passive: np.ndarray          # p (N, n) N
    tau: np.ndarray              # (N, C) inverse dynamics, N·m or N
    lower: np.ndarray            # (N, n)
    upper: np.ndarray            # (N, n)
    mt_length: np.ndarray        # (N, M) m
    cost: str
    path_checks: PathChecks | None = None   # repaired and flagged muscle paths, per frame

    @property
    def A(self) -> np.ndarray:
        return self.moment_arms * self.scale[:, None, :]

    @property
    def b(self) -> np.ndarray:
        return self.tau - np.einsum("kcn,kn->kc", self.moment_arms, self.passive)

    def forces(self, x: np.ndarray) -> np.ndarray:
        """f = s x + p (N, n), in N (reserves: N·m or N)."""
        return self.scale * x + self.passive

    def with_bounds(self, lower: np.ndarray, upper: np.ndarray) -> LoadSharingProblem:
        return replace(self, lower=lower, upper=upper)


def build_problem(model: Model, states: MotionStates, *, cost: str = "stress",
                  strength: str | None = None, passive: bool = False,
                  activation_floor: float | None = None,
                  reserves: float | dict[str, float] | None = None, jit: bool | None = None
                  ) -> LoadSharingProblem:
    """The problem at every frame of ``states`` (``motion.inverse_dynamics.motion_states``);
    ``jit``: muscle geometry as machine code (``compile_model``; None: where cached)."""
    if cost not in COSTS:
        raise InputError(f"cost '{cost}': expected one of {COSTS}")
    strength = strength or ("rigid_tendon" if cost == "activation" else "max_isometric")
    if strength not in STRENGTHS:
        raise InputError(f"strength '{strength}': expected one of {STRENGTHS}")
    muscles = list(model.muscles)
    if not muscles:
        raise InputError(f"model '{model.name}' has no muscles to share the load")
    if activation_floor is not None and not 0 <= activation_floor < 1:
        raise InputError(f"activation floor must lie in 0..1 (exclusive of 1), got "
                         f"{activation_floor}")
    geometry = checked_geometry(compile_model(model, jit=jit), states.q)
    lengths, arms = geometry
    columns = [model.coordinate_index(c) for c in states.coordinates]
    R = arms[:, :, columns].transpose(0, 2, 1)                      # (N, C, M)
    f_max = np.array([m.max_isometric_force for m in muscles])
    N = len(states.times)
    if strength == "compliant_tendon":
        active, passive_force = compliant_tendon_strength(muscles, lengths)
    elif strength == "rigid_tendon" or passive:
        speeds = -np.einsum("kcm,kc->km", R, states.qdot)
        active, passive_force = rigid_tendon_strength(muscles, lengths, speeds, jit=jit)
    strong = np.broadcast_to(f_max, (N, len(muscles))) if strength == "max_isometric" else active
    if cost == "activation":
        scale, upper = strong, np.ones((N, len(muscles)))
        floors = [m.minimum_activation for m in muscles] if activation_floor is None \
            else [activation_floor] * len(muscles)
        lower = np.broadcast_to(np.array(floors, float), (N, len(muscles)))
    else:
        scale, upper = np.broadcast_to(f_max, (N, len(muscles))), strong / f_max
        lower = np.full((N, len(muscles)), activation_floor or 0.0)
    p = passive_force if passive else np.zeros((N, len(muscles)))
    reserve = _reserves(model, states.coordinates, reserves)
    unit = np.zeros((N, len(states.coordinates), len(reserve)))
    for j, (coordinate, _) in enumerate(reserve):
        unit[:, states.coordinates.index(coordinate), j] = 1.0
    optimal = np.array([force for _, force in reserve], float)
    pad = (N, len(reserve))
    return LoadSharingProblem(
        times=states.times, coordinates=states.coordinates,
        labels=tuple(generalized_force_label(model, c) for c in states.coordinates),
        names=tuple(model.muscle_names) + tuple(f"{c}_reserve" for c, _ in reserve),
        n_muscles=len(muscles), moment_arms=np.concatenate([R, unit], axis=2),
        scale=np.hstack([scale, np.broadcast_to(optimal, pad)]),
        passive=np.hstack([p, np.zeros(pad)]), tau=states.tau,
        lower=np.hstack([lower, np.full(pad, -np.inf)]),
        upper=np.hstack([upper, np.full(pad, np.inf)]), mt_length=lengths, cost=cost,
        path_checks=geometry.checks)


def _reserves(model: Model, coordinates, reserves) -> list[tuple[str, float]]:
    """[(coordinate, optimal force)]: a float gives every free coordinate one."""
    if reserves is None:
        return []
    if not isinstance(reserves, dict):
        reserves = dict.fromkeys(coordinates, float(reserves))
    unknown = [c for c in reserves if c not in coordinates]
    if unknown:
        raise InputError(f"reserves: {unknown} are not free coordinates of model "
                         f"'{model.name}' ({list(coordinates)})")
    bad = [c for c, force in reserves.items() if not (np.isfinite(force) and force > 0)]
    if bad:
        raise InputError(f"reserves: optimal force of {bad} must be positive")
    return list(reserves.items())
