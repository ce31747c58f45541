"""Files in, data out."""

from ..validation.motion import motion_coordinates  # noqa: E402  (re-exported)
from .c3d import C3DData, read_c3d
from .osim import OsimWarning, read_osim
from .storage import read_storage, write_storage
from .trc import read_trc, write_trc

__all__ = ["C3DData", "OsimWarning", "motion_coordinates", "read_c3d", "read_osim", "read_storage",
           "read_trc", "write_storage", "write_trc"]
