"""Bundled scenes: the paper's examples and real robots."""

from .block_in_palm import block_in_palm
from .block_in_palm_geometry import block_in_palm_geometry
from .panda_push import panda_push
from .peg_in_hole import PegGeometry, peg_in_hole
from .scene import PlanPoint, PlanScene, urdf_path

__all__ = [
    "PegGeometry",
    "PlanPoint",
    "PlanScene",
    "block_in_palm",
    "block_in_palm_geometry",
    "panda_push",
    "peg_in_hole",
    "urdf_path",
]
