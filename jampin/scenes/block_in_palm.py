"""The paper's block-in-palm example (§4.1, Figure 2) as a bundled scene.

A stick finger on a revolute joint at the origin rotates clockwise under
position control and pushes a β × α block to the right along the palm (the
line y = 0). Three sliding contacts, in the paper's order: the block's
bottom-left and bottom-right corners on the palm, and the block's top-left
corner on the finger. The plan is parametrized by x, the position of the
block's bottom-left corner; the paper finds jamming impossible for
0 < x < 3/4 (with μ = 0.5, α = 1, β = 2), where Φ_I becomes singular.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from jampin.analysis.analyzer import JamAnalyzer
from jampin.contacts.contact import VertexFaceContact
from jampin.plan.plan_point import PlanBatch, PlanPoint, PlanScene
from jampin.robots.bundled_urdf import urdf_path

FINGER_SPEED = -1.0  # [rad/s], clockwise
DEPTH = 0.2  # [m], thickness along z of the collision geometry


def block_in_palm_model(alpha: float, beta: float, mass: float, gravity: float) -> pin.Model:
    """The block-in-palm Pinocchio model from ``urdf/block_in_palm.urdf``.

    The block's inertia is set for a uniform ``beta × alpha × DEPTH`` box of
    ``mass`` [kg] and gravity to ``gravity`` [m/s²] along −y.
    """
    model = pin.buildModelFromUrdf(str(urdf_path("block_in_palm.urdf")))
    block = model.getJointId("block_planar")
    lever = np.array([beta / 2, alpha / 2, 0.0])
    model.inertias[block] = pin.Inertia.FromBox(mass, beta, alpha, DEPTH).se3Action(
        pin.SE3(np.eye(3), lever)
    )
    model.gravity = pin.Motion(np.array([0.0, -gravity, 0.0]), np.zeros(3))
    return model


def block_in_palm_contacts(mu: float, alpha: float, beta: float) -> list[VertexFaceContact]:
    """The three sliding contacts in the paper's order."""
    palm = dict(face_body="universe", face_normal=(0.0, 1.0, 0.0), face_point=(0.0, 0.0, 0.0))
    return [
        VertexFaceContact("left_palm", "block", (0.0, 0.0, 0.0), mode="sliding", mu=mu, **palm),
        VertexFaceContact("right_palm", "block", (beta, 0.0, 0.0), mode="sliding", mu=mu, **palm),
        VertexFaceContact(
            "finger", "block", (0.0, alpha, 0.0), face_body="finger",
            face_normal=(0.0, -1.0, 0.0), face_point=(0.0, 0.0, 0.0), mode="sliding", mu=mu,
        ),
    ]


def block_in_palm(
    mu: float = 0.5,
    alpha: float = 1.0,
    beta: float = 2.0,
    mass: float = 1.0,
    gravity: float = 1.0,
) -> PlanScene:
    """The block-in-palm scene; ``scene.analyze(x)`` analyses the block at x [m].

    Args:
        mu: friction coefficient at all three contacts.
        alpha: block height [m] (the finger touches the block's top-left corner).
        beta: block width [m].
        mass: block mass [kg].
        gravity: gravitational acceleration along −y [m/s²].
    """
    model = block_in_palm_model(alpha, beta, mass, gravity)
    analyzer = JamAnalyzer(
        model, block_in_palm_contacts(mu, alpha, beta), roles={"finger_joint": "position"}, plane="xy"
    )

    def plan(x: float) -> PlanPoint:
        q = np.array([x, 0.0, 1.0, 0.0, math.atan2(alpha, x)])
        return PlanPoint(q, {"finger_joint": FINGER_SPEED})

    def plan_batch(xs: np.ndarray) -> PlanBatch:
        xs = np.asarray(xs, dtype=float)
        q = np.zeros((len(xs), 5))
        q[:, 0], q[:, 2], q[:, 4] = xs, 1.0, np.arctan2(alpha, xs)
        return PlanBatch(q, {"finger_joint": np.full(len(xs), FINGER_SPEED)})

    return PlanScene(
        "block_in_palm",
        analyzer,
        "x [m]",
        plan,
        (0.05, 1.5),
        "paper §4.1: a stick finger pushes a block along the palm; jams at x = 3/4",
        lambda x: block_in_palm_outlines(x, alpha, beta),
        plan_batch=plan_batch,
    )


def block_in_palm_outlines(x: float, alpha: float, beta: float) -> list[tuple[str, np.ndarray]]:
    """Palm, block and finger at block position x, as polygons in world x, y [m]."""
    theta = math.atan2(alpha, x)
    length = 1.3 * math.hypot(x, alpha)
    rotation = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    stick = np.array([[0.0, 0.0], [length, 0.0], [length, 0.06], [0.0, 0.06]]) @ rotation.T
    right = x + beta + 0.5
    return [
        ("palm", np.array([[-0.5, -0.15], [right, -0.15], [right, 0.0], [-0.5, 0.0]])),
        ("block", np.array([[x, 0.0], [x + beta, 0.0], [x + beta, alpha], [x, alpha]])),
        ("finger", stick),
    ]


def slider_finger_model(alpha: float = 1.0, beta: float = 2.0) -> pin.Model:
    """Block-in-palm whose finger pivot rides a slider along x (prismatic joint ``slider``).

    With both ``slider`` and ``finger_joint`` position-controlled the jamming
    matrix has two rows, so the decision needs the margin LP where no row decides
    alone. Configuration: ``[slider x, finger angle, block x, block y, cos, sin]``.
    The block's inertia and gravity are those of :func:`block_in_palm_model`
    with unit mass and gravity.
    """
    reference = block_in_palm_model(alpha, beta, 1.0, 1.0)
    model = pin.Model()
    model.gravity = reference.gravity
    slider = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "slider")
    model.appendBodyToJoint(slider, pin.Inertia.Zero(), pin.SE3.Identity())
    finger = model.addJoint(slider, pin.JointModelRZ(), pin.SE3.Identity(), "finger_joint")
    model.appendBodyToJoint(finger, pin.Inertia.Zero(), pin.SE3.Identity())
    model.addBodyFrame("finger", finger, pin.SE3.Identity(), 0)
    block = model.addJoint(0, pin.JointModelPlanar(), pin.SE3.Identity(), "block_planar")
    inertia = reference.inertias[reference.getJointId("block_planar")]
    model.appendBodyToJoint(block, inertia, pin.SE3.Identity())
    model.addBodyFrame("block", block, pin.SE3.Identity(), 0)
    return model
