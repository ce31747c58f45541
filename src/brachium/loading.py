"""``load_model``: a path to an ``.osim`` file, or the name of a built-in model."""

from __future__ import annotations

from pathlib import Path

from .builtin import MODEL_FILES, builtin_model
from .errors import ModelError
from .io import read_osim
from .model import Model


def load_model(path_or_name: str | Path) -> Model:
    """Read an OpenSim 4 ``.osim`` file, or build a built-in model by name."""
    text = str(path_or_name)
    if text in MODEL_FILES:
        return builtin_model(text)
    path = Path(text)
    if path.is_dir():
        raise ModelError(f"model {path}: is a folder, not an .osim file")
    if path.suffix.lower() == ".osim" or path.exists():
        return read_osim(path)
    raise ModelError(f"'{text}' is neither an .osim file nor a built-in model "
                     f"(built-in: {sorted(MODEL_FILES)})")
