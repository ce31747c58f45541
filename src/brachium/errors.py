"""Exceptions that name the element, file or frame at fault and say what to do.

Every error brachium raises on purpose is a :class:`BrachiumError`; the command line turns each
kind into a one-line message and its own exit code (``cli/errors.py``).
"""


class BrachiumError(Exception):
    """Base of the errors below (the command line's one error path catches it)."""


class ModelError(BrachiumError, ValueError):
    """A model description is inconsistent (bad parameter, unknown body, ...)."""


class OsimError(BrachiumError, ValueError):
    """An ``.osim`` file cannot be read; the message names the file, line and element."""


class InputError(BrachiumError, ValueError):
    """Input (postures, tables, options, paths) is malformed; the message names the culprit:
    the file and line, the column, the frame, the muscle or the option."""


class SolverError(BrachiumError, RuntimeError):
    """Valid input, but a numerical method failed (an equilibrium that does not converge, an
    integration that stops); the message says where."""


class BrachiumWarning(UserWarning):
    """Something the user should know about a result that is still right (e.g. a motion
    resampled onto uniform time before filtering); printed as one line by the command line."""
