"""Built-in models (data files in ``brachium/models``) and the registry of named protocol sets.

A protocol set applies to any model that has its coordinates (names as OpenSim models use
them): "ejc" (seed 000, the built-in EJC's ``elbow_flexion`` and ``pro_sup``) and "holzbaur"
(seed 002, MoBL-ARMS / Holzbaur 2005 names: ``elv_angle``, ``shoulder_elv``, ``shoulder_rot``,
``elbow_flexion``, ``pro_sup``, ``flexion``, ``deviation``, ``MCP2_flex``)."""

from __future__ import annotations

import functools
from importlib.resources import files
from pathlib import Path

from .analysis.holzbaur import protocols_by_name
from .analysis.protocols import Protocol
from .errors import InputError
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
#: Protocol sets by name: set -> protocol name -> Protocol.
PROTOCOLS = {"ejc": {p.name: p for p in EJC_PROTOCOLS}, "holzbaur": protocols_by_name()}


def protocols_for(model: Model) -> dict[str, Protocol]:
    """Every registered protocol ``model`` can run, by name; a name that two sets share is
    given as ``set:name`` (that form is always accepted by :func:`find_protocol`)."""
    found: dict[str, list[tuple[str, Protocol]]] = {}
    for set_name, protocols in PROTOCOLS.items():
        for name, protocol in protocols.items():
            if protocol.unavailable_reason(model) is None:
                found.setdefault(name, []).append((set_name, protocol))
    return {(name if len(hits) == 1 else f"{set_name}:{name}"): protocol
            for name, hits in found.items() for set_name, protocol in hits}


def find_protocol(model: Model, name: str) -> Protocol:
    """A registered protocol by name (or ``set:name``) that ``model`` can run; the error lists
    the ones it can, or says why the named one cannot run."""
    set_name, _, bare = name.rpartition(":")
    if set_name:
        candidates = [PROTOCOLS[set_name][bare]] if bare in PROTOCOLS.get(set_name, {}) else []
    else:
        candidates = [protocols[name] for protocols in PROTOCOLS.values() if name in protocols]
    usable = [p for p in candidates if p.unavailable_reason(model) is None]
    if len(usable) == 1:
        return usable[0]
    if len(usable) > 1:
        raise InputError(f"protocol '{name}' is in several sets; name one as set:{name} "
                         f"(sets: {sorted(s for s, p in PROTOCOLS.items() if name in p)})")
    known = sorted(protocols_for(model))
    if candidates:
        raise InputError(f"protocol '{name}' cannot run on model '{model.name}': "
                         f"{candidates[0].unavailable_reason(model)}; it can run {known}")
    raise InputError(f"unknown protocol '{name}'; model '{model.name}' can run {known}")


@functools.cache
def builtin_model(name: str) -> Model:
    """Read a built-in model from its data file (once per process; models are immutable)."""
    return read_osim(Path(str(files("brachium") / "models" / MODEL_FILES[name])))
