"""Replace a model's muscles by another muscle model with the same parameters.

* :func:`degroote_muscles`: De Groote-Fregly 2016 muscles, as OpenSim Moco's
  ``DeGrooteFregly2016Muscle::replaceMuscles`` does before optimal control: smooth curves (C∞),
  the same F_o, l_o, l_s, pennation, v_max and time constants; Thelen's FmaxMuscleStrain and
  FmaxTendonStrain (Millard's strains at one normalised force, and its damping) carry over.
* :func:`deprecated_thelen_muscles`: OpenSim 2.x's Thelen muscles (3.x's
  ``Thelen2003Muscle_Deprecated``), to reproduce results made with OpenSim 2.x or 3.x from a
  model in today's format.
"""

from __future__ import annotations

import dataclasses
import math

from ..errors import ModelError
from ..model import (
    DeGrooteFregly2016Curves,
    Millard2012Curves,
    Model,
    Thelen2003Curves,
    Thelen2003DeprecatedCurves,
)


def degroote_muscles(model: Model, *, rigid_tendon: bool = True,
                     activation_smoothing: float = 10.0, fiber_damping: float | None = None
                     ) -> Model:
    """``model`` with every muscle a DeGrooteFregly2016 muscle (``rigid_tendon``: tendon
    compliance ignored). ``activation_smoothing``: the tanh steepness of the activation
    dynamics (Moco recommends 10; its default is 0.1). ``fiber_damping``: the normalised
    damping of every fibre (None: Millard's carries over, otherwise 0)."""
    def curves(m):
        c = _curves(m, activation_smoothing)
        return c if fiber_damping is None else dataclasses.replace(c, fiber_damping=fiber_damping)

    return dataclasses.replace(model, muscles=tuple(
        dataclasses.replace(m, curves=curves(m), ignore_tendon_compliance=rigid_tendon)
        for m in model.muscles))


def _curves(muscle, smoothing) -> DeGrooteFregly2016Curves:
    c = muscle.curves
    if isinstance(c, DeGrooteFregly2016Curves):
        return dataclasses.replace(c, activation_smoothing=smoothing)
    if isinstance(c, Thelen2003Curves):
        return DeGrooteFregly2016Curves(c.FmaxTendonStrain, c.FmaxMuscleStrain, smoothing, 0.0)
    if isinstance(c, Millard2012Curves):
        return DeGrooteFregly2016Curves(c.tendon_force_length_curve.strain_at_one_norm_force,
                                        c.fiber_force_length_curve.strain_at_one_norm_force,
                                        smoothing, c.fiber_damping)
    raise ModelError(f"muscle '{muscle.name}': cannot replace {type(c).__name__} muscles by "
                     "De Groote-Fregly ones (Thelen2003 and Millard2012 are supported, as in Moco)")


def deprecated_thelen_muscles(model: Model, *, damping: float = 0.05,
                              vmax0_fraction: float = 0.5) -> Model:
    """``model`` with every Thelen2003 muscle an OpenSim 2.x Thelen muscle
    (:mod:`.thelen2003_deprecated`) with the same F_o, l_o, l_s, pennation, time constants
    and Thelen curve parameters; Vmax = max_contraction_velocity, Vmax0 = ``vmax0_fraction`` x
    Vmax, normalised fibre ``damping`` (OpenSim 3.x's defaults: 0.05 and 5 of 10), no activation
    floor, pennation up to 90°. Other muscles are an error."""
    def replaced(m):
        c = m.curves
        if not isinstance(c, Thelen2003Curves):
            raise ModelError(f"muscle '{m.name}': only Thelen2003 muscles have an OpenSim 2.x "
                             f"form, not {type(c).__name__}")
        curves = Thelen2003DeprecatedCurves(
            c.FmaxTendonStrain, c.FmaxMuscleStrain, c.KshapeActive, c.KshapePassive, c.Af, c.Flen,
            damping, m.max_contraction_velocity, vmax0_fraction * m.max_contraction_velocity)
        return dataclasses.replace(m, curves=curves, minimum_activation=0.0,
                                   maximum_pennation_angle=math.pi / 2)

    return dataclasses.replace(model, muscles=tuple(replaced(m) for m in model.muscles))
