"""Files in, data out."""

from .osim import OsimWarning, read_osim

__all__ = ["OsimWarning", "read_osim"]
