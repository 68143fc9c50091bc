"""Bundled scenes: the paper's examples and real robots."""

from ..bundled_urdf import urdf_path
from ..plan_point import PlanBatch, PlanPoint, PlanScene
from .allegro_ball import allegro_ball
from .block_in_palm import block_in_palm
from .block_in_palm_face import block_in_palm_face
from .block_in_palm_geometry import block_in_palm_geometry
from .panda_face_push import panda_face_push
from .panda_peg_in_hole import panda_peg_in_hole
from .panda_push import panda_push
from .peg_in_hole import PegGeometry, peg_in_hole
from .stacked_boxes import stacked_boxes

__all__ = [
    "PegGeometry",
    "PlanBatch",
    "PlanPoint",
    "PlanScene",
    "allegro_ball",
    "block_in_palm",
    "block_in_palm_face",
    "block_in_palm_geometry",
    "panda_face_push",
    "panda_peg_in_hole",
    "panda_push",
    "peg_in_hole",
    "stacked_boxes",
    "urdf_path",
]
