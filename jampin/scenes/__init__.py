"""Bundled scenes: the paper's examples and real robots."""

from .block_in_palm import block_in_palm
from .block_in_palm_geometry import block_in_palm_geometry
from .panda_push import panda_push
from .scene import PlanPoint, PlanScene, urdf_path

__all__ = [
    "PlanPoint",
    "PlanScene",
    "block_in_palm",
    "block_in_palm_geometry",
    "panda_push",
    "urdf_path",
]
