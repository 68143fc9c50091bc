"""Bundled scenes: the paper's examples and real robots."""

from jampin.plan.plan_point import PlanBatch, PlanPoint, PlanScene
from jampin.robots.bundled_urdf import urdf_path
from jampin.scenes.allegro_ball import allegro_ball
from jampin.scenes.block_in_palm import block_in_palm
from jampin.scenes.block_in_palm_face import block_in_palm_face
from jampin.scenes.block_in_palm_geometry import block_in_palm_geometry
from jampin.scenes.panda_face_push import panda_face_push
from jampin.scenes.panda_peg_in_hole import panda_peg_in_hole
from jampin.scenes.panda_push import panda_push
from jampin.scenes.peg_in_hole import PegGeometry, peg_in_hole
from jampin.scenes.stacked_boxes import stacked_boxes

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
