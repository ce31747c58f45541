"""Files in, data out."""

from .osim import OsimWarning, read_osim
from .storage import motion_coordinates, read_storage, write_storage
from .trc import read_trc, write_trc

__all__ = ["OsimWarning", "motion_coordinates", "read_osim", "read_storage", "read_trc",
           "write_storage", "write_trc"]
