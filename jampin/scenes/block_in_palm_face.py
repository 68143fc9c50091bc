"""The paper's block in palm in 3D, with the palm contact as one sliding face.

The block (β × α × ``depth``) slides in x and y and turns freely (a spherical
joint on two slides: rails hold it at z = 0, as symmetry does in a simulation of
a free block). Its bottom face slides on the palm (the plane y = 0) as one
:class:`jampin.FaceContact` (4 corners: 3 rows); the finger, a plane through
the hinge axis z at the origin, touches the block's top-left edge as a sliding
edge (2 rows). 5 rows = the block's 5 coordinates; the finger hinge is
position-controlled and turns clockwise.

The 3D analysis gives the planar model's verdicts and finger torques (tested):
jamming impossible for 0 < x < 3/4. (A side wall along z instead of the rails
would add a free-sign transverse column, a vertical force at the wall, which
changes the palm's friction and makes the 3D test say "possible" even for a
frictionless wall: the paper's 3D relaxation leaves c_y unbounded.)
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from jampin.analysis.analyzer import JamAnalyzer
from jampin.contacts.face_contact import FaceContact
from jampin.plan.plan_point import PlanPoint, PlanScene
from jampin.scenes.block_in_palm import FINGER_SPEED


def block_in_palm_face(
    mu: float = 0.5,
    alpha: float = 1.0,
    beta: float = 2.0,
    depth: float = 1.0,
    mass: float = 1.0,
    gravity: float = 1.0,
) -> PlanScene:
    """The 3D block in palm; ``scene.analyze(x)`` at the block's bottom-left corner x [m].

    Args:
        mu: friction at the palm and the finger (the wall has none).
        alpha, beta, depth: block height, width and depth [m].
        mass: block mass [kg].
        gravity: gravitational acceleration along −y [m/s²].
    """
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0.0, -gravity, 0.0]), np.zeros(3))
    finger = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "finger_joint")
    model.appendBodyToJoint(finger, pin.Inertia.Zero(), pin.SE3.Identity())
    model.addBodyFrame("finger", finger, pin.SE3.Identity(), 0)
    # The block slides in x and y and turns freely; rails keep it at z = 0 (as symmetry does).
    slide_x = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "block_x")
    model.appendBodyToJoint(slide_x, pin.Inertia.Zero(), pin.SE3.Identity())
    slide_y = model.addJoint(slide_x, pin.JointModelPY(), pin.SE3.Identity(), "block_y")
    model.appendBodyToJoint(slide_y, pin.Inertia.Zero(), pin.SE3.Identity())
    block = model.addJoint(slide_y, pin.JointModelSpherical(), pin.SE3.Identity(), "block_turn")
    centre = pin.SE3(np.eye(3), np.array([beta / 2, alpha / 2, 0.0]))
    model.appendBodyToJoint(block, pin.Inertia.FromBox(mass, beta, alpha, depth).se3Action(centre), pin.SE3.Identity())
    model.addBodyFrame("block", block, pin.SE3.Identity(), 0)
    half = depth / 2
    palm = [(0.0, 0.0, -half), (beta, 0.0, -half), (beta, 0.0, half), (0.0, 0.0, half)]
    contacts = [
        FaceContact("palm", "block", palm, "universe", (0.0, 1.0, 0.0), (0.0, 0.0, 0.0), mu=mu),
        FaceContact(
            "finger", "block", [(0.0, alpha, -half), (0.0, alpha, half)], "finger", (0.0, -1.0, 0.0),
            (0.0, 0.0, 0.0), mu=mu,
        ),
    ]
    roles = {"finger_joint": "position", "block_x": "passive", "block_y": "passive", "block_turn": "passive"}
    analyzer = JamAnalyzer(model, contacts, roles=roles)

    def plan(x: float) -> PlanPoint:
        q = np.array([math.atan2(alpha, x), x, 0.0, 0.0, 0.0, 0.0, 1.0])
        return PlanPoint(q, {"finger_joint": FINGER_SPEED})

    return PlanScene(
        "block_in_palm_face",
        analyzer,
        "x [m]",
        plan,
        (0.05, 1.5),
        "paper §4.1 in 3D: the block's bottom face slides on the palm as one face contact",
    )
