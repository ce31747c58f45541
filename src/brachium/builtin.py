"""Built-in models (data files in ``brachium/models``) and their standard protocols."""

from __future__ import annotations

import functools
from importlib.resources import files
from pathlib import Path

from .analysis.protocols import Protocol
from .io.osim import read_osim
from .model import Model

MODEL_FILES = {"ejc": "ejc.osim"}

_ELBOW = tuple(float(a) for a in range(0, 141, 5))
_FOREARM = tuple(float(a) for a in range(-90, 91, 5))

#: Gonzalez et al. (seed 000): elbow flexion and extension with the forearm supinated and
#: pronated, forearm pronation and supination with the elbow extended and at 90 deg flexion.
#: pro_sup is positive in pronation; full supination/pronation are -90/+90 deg.
EJC_PROTOCOLS = (
    Protocol("flexion_supinated", "elbow_flexion", +1, "elbow_flexion", _ELBOW, {"pro_sup": -90}),
    Protocol("flexion_pronated", "elbow_flexion", +1, "elbow_flexion", _ELBOW, {"pro_sup": 90}),
    Protocol("extension_supinated", "elbow_flexion", -1, "elbow_flexion", _ELBOW, {"pro_sup": -90}),
    Protocol("extension_pronated", "elbow_flexion", -1, "elbow_flexion", _ELBOW, {"pro_sup": 90}),
    Protocol("pronation_extended", "pro_sup", +1, "pro_sup", _FOREARM, {"elbow_flexion": 0}),
    Protocol("pronation_flexed", "pro_sup", +1, "pro_sup", _FOREARM, {"elbow_flexion": 90}),
    Protocol("supination_extended", "pro_sup", -1, "pro_sup", _FOREARM, {"elbow_flexion": 0}),
    Protocol("supination_flexed", "pro_sup", -1, "pro_sup", _FOREARM, {"elbow_flexion": 90}),
)
PROTOCOLS = {"ejc": {p.name: p for p in EJC_PROTOCOLS}}


@functools.cache
def builtin_model(name: str) -> Model:
    """Read a built-in model from its data file (once per process; models are immutable)."""
    return read_osim(Path(str(files("brachium") / "models" / MODEL_FILES[name])))
