"""Activation dynamics: excitation u in [0, 1] -> activation a, in the two published forms,
De Groote's smooth one and OpenSim 2.x's Thelen form; :func:`activation_rate` picks a muscle's.

Both return da/dt (1/s) and work on floats, arrays and CasADi symbols.
"""

from __future__ import annotations

from .. import mathops as mo
from . import degroote2016, thelen2003_deprecated
from .families import curve_family


def activation_rate_gonzalez(excitation, activation, tau_rise, tau_fall, minimum_activation=0.0):
    """Gonzalez et al. (seed 000) eq. (1):
    da/dt = (u - a) u / τ_rise + [u - (a - a_min) - (u - a) u] / τ_fall.

    At u = 0 it decays to a_min with time constant τ_fall; at u = 1 it rises towards 1 with time
    constant τ_rise (plus a small drift a_min/τ_fall). Time constants in s."""
    u, a = excitation, activation
    return (u - a) * u / tau_rise + (u - (a - minimum_activation) - (u - a) * u) / tau_fall


def activation_rate_thelen(excitation, activation, tau_activation, tau_deactivation,
                           minimum_activation=0.01, clamp_excitation=True):
    """Winters/Thelen form (seed 001 eq. A.3, OpenSim ``Thelen2003Muscle``):
    da/dt = (u - a)/τ, τ = τ_act (0.5 + 1.5 a) if u > a else τ_deact / (0.5 + 1.5 a).

    Activation is clamped to [a_min, 1] before use, as OpenSim does. ``clamp_excitation``: so is
    the excitation, so that activation settles at the floor; OpenSim 4.6 does not clamp it, and
    its activation state then falls below the floor (linearly, about -0.13/s at zero excitation)
    while the force uses the floor. τ in s."""
    a = mo.clip(activation, minimum_activation, 1.0)
    if clamp_excitation:
        excitation = mo.clip(excitation, minimum_activation, 1.0)
    scale = 0.5 + 1.5 * a
    tau = mo.where(excitation > a, tau_activation * scale, tau_deactivation / scale)
    return (excitation - a) / tau


def activation_rate_degroote(excitation, activation, tau_activation, tau_deactivation,
                             smoothing=10.0):
    """De Groote et al. (2016), OpenSim's ``DeGrooteFregly2016Muscle``: with f = ½ tanh(b (u − a))
    and z = 0.5 + 1.5 a, da/dt = [(f + ½)/(τ_act z) + (½ − f) z/τ_deact] (u − a). Smooth
    everywhere (for optimal control); b = ``smoothing``. τ in s."""
    u, a = excitation, activation
    f = 0.5 * mo.tanh(smoothing * (u - a))
    z = 0.5 + 1.5 * a
    return ((f + 0.5) / (tau_activation * z) + (0.5 - f) * z / tau_deactivation) * (u - a)


def activation_rate_thelen_deprecated(excitation, activation, tau_activation, tau_deactivation):
    """OpenSim 2.x's ``Thelen2003Muscle``: da/dt = (u - a)/τ, τ = τ_act if u >= a else τ_deact;
    no activation-dependent factor and no floor. τ in s."""
    tau = mo.where(excitation >= activation, tau_activation, tau_deactivation)
    return (excitation - activation) / tau


def activation_rate(muscle, excitation, activation, excitation_floor: bool = True):
    """da/dt of ``muscle`` as OpenSim integrates it: De Groote's smooth form for
    DeGrooteFregly2016 muscles, the Thelen form for Thelen and Millard muscles
    (``excitation_floor``: see :func:`activation_rate_thelen`), OpenSim 2.x's for
    Thelen2003Muscle_Deprecated ones."""
    family = curve_family(muscle)
    if family is thelen2003_deprecated:
        return activation_rate_thelen_deprecated(excitation, activation,
                                                 muscle.activation_time_constant,
                                                 muscle.deactivation_time_constant)
    if family is degroote2016:
        return activation_rate_degroote(excitation, activation, muscle.activation_time_constant,
                                        muscle.deactivation_time_constant,
                                        muscle.curves.activation_smoothing)
    return activation_rate_thelen(excitation, activation, muscle.activation_time_constant,
                                  muscle.deactivation_time_constant, muscle.minimum_activation,
                                  excitation_floor)
