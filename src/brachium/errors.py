"""Exceptions that name the element, file or frame at fault and say what to do."""


class ModelError(ValueError):
    """A model description is inconsistent (bad parameter, unknown body, ...)."""


class OsimError(ValueError):
    """An ``.osim`` file cannot be read; the message names the file, line and element."""


class InputError(ValueError):
    """Numerical input (postures, activations) is malformed; the message names the frame."""
