"""Two stacked boxes pushed along a fence by two pushers: a multi-body scene in 3D.

Two workpieces and two manipulators. A lower box slides on
the floor and along a fence (the plane y = 0.15), pushed at its left face by a
prismatic pusher; an upper box rests on the lower box and slides on it and
along the same fence, pushed by a second pusher twice as fast, so it slides
forward over the lower box. Twelve sliding contacts:

* ``lower_floor_{left,front,back}``: three bottom corners of the lower box on the floor;
* ``lower_fence_{left,right}``: two corners of its back face on the fence;
* ``upper_on_lower_{left,front,back}``: three bottom corners of the upper box
  on the lower box's top face (a contact between the two workpieces);
* ``upper_fence_{left,right}``: two corners of the upper box's back face on the fence;
* ``lower_pusher``, ``upper_pusher``: the pusher tips on the boxes' left
  faces; the pushers are slanted towards the fence, so their tips slide
  along the faces in +y.

The two free-flyers (12 passive coordinates) are determined by the twelve
sliding constraints; both pushers are position-controlled. The plan's
parameter s [m] is how far the upper box has slid over the lower one from its
start (0.05 m from the lower box's left edge); the lower box has moved s too.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from jampin.analysis.analyzer import JamAnalyzer
from jampin.contacts.contact import VertexFaceContact
from jampin.plan.plan_point import PlanPoint, PlanScene
from jampin.robots.bundled_urdf import urdf_path

LOWER_SIZE = (0.4, 0.3, 0.2)  # [m]
UPPER_SIZE = (0.2, 0.3, 0.15)  # [m]
FENCE_Y = 0.15  # [m]
LOWER_START = 0.3  # [m], x of the lower box's left face at s = 0
UPPER_OFFSET = 0.05  # [m], the upper box's left face over the lower one's at s = 0
LOWER_SPEED = 0.1  # [m/s] of the lower box; the upper box moves at twice this
PUSHER_JOINTS = ("pusher_lower_joint", "pusher_upper_joint")


def stacked_boxes_model() -> pin.Model:
    """The Pinocchio model of ``urdf/stacked_boxes.urdf`` (gravity −9.81 z)."""
    return pin.buildModelFromUrdf(str(urdf_path("stacked_boxes.urdf")))


def stacked_boxes_contacts(
    mu_floor: float = 0.3, mu_fence: float = 0.2, mu_boxes: float = 0.4, mu_pushers: float = 0.3
) -> list[VertexFaceContact]:
    """The twelve sliding contacts, in the order of the module docstring."""
    lx, ly, lz = LOWER_SIZE
    ux, uy, uz = UPPER_SIZE
    floor = dict(face_body="universe", face_normal=(0, 0, 1), face_point=(0, 0, 0), mode="sliding")
    fence = dict(face_body="universe", face_normal=(0, -1, 0), face_point=(0, FENCE_Y, 0), mode="sliding")
    top = dict(face_body="lower", face_normal=(0, 0, 1), face_point=(0, 0, lz), mode="sliding")
    left = dict(face_normal=(-1, 0, 0), face_point=(0, 0, 0), mode="sliding", mu=mu_pushers)
    return [
        VertexFaceContact("lower_floor_left", "lower", (0, 0, 0), mu=mu_floor, **floor),
        VertexFaceContact("lower_floor_front", "lower", (lx, -ly / 2, 0), mu=mu_floor, **floor),
        VertexFaceContact("lower_floor_back", "lower", (lx, ly / 2, 0), mu=mu_floor, **floor),
        VertexFaceContact("lower_fence_left", "lower", (0, ly / 2, lz / 2), mu=mu_fence, **fence),
        VertexFaceContact("lower_fence_right", "lower", (lx, ly / 2, lz / 2), mu=mu_fence, **fence),
        VertexFaceContact("upper_on_lower_left", "upper", (0, 0, 0), mu=mu_boxes, **top),
        VertexFaceContact("upper_on_lower_front", "upper", (ux, -uy / 2, 0), mu=mu_boxes, **top),
        VertexFaceContact("upper_on_lower_back", "upper", (ux, uy / 2, 0), mu=mu_boxes, **top),
        VertexFaceContact("upper_fence_left", "upper", (0, uy / 2, uz / 2), mu=mu_fence, **fence),
        VertexFaceContact("upper_fence_right", "upper", (ux, uy / 2, uz / 2), mu=mu_fence, **fence),
        VertexFaceContact("lower_pusher", "pusher_lower", (0, 0, 0), face_body="lower", **left),
        VertexFaceContact("upper_pusher", "pusher_upper", (0, 0, 0), face_body="upper", **left),
    ]


def stacked_boxes_configuration(model: pin.Model, s: float, axes: dict[str, np.ndarray] | None = None) -> np.ndarray:
    """Configuration at plan parameter ``s`` [m]: boxes upright on the fence, pushers touching."""
    lower_x = LOWER_START + s
    upper_x = lower_x + UPPER_OFFSET + s
    q = pin.neutral(model)
    placements = {"lower_joint": (lower_x, 0.0), "upper_joint": (upper_x, LOWER_SIZE[2])}
    for name, (x, z) in placements.items():
        joint = model.joints[model.getJointId(name)]
        q[joint.idx_q : joint.idx_q + 7] = [x, 0.0, z, 0.0, 0.0, 0.0, 1.0]
    axes = axes or pusher_axes(model)
    for name, x in zip(PUSHER_JOINTS, (lower_x, upper_x)):
        q[model.joints[model.getJointId(name)].idx_q] = x / axes[name][0]
    return q


def stacked_boxes_plan(model: pin.Model, s: float, axes: dict[str, np.ndarray] | None = None) -> PlanPoint:
    """Plan point at ``s``: the lower box moves at LOWER_SPEED, the upper one twice as fast."""
    axes = axes or pusher_axes(model)
    v_plan = {}
    for name, speed in zip(PUSHER_JOINTS, (LOWER_SPEED, 2 * LOWER_SPEED)):
        v_plan[name] = speed / axes[name][0]
    return PlanPoint(stacked_boxes_configuration(model, s, axes), v_plan)


def pusher_axes(model: pin.Model) -> dict[str, np.ndarray]:
    """World direction of each pusher's motion, by joint name, shape (3,) each."""
    return {name: _pusher_axis(model, model.getJointId(name)) for name in PUSHER_JOINTS}


def _pusher_axis(model: pin.Model, joint_id: int) -> np.ndarray:
    """World direction of a root prismatic joint's motion, shape (3,)."""
    data = model.createData()
    q = pin.neutral(model)
    pin.computeJointJacobians(model, data, q)
    jacobian = pin.getJointJacobian(model, data, joint_id, pin.ReferenceFrame.WORLD)
    return jacobian[:3, model.joints[joint_id].idx_v]


def stacked_boxes(
    mu_floor: float = 0.3, mu_fence: float = 0.2, mu_boxes: float = 0.4, mu_pushers: float = 0.3
) -> PlanScene:
    """The stacked-boxes scene; ``scene.analyze(s)`` analyses the plan at ``s`` ∈ [0, 0.1] m.

    Args:
        mu_floor: friction between the lower box and the floor.
        mu_fence: friction of both boxes on the fence.
        mu_boxes: friction between the two boxes.
        mu_pushers: friction at both pusher tips.
    """
    model = stacked_boxes_model()
    contacts = stacked_boxes_contacts(mu_floor, mu_fence, mu_boxes, mu_pushers)
    roles = {name: "position" for name in PUSHER_JOINTS}
    analyzer = JamAnalyzer(model, contacts, roles)
    axes = pusher_axes(model)
    return PlanScene(
        "stacked_boxes",
        analyzer,
        "s [m]",
        lambda s: stacked_boxes_plan(model, s, axes),
        (0.0, 0.1),
        "two pushers slide two stacked boxes along a fence; the upper box slides over the lower one",
        geometry=stacked_boxes_geometry,
    )


def stacked_boxes_geometry(scene: PlanScene) -> pin.GeometryModel:
    """The collision geometry of :func:`stacked_boxes`'s URDF, for its pictures: the boxes, floor,
    fence and pusher rods."""
    from jampin.robots.models import name_collisions

    urdf = urdf_path("stacked_boxes.urdf")
    geometry = pin.buildGeomFromUrdf(scene.analyzer.model, str(urdf), pin.GeometryType.COLLISION)
    name_collisions(geometry, urdf)  # floor, fence, lower_box, upper_box, pusher_*_rod
    return geometry
