"""The Panda pushes a box lying flat on a table along a fence: one sliding face contact, in 3D.

The box (0.1 × 0.1 × 0.06 m, 0.3 kg) lies flat on the table (the half-space
z ≤ 0): coal finds its bottom face as a patch of 4 corners, which
``ContactPair(..., points="face")`` makes one sliding :class:`jampin.FaceContact`
(3 rows: normal translation and two tilt rates). The box's back face slides
along a fence (the plane y = ``FENCE_Y``; two sliding points, which fix its
sideways motion and its turning), and the Panda's left fingertip (the leading
corner of ``panda_leftfinger_3``) pushes its left face while sliding up
it towards the fence: the hand moves along (1, ``slant``, 0), fingers pointing
down (tipped forward and turned a little, so that only that corner of the hand
touches the box), fingers held.

Rows 3 (face) + 2 (fence) + 1 (fingertip) = 6 box coordinates; all nine Panda
joints are position-controlled. The plan is parametrized by the hand's
displacement s [m] along its path; the box is placed against the fingertip and
the fence at every s, so every contact touches exactly.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from jampin.analysis.analyzer import JamAnalyzer
from jampin.contacts.contact import VertexFaceContact
from jampin.exceptions import InputError
from jampin.geometry.geometry_contacts import ContactPair, GeometryContacts
from jampin.plan.plan_point import PlanPoint, PlanScene
from jampin.scenes.panda_push import (
    ARM_JOINTS,
    HAND,
    LEFT_FINGER,
    LEFT_TIP,
    RIGHT_FINGER,
    Grasp,
    arm_velocities,
    hand_ik,
    joint_q,
    panda_push_world,
    TOUCH_TOLERANCE,
    tip_corners_in_hand,
)

BOX = Grasp(size=(0.1, 0.1, 0.06), mass=0.3)
FENCE_Y = 0.08  # [m] the fence plane y = FENCE_Y; the box's back face slides on it
PUSH_HEIGHT = 0.02  # [m] height of the fingertip corner above the table
OPENING = 0.01  # [m] both fingers held at this opening
# Hand orientation: fingers down, tipped 0.15 rad forward and turned 0.1 rad about z, so that
# one corner of the left fingertip leads and no other part of the hand reaches the box.
DOWN = pin.rpy.rpyToMatrix(0.0, 0.0, 0.1) @ pin.rpy.rpyToMatrix(0.0, -0.15, 0.0) @ pin.rpy.rpyToMatrix(np.pi, 0.0, 0.0)


def panda_face_push(
    mu_table: float = 0.3,
    mu_fence: float = 0.2,
    mu_finger: float = 0.5,
    speed: float = 0.05,
    slant: float = 0.3,
    start: float = 0.45,
    touch_tolerance: float = TOUCH_TOLERANCE,
) -> PlanScene:
    """The Panda pushing a flat box along a fence; ``scene.analyze(s)`` at hand displacement s [m].

    Args:
        mu_table, mu_fence, mu_finger: friction coefficients box–table,
            box–fence and box–fingertip.
        speed: planned hand speed along its path [m/s] (> 0: pushing).
        slant: the path's y rate per unit x (> 0: the fingertip slides towards
            the fence, pressing the box onto it).
        start: x of the fingertip corner at s = 0 [m].
        touch_tolerance: how far off its face [m] each contact may be and still
            touch (the fingertip, the fence points and the table face); default
            1e-7 m, 1e-6 m (coal's GJK tolerance) for a planner's configurations.
    """
    if not speed > 0.0:
        raise InputError("speed", f"must be > 0 [m/s] (the finger pushes), got {speed!r}")
    world = panda_push_world(BOX)
    model = world.model
    tip_in_hand = fingertip_in_hand(world)
    half = 0.5 * np.array(BOX.size)
    contacts = face_push_contacts(world, mu_table, mu_fence, mu_finger, touch_tolerance)
    analyzer = JamAnalyzer(model, contacts, roles={name: "position" for name in (*ARM_JOINTS, LEFT_FINGER, RIGHT_FINGER)})
    direction = np.array([1.0, slant, 0.0]) / np.hypot(1.0, slant)
    tip_start = np.array([start, FENCE_Y - half[1], PUSH_HEIGHT])
    guess = world.neutral()
    guess[[joint_q(model, LEFT_FINGER), joint_q(model, RIGHT_FINGER)]] = OPENING
    seed = hand_ik(model, guess, hand_target(tip_start, tip_in_hand))

    def plan(s: float) -> PlanPoint:
        tip = tip_start + s * direction
        q = hand_ik(model, seed, hand_target(tip, tip_in_hand))
        box = model.joints[model.getJointId("box_joint")]
        centre = np.array([tip[0] + half[0], FENCE_Y - half[1], half[2]])
        q[box.idx_q : box.idx_q + 7] = np.concatenate([centre, [0.0, 0.0, 0.0, 1.0]])
        rates = arm_velocities(model, q, speed, tuple(direction))
        largest = max(abs(rate) for rate in rates.values())
        moving = [name for name, rate in rates.items() if abs(rate) > 1e-6 * largest]
        return PlanPoint(q, rates | {LEFT_FINGER: 0.0, RIGHT_FINGER: 0.0}, None, moving)

    return PlanScene(
        "panda_face_push",
        analyzer,
        "s [m]",
        plan,
        (-0.04, 0.02),
        "the Panda's fingertip pushes a box lying flat on the table along a fence (one sliding face)",
    )


def face_push_contacts(
    world, mu_table: float, mu_fence: float, mu_finger: float, touch_tolerance: float = TOUCH_TOLERANCE
) -> list:
    """The fingertip, the two fence points and the table face (from coal), in the scene file's order;
    each touching within ``touch_tolerance`` [m]."""
    half = 0.5 * np.array(BOX.size)
    tip = fingertip_in_finger(world, fingertip_in_hand(world))
    return [
        VertexFaceContact(
            "fingertip", "panda_leftfinger", tip, "box", (-1.0, 0.0, 0.0), "sliding", mu_finger,
            face_point=(-half[0], 0.0, 0.0), touch_tolerance=touch_tolerance,
        ),
    ] + [
        VertexFaceContact(
            f"fence_{side}", "box", (x, half[1], 0.01 - half[2]), "universe", (0.0, -1.0, 0.0),
            "sliding", mu_fence, face_point=(0.0, FENCE_Y, 0.0), touch_tolerance=touch_tolerance,
        )
        for side, x in (("back", -half[0]), ("front", half[0]))
    ] + [
        GeometryContacts(
            world.geometry,
            [ContactPair("table", "table", "box", mu_table, "sliding", points="face")],
            touch_tolerance=touch_tolerance,
            tolerance_origin="panda_face_push(touch_tolerance=...)",
        )
    ]


def fingertip_in_hand(world) -> np.ndarray:
    """The left fingertip's corner that leads in world +x, in the hand frame [m] at the held opening."""
    corners = tip_corners_in_hand(world, OPENING)[LEFT_TIP]
    return corners[np.argmax((corners @ DOWN.T)[:, 0])]


def fingertip_in_finger(world, tip_in_hand: np.ndarray) -> np.ndarray:
    """That corner in the frame ``panda_leftfinger`` [m] (it moves with the finger joint)."""
    model = world.model
    data = model.createData()
    q = world.neutral()
    q[[joint_q(model, LEFT_FINGER), joint_q(model, RIGHT_FINGER)]] = OPENING
    pin.framesForwardKinematics(model, data, q)
    hand, finger = data.oMf[model.getFrameId(HAND)], data.oMf[model.getFrameId("panda_leftfinger")]
    return finger.actInv(hand.act(tip_in_hand))


def hand_target(tip: np.ndarray, tip_in_hand: np.ndarray) -> pin.SE3:
    """The hand pose, oriented ``DOWN``, that puts the fingertip corner at world ``tip``."""
    return pin.SE3(DOWN, tip - DOWN @ tip_in_hand)
