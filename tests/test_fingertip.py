"""The fingertip-on-ball contact source (jampin.scenes.fingertip)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from jampin import ContactError
from jampin.exceptions import UnknownNameError
from jampin.scenes.fingertip import FingertipOnBall


def two_bodies() -> pin.Model:
    """A ball on a free-flyer and a fingertip on a prismatic joint along x."""
    model = pin.Model()
    ball = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "ball_joint")
    model.appendBodyToJoint(ball, pin.Inertia.FromSphere(0.1, 0.03), pin.SE3.Identity())
    model.addBodyFrame("ball", ball, pin.SE3.Identity(), 0)
    tip = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "tip_joint")
    model.appendBodyToJoint(tip, pin.Inertia.Zero(), pin.SE3.Identity())
    model.addBodyFrame("tip", tip, pin.SE3.Identity(), 0)
    return model


def located(contact, model, q):
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    return contact.bind(model).locate(data)


def test_point_and_normal_on_the_line_of_centres():
    model = two_bodies()
    contact = FingertipOnBall("tip", "tip", 0.01, "ball", 0.03, "rolling", 0.5)
    q = pin.neutral(model)
    q[:3] = [0.0, 0.0, 0.0]
    q[7] = 0.04  # tip centre at x = 0.04 = R + r
    points, normals = located(contact, model, q)
    np.testing.assert_allclose(points, [[0.03, 0.0, 0.0]], atol=1e-15)
    np.testing.assert_allclose(normals, [[1.0, 0.0, 0.0]], atol=1e-15)  # from the ball into the tip
    bound = contact.bind(model)
    assert bound.joint_a == (model.getJointId("ball_joint"),)
    assert bound.joint_b == (model.getJointId("tip_joint"),)


def test_offset_centres_follow_the_frames():
    model = two_bodies()
    contact = FingertipOnBall(
        "tip", "tip", 0.01, "ball", 0.03, "sliding", 0.5, tip_centre=(0.0, 0.02, 0.0), ball_centre=(0.0, 0.02, 0.0)
    )
    q = pin.neutral(model)
    q[7] = 0.04
    points, normals = located(contact, model, q)
    np.testing.assert_allclose(points, [[0.03, 0.02, 0.0]], atol=1e-15)


def test_refuses_spheres_that_do_not_touch():
    model = two_bodies()
    contact = FingertipOnBall("tip", "tip", 0.01, "ball", 0.03, "rolling", 0.5)
    q = pin.neutral(model)
    q[7] = 0.05
    with pytest.raises(ContactError, match="0.01 m from the ball's surface"):
        located(contact, model, q)


def test_checks_names_and_radii():
    model = two_bodies()
    with pytest.raises(UnknownNameError, match="tip_joint"):
        FingertipOnBall("tip", "finger", 0.01, "ball", 0.03, "rolling", 0.5).bind(model)
    with pytest.raises(ContactError, match="tip_radius"):
        FingertipOnBall("tip", "tip", -0.01, "ball", 0.03, "rolling", 0.5).bind(model)
