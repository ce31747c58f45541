"""The CLI's Ctrl-C guard (brachium.cli.interrupt): a Ctrl-C that Python can only report as
"Exception ignored" (raised in a weakref callback or a destructor) prints nothing, since the
guard has recorded the interrupt and ends the command itself; other such errors still show."""

from __future__ import annotations

import gc
import sys
import weakref

from brachium.cli.interrupt import interrupt_guard


class _Thing:
    pass


def _unraisable(error: BaseException) -> None:
    """Make Python report ``error`` as unraisable: raised in a weakref callback."""
    thing = _Thing()

    def callback(_):
        raise error

    ref = weakref.ref(thing, callback)
    del thing
    gc.collect()
    assert ref() is None


def test_an_unraisable_ctrl_c_is_quiet_and_other_errors_are_not(monkeypatch):
    seen = []
    monkeypatch.setattr(sys, "unraisablehook", lambda u: seen.append(type(u.exc_value)))
    with interrupt_guard():
        _unraisable(KeyboardInterrupt())
        _unraisable(ValueError("shown"))
    assert seen == [ValueError]
    _unraisable(KeyboardInterrupt())             # outside the guard: the usual report
    assert seen == [ValueError, KeyboardInterrupt]
