"""De Groote, Kinney, Rao, Fregly (2016) smooth muscle curves (C-infinity), for optimal control.

De Groote F et al. Evaluation of direct collocation optimal control problem formulations for
solving the muscle redundancy problem. Ann Biomed Eng 44:2922-2936, 2016. Constants as OpenSim
Moco's ``DeGrooteFregly2016Muscle``: its tendon curve uses c2 = 1, c3 = 0.2 (paper: 0.995, 0.25)
so that f_T(0) = 0, and kT = ln(6)/tendon_strain_at_one_norm_force (35 in the paper ⇔ strain
0.0512). Normalisation as in :mod:`brachium.muscle.thelen2003`.
"""

from __future__ import annotations

import numpy as np

from .. import mathops as mo
from ..model import DeGrooteFregly2016Curves

ACTIVATION_FLOOR = False           # activation used as given (clipped to [0, 1])
RIGID_TENDON_SLACK_AT_MINIMUM = False  # rigid tendon, fibre at its floor: fibre force
FAST_SYMBOLIC = True  # one frame's equilibrium by a CasADi function (closed-form curves)
ACTIVE_GAUSSIANS = (
    (0.8150671134243542, 1.055033428970575, 0.162384573599574, 0.063303448465465),
    (0.433004984392647, 0.716775413397760, -0.029947116970696, 0.200356847296188),
    (0.1, 1.0, 0.353553390593274, 0.0),
)
PASSIVE_SHAPE = 4.0                  # kPE
PASSIVE_MIN_LENGTH = 0.2             # normalised fibre length where f_P = 0
TENDON_C1, TENDON_C2, TENDON_C3 = 0.2, 1.0, 0.2
FV_D1, FV_D2, FV_D3, FV_D4 = -0.3211346127989808, -8.149, -0.374, 0.8825327733249912
FV_NEWTON_STEPS = 12                 # damped fibre velocity: Newton steps


def minimum_normalized_fiber_length(p) -> float:
    """No floor of the family's own: only the pennation limit bounds the fibre length."""
    return 0.0


def velocity_unit(muscle) -> float:
    """m/s per unit of normalised fibre velocity."""
    return muscle.max_contraction_velocity * muscle.optimal_fiber_length


def active_force_length(lceN, p: DeGrooteFregly2016Curves | None = None):
    """Sum of three Gaussian-like terms; f_L(1) = 1."""
    total = 0.0
    for b1, b2, b3, b4 in ACTIVE_GAUSSIANS:
        total = total + b1 * mo.exp(-0.5 * (lceN - b2) ** 2 / (b3 + b4 * lceN) ** 2)
    return total


def passive_force_length(lceN, p: DeGrooteFregly2016Curves):
    """Exponential, 0 at l = 0.2 and 1 at l = 1 + passive strain."""
    e0 = p.passive_fiber_strain_at_one_norm_force
    offset = np.exp(PASSIVE_SHAPE * (PASSIVE_MIN_LENGTH - 1.0) / e0)
    return ((mo.exp(PASSIVE_SHAPE * (lceN - 1.0) / e0) - offset)
            / (np.exp(PASSIVE_SHAPE) - offset))


def tendon_stiffness(p: DeGrooteFregly2016Curves) -> float:
    """kT such that f_T(tendon_strain_at_one_norm_force) = 1."""
    return np.log((1.0 + TENDON_C3) / TENDON_C1) / p.tendon_strain_at_one_norm_force


def tendon_force_length(strain, p: DeGrooteFregly2016Curves):
    """f_T(ε) = c1 exp(kT (ε + 1 - c2)) - c3; f_T(0) = 0, negative for ε < 0."""
    return TENDON_C1 * mo.exp(tendon_stiffness(p) * (strain + 1.0 - TENDON_C2)) - TENDON_C3


def tendon_strain(force, p: DeGrooteFregly2016Curves):
    """The strain at which f_T equals the normalised tendon force ``force`` (> -c3)."""
    return mo.log((force + TENDON_C3) / TENDON_C1) / tendon_stiffness(p) - 1.0 + TENDON_C2


def tendon_force_length_derivative(strain, p: DeGrooteFregly2016Curves):
    k = tendon_stiffness(p)
    return TENDON_C1 * k * mo.exp(k * (strain + 1.0 - TENDON_C2))


def force_velocity(vN):
    """f_V(v) = d1 asinh(d2 v + d3) + d4; f_V(0) = 1, f_V(-1) = 0 (v < 0 shortening)."""
    return FV_D1 * mo.arcsinh(FV_D2 * vN + FV_D3) + FV_D4


def fiber_force(activation, lceN, vN, p: DeGrooteFregly2016Curves):
    """Normalised fibre force a·f_L·f_V + f_P + damping·v, along the fibre."""
    return (activation * active_force_length(lceN, p) * force_velocity(vN)
            + passive_force_length(lceN, p) + p.fiber_damping * vN)


def force_velocity_inverse(fv):
    """Normalised fibre velocity giving f_V = fv."""
    return (mo.sinh((fv - FV_D4) / FV_D1) - FV_D3) / FV_D2


def fiber_velocity(activation, fal, force, p: DeGrooteFregly2016Curves | None = None):
    """Normalised fibre velocity v at which a·f_L·f_V(v) + damping·v equals the active force
    multiplier ``force``. Undamped: the inverse curve. Damped: the left side increases in v;
    FV_NEWTON_STEPS Newton steps from the undamped estimate (f_V within [0, 1.5]), which also
    covers a = 0, where the equation is linear."""
    beta = 0.0 if p is None else float(p.fiber_damping)
    if beta == 0.0:
        return force_velocity_inverse(force / (activation * fal))
    afl = activation * fal
    v = force_velocity_inverse(mo.clip(force / (mo.fmax(activation, 0.01) * mo.fmax(fal, 0.01)),
                                       0.0, 1.5))
    for _ in range(FV_NEWTON_STEPS):
        slope = FV_D1 * FV_D2 / mo.sqrt((FV_D2 * v + FV_D3) ** 2 + 1.0)
        v = v - (afl * force_velocity(v) + beta * v - force) / (afl * slope + beta)
    return v
