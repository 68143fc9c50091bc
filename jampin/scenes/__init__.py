"""Bundled scenes: the paper's examples and real robots."""

from .block_in_palm import block_in_palm
from .scene import PlanBatch, PlanPoint, PlanScene, urdf_path

__all__ = ["PlanBatch", "PlanPoint", "PlanScene", "block_in_palm", "urdf_path"]
