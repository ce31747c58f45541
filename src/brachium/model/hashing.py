"""The hash of a large frozen model object, computed once.

A frozen dataclass's generated hash walks every field each time; for a model (or a muscle with
its path) that is milliseconds, paid at every lookup of a cached compiled function. Assign these
in the class body (``__hash__ = cached_hash``): the dataclass decorator keeps an explicit
``__hash__``."""

from __future__ import annotations

import dataclasses


def cached_hash(self) -> int:
    """The hash of the compared fields, stored on the instance the first time."""
    cached = self.__dict__.get("_hash")
    if cached is None:
        cached = hash(tuple(getattr(self, f.name) for f in dataclasses.fields(self) if f.compare))
        self.__dict__["_hash"] = cached          # past the frozen __setattr__
    return cached


def state_without_hash(self) -> dict:
    """Pickled state without the stored hash (string hashes differ between processes)."""
    return {k: v for k, v in self.__dict__.items() if k != "_hash"}
