"""Replace a model's muscles by De Groote-Fregly 2016 muscles with the same parameters, as OpenSim
Moco's ``DeGrooteFregly2016Muscle::replaceMuscles`` does before optimal control: smooth curves
(C∞), the same F_o, l_o, l_s, pennation, v_max and time constants; Thelen's FmaxMuscleStrain and
FmaxTendonStrain (Millard's strains at one normalised force, and its damping) carry over.
"""

from __future__ import annotations

import dataclasses

from ..errors import ModelError
from ..model import DeGrooteFregly2016Curves, Millard2012Curves, Model, Thelen2003Curves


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
