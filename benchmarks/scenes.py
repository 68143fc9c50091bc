"""Registry of named benchmark scenes.

Adding a bundled :class:`jampin.plan.plan_point.PlanScene` is one line::

    register("peg_in_hole", "jampin.scenes.peg_in_hole:peg_in_hole")

The target is imported only when the benchmark runs, so a scene that another
branch has not merged yet shows up as ``pending`` with the reason, instead of
breaking the run. A scene builder is called with no arguments (its defaults)
and must return a ``PlanScene``; the benchmark analyses it at ``points``
parameter values spread over ``scene.default_range``.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from jampin import JamAnalyzer
from jampin.plan.plan_point import PlanPoint, PlanScene
from jampin.scenes.block_in_palm import block_in_palm_contacts, slider_finger_model


@dataclass(frozen=True)
class Entry:
    """A registered scene: ``target`` is ``"module:function"`` or a callable."""

    name: str
    target: str | Callable[[], PlanScene]
    note: str = ""


REGISTRY: dict[str, Entry] = {}


def register(name: str, target: str | Callable[[], PlanScene], note: str = "") -> None:
    """Register a scene builder under ``name`` (see the module docstring)."""
    REGISTRY[name] = Entry(name, target, note)


def load(name: str) -> PlanScene:
    """Build the scene ``name``; raises ImportError/AttributeError if it is not available."""
    target = REGISTRY[name].target
    if isinstance(target, str):
        module, function = target.split(":")
        target = getattr(importlib.import_module(module), function)
    return target()


def slider_finger() -> PlanScene:
    """Block-in-palm whose finger pivot rides a position-controlled slider along x.

    Two jammed coordinates (slider and finger), so the jamming matrix has two
    rows and the decision needs the margin LP wherever no row decides alone.
    The plan pushes with the slider backing off at 0.3 m/s while the finger
    turns clockwise at 1 rad/s; ``s`` is the block's x.
    """
    alpha, beta = 1.0, 2.0
    model = slider_finger_model(alpha, beta)
    roles = {"slider": "position", "finger_joint": "position"}
    analyzer = JamAnalyzer(model, block_in_palm_contacts(0.5, alpha, beta), roles, plane="xy")

    def plan(x: float) -> PlanPoint:
        pivot = -0.3 * math.sin(3.0 * x)
        q = np.array([pivot, math.atan2(alpha, x - pivot), x, 0.0, 1.0, 0.0])
        return PlanPoint(q, {"slider": -0.3 + 0.6 * math.cos(5.0 * x), "finger_joint": -1.0})

    return PlanScene("slider_finger", analyzer, "x [m]", plan, (0.05, 1.4), slider_finger.__doc__.splitlines()[0])


def _block_in_palm() -> PlanScene:
    from jampin.scenes import block_in_palm

    return block_in_palm()


register("block_in_palm", _block_in_palm, "paper §4.1, explicit vertex-face contacts")
register("slider_finger", slider_finger, "two jammed joints: exercises the margin LP")
register("block_in_palm_geometry", "jampin.scenes.block_in_palm_geometry:block_in_palm_geometry", "coal contacts")
register("peg_in_hole", "jampin.scenes.peg_in_hole:peg_in_hole", "planar peg")
register("panda_push", "jampin.scenes.panda_push:panda_push", "3D Panda scene, geometry contacts")
register("stacked_boxes", "jampin.scenes.stacked_boxes:stacked_boxes", "3D multi-body")
register("panda_peg_in_hole", "jampin.scenes.panda_peg_in_hole:panda_peg_in_hole", "3D Panda peg")
register("allegro_ball", "jampin.scenes.allegro_ball:allegro_ball", "3D hand holding a ball")

# The MuJoCo comparison is written in benchmarks/mujoco_block_in_palm.py
# (function ``simulate(settings)``) by another branch; run.py times it when that file exists.
MUJOCO = "mujoco_block_in_palm:simulate"
