"""Shared helpers for the tests: small real scenes built with Pinocchio."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from jampin import JamAnalyzer, VertexFaceContact
from jampin.scenes import block_in_palm


@pytest.fixture(scope="session")
def palm():
    """The paper's block-in-palm scene with its default parameters."""
    return block_in_palm()


def generalized_contact_force(model, data, q, contacts_world):
    """Σ Dᵀ f computed independently with ``pin.rnea`` and external forces.

    ``contacts_world`` lists (joint_a, joint_b, point, force on B) in world
    coordinates. Returns ``g − rnea(q, 0, 0, fext) = Σ Jᵀ f``.
    """
    pin.forwardKinematics(model, data, q)
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    for joint_a, joint_b, point, force in contacts_world:
        world = pin.Force(force, np.cross(point, force))
        for joint, sign in ((joint_b, 1.0), (joint_a, -1.0)):
            if joint != 0:
                fext[joint] += data.oMi[joint].actInv(world * sign)
    zero = np.zeros(model.nv)
    gravity = pin.computeGeneralizedGravity(model, data, q)
    return gravity - pin.rnea(model, data, q, zero, zero, fext)


def pushed_box(
    mu_floor: float = 0.3, mu_fence: float = 0.2, mu_pusher: float = 0.5, slant: float = 0.3
):
    """A 3D scene built in code: a pusher slides a free box along a fence on the floor.

    Box 0.4 × 0.3 × 0.2 m, 1 kg, on a free-flyer, its frame at the middle of its
    bottom-left edge. Three bottom corners slide on the floor z = 0, two corners
    of its back face slide along a fence (the plane y = 0.15, normal −y on the
    box), and the tip of a pusher on a prismatic joint along (1, slant, 0)/‖·‖
    presses the box's left face at height 0.05 and slides up it towards the
    fence. Position-controlled pusher (1 coordinate), passive box (6) = 6
    sliding contacts. Gravity is −9.81 z.
    """
    model = pin.Model()
    box = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "box_joint")
    inertia = pin.Inertia.FromBox(1.0, 0.4, 0.3, 0.2).se3Action(
        pin.SE3(np.eye(3), np.array([0.2, 0.0, 0.1]))
    )
    model.appendBodyToJoint(box, inertia, pin.SE3.Identity())
    model.addBodyFrame("box", box, pin.SE3.Identity(), 0)
    axis = np.array([1.0, slant, 0.0]) / np.linalg.norm([1.0, slant, 0.0])
    pusher = model.addJoint(
        0,
        pin.JointModelPrismaticUnaligned(axis),
        pin.SE3(np.eye(3), np.array([0.0, -0.15, 0.0])),
        "pusher_joint",
    )
    model.appendBodyToJoint(pusher, pin.Inertia.Zero(), pin.SE3.Identity())
    model.addBodyFrame("pusher", pusher, pin.SE3.Identity(), 0)
    contacts = pushed_box_contacts(mu_floor, mu_fence, mu_pusher)
    analyzer = JamAnalyzer(model, contacts, roles={"pusher_joint": "position"})
    box_x = 0.5
    q = np.concatenate([[box_x, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0], [box_x / axis[0]]])
    return analyzer, q


def pushed_box_contacts(mu_floor: float = 0.3, mu_fence: float = 0.2, mu_pusher: float = 0.5):
    """The six sliding contacts of :func:`pushed_box`."""
    floor = dict(face_body="universe", face_normal=(0, 0, 1), face_point=(0, 0, 0))
    fence = dict(face_body="universe", face_normal=(0, -1, 0), face_point=(0, 0.15, 0))
    contacts = [
        VertexFaceContact("floor_left", "box", (0.0, 0.0, 0.0), mode="sliding", mu=mu_floor, **floor),
        VertexFaceContact("floor_front", "box", (0.4, -0.15, 0.0), mode="sliding", mu=mu_floor, **floor),
        VertexFaceContact("floor_back", "box", (0.4, 0.15, 0.0), mode="sliding", mu=mu_floor, **floor),
        VertexFaceContact("fence_left", "box", (0.0, 0.15, 0.1), mode="sliding", mu=mu_fence, **fence),
        VertexFaceContact("fence_right", "box", (0.4, 0.15, 0.1), mode="sliding", mu=mu_fence, **fence),
        VertexFaceContact(
            "pusher_tip", "pusher", (0.0, 0.0, 0.05), face_body="box",
            face_normal=(-1, 0, 0), face_point=(0, 0, 0), mode="sliding", mu=mu_pusher,
        ),
    ]
    return contacts
