"""The URDFs bundled with jampin (the repository's ``urdf/`` folder, installed as ``jampin.urdf``)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def urdf_folder() -> Path:
    """The folder of the bundled URDFs.

    Installed, it is the package data ``jampin.urdf``; run from a source checkout
    without installing (``python -m jampin`` in the repository), ``jampin.urdf``
    does not exist and the repository's top-level ``urdf/`` folder is the same files.
    """
    try:
        return Path(str(resources.files("jampin.urdf")))
    except ModuleNotFoundError:
        return Path(__file__).resolve().parents[2] / "urdf"


def urdf_path(name: str) -> Path:
    """Path of a URDF bundled with jampin (the repository's ``urdf/`` folder)."""
    path = urdf_folder() / name
    if not path.is_file():
        available = sorted(p.name for p in path.parent.glob("*.urdf"))
        raise FileNotFoundError(f"no bundled URDF {name!r}; bundled: {available}")
    return path
