"""Robot-only trajectories: a workpiece joint filled from the frame it rides on (jampin.Attachment).

The Panda push (jampin.scenes.panda_push): the scene's own plan gives full configurations, box
included (its ``place_box``); the same plan as a planner gives it, arm joints by name, the box
attached to the hand with the scene's grasp and the fingers from ``q0``, must give the same
configurations, velocities, verdicts and margins. Planar attachments and refused inputs on the
paper's block-in-palm model.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import jampin
from jampin import Attachment, InputError, check_trajectory
from jampin.exceptions import UnknownNameError
from jampin.scenes import block_in_palm, panda_push
from jampin.scenes.panda_push import ARM_JOINTS, HAND, RIGHT_FINGER, Grasp
from jampin.trajectory.attachments import with_attachments
from jampin.trajectory.path import sample_velocities

SPEED = 0.05  # [m/s], the hand along world +x
GRIP = 10.0  # [N]


@pytest.fixture(scope="module")
def push():
    """The scene, the times (T,), its full configurations (T, nq) and the grasp as an SE3."""
    scene = panda_push(start=(0.28, 0.0), grip=GRIP, speed=SPEED)
    s = np.linspace(
        0.0, 0.06, 13
    )  # [m]: the hand from x = 0.28 m to 0.34 m, across the change at 0.3124 m
    q = np.array([scene.plan(float(value)).q for value in s])
    grasp = Grasp()
    relative = pin.SE3(pin.rpy.rpyToMatrix(*grasp.rpy), np.array(grasp.offset))
    return scene, s / SPEED, q, relative


def arm_by_name(model: pin.Model, q: np.ndarray) -> dict[str, np.ndarray]:
    return {name: q[:, model.joints[model.getJointId(name)].idx_q] for name in ARM_JOINTS}


def test_robot_only_trajectory_equals_full_configurations(push):
    scene, t, q, relative = push
    model = scene.analyzer.model
    full = check_trajectory(scene.analyzer, q, times=t, tau={RIGHT_FINGER: -GRIP})
    robot_only = check_trajectory(
        scene.analyzer,
        arm_by_name(model, q),
        times=t,
        tau={RIGHT_FINGER: -GRIP},
        attachments=[jampin.Attachment("box_joint", HAND, relative)],
        q0=q[0],  # the fingers (constant along the plan)
    )
    assert {jampin.Verdict(i.verdict) for i in full.intervals} >= {
        jampin.Verdict.POSSIBLE,
        jampin.Verdict.IMPOSSIBLE,
    }  # the change is inside
    assert robot_only.verdicts == full.verdicts
    np.testing.assert_allclose(robot_only.configurations, full.configurations, rtol=0, atol=1e-15)
    np.testing.assert_allclose(robot_only.velocities, full.velocities, rtol=0, atol=1e-13)
    np.testing.assert_allclose(
        robot_only.margins, full.margins, rtol=1e-12, atol=1e-14, equal_nan=True
    )


def test_the_attached_joint_moves_with_the_frame(push):
    # Its pose is hand · placement at every sample, and its velocity (from the differences of the
    # filled configurations) is the hand's twist carried to the box: placement⁻¹ · J_hand v.
    scene, t, q, relative = push
    model = scene.analyzer.model
    filled = with_attachments(
        model, arm_by_name(model, q), [Attachment("box_joint", HAND, relative)], q[0]
    )
    data = model.createData()
    box = model.joints[model.getJointId("box_joint")]
    v = sample_velocities(model, t, filled)
    for row, velocity in zip(filled, v):
        pin.framesForwardKinematics(model, data, row)
        world = data.oMf[model.getFrameId(HAND)] * relative
        assert data.oMi[model.getJointId("box_joint")].isApprox(world, 1e-14)
        jacobian = pin.computeFrameJacobian(model, data, row, model.getFrameId(HAND), pin.LOCAL)
        expected = relative.actInv(pin.Motion(jacobian @ velocity)).vector
        np.testing.assert_allclose(velocity[box.idx_v : box.idx_v + 6], expected, atol=2e-4 * SPEED)


def test_a_callable_may_return_the_robot_joints_by_name(push):
    scene, t, q, relative = push
    model = scene.analyzer.model
    attachments = [Attachment("box_joint", HAND, relative)]
    samples = with_attachments(model, arm_by_name(model, q), attachments, q[0])
    path = with_attachments(
        model,
        lambda time: {
            n: c[int(np.argmin(abs(t - time)))] for n, c in arm_by_name(model, q).items()
        },
        attachments,
        q[0],
    )
    np.testing.assert_array_equal(np.array([path(float(time)) for time in t]), samples)


def test_a_planar_joint_rides_in_its_plane():
    # The block of the block-in-palm model attached to the finger: it turns with the finger about z.
    model = block_in_palm().analyzer.model
    q = np.array([0.3, 0.0, 1.0, 0.0, np.arctan2(1.0, 0.3)])
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    placement = data.oMf[model.getFrameId("finger")].actInv(
        data.oMi[model.getJointId("block_planar")]
    )
    angles = q[4] + np.linspace(0.0, 0.3, 4)
    filled = with_attachments(
        model, {"finger_joint": angles}, [Attachment("block_planar", "finger", placement)], None
    )
    for row in filled:
        pin.framesForwardKinematics(model, data, row)
        world = data.oMf[model.getFrameId("finger")] * placement
        assert data.oMi[model.getJointId("block_planar")].isApprox(world, 1e-14)
    np.testing.assert_allclose(filled[0], q, atol=1e-15)
    tilted = placement * pin.SE3(pin.rpy.rpyToMatrix(0.1, 0.0, 0.0), np.zeros(3))
    with pytest.raises(
        InputError,
        match=r"at sample 0 frame 'finger' .* planar joint 'block_planar' .* off its plane",
    ):
        with_attachments(
            model, {"finger_joint": angles}, [Attachment("block_planar", "finger", tilted)], None
        )
    lifted = placement * pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.01]))
    with pytest.raises(InputError, match=r"0\.01 m off its plane"):
        with_attachments(
            model, {"finger_joint": angles}, [Attachment("block_planar", "finger", lifted)], None
        )


def test_bad_attachments_are_named():
    analyzer = block_in_palm().analyzer
    t = np.linspace(0.0, 1.0, 5)
    finger = {"finger_joint": np.arctan2(1.0, 0.3 + 0.7 * t)}
    one = pin.SE3.Identity()

    def check(trajectory=finger, attachments=None, q0=None):
        return check_trajectory(analyzer, trajectory, times=t, attachments=attachments, q0=q0)

    with pytest.raises(
        UnknownNameError,
        match=r"unknown joint 'box_joint' in attachments\[0\]; valid names are: block_planar",
    ):
        check(attachments=[Attachment("box_joint", "finger", one)])
    with pytest.raises(
        UnknownNameError, match=r"unknown frame 'hand' in attachments\[0\]; valid names are: block,"
    ):
        check(attachments=[Attachment("block_planar", "hand", one)])
    with pytest.raises(
        InputError, match=r"joint 'finger_joint' is a JointModelRZ; only a free-flyer or planar"
    ):
        check(attachments=[Attachment("finger_joint", "world", one)])
    with pytest.raises(InputError, match=r"frame 'block' is moved by joint 'block_planar' itself"):
        check(attachments=[Attachment("block_planar", "block", one)])
    with pytest.raises(
        InputError, match=r"attachments\[1\]: joint 'block_planar' is attached twice"
    ):
        check(attachments=[Attachment("block_planar", "finger", one)] * 2)
    with pytest.raises(InputError, match=r"also gives the attached joint 'block_planar'"):
        check(
            finger | {"block_planar": np.tile([0.3, 0.0, 1.0, 0.0], (5, 1))},
            [Attachment("block_planar", "finger", one)],
        )
    with pytest.raises(
        InputError, match=r"the trajectory gives joint 'block_planar' \(an array of shape \(T, nq\)"
    ):
        check(np.zeros((5, 5)) + [0, 0, 1, 0, 0], [Attachment("block_planar", "finger", one)])
    with pytest.raises(InputError, match=r"the path gives joint 'block_planar' at t = 0\.0 s"):
        check_trajectory(
            analyzer,
            lambda time: np.array([0.3, 0, 1, 0, 1.0]),
            t_range=(0.0, 1.0),
            attachments=[Attachment("block_planar", "finger", one)],
        )
    with pytest.raises(InputError, match=r"no samples for joints \['block_planar'\]"):
        check()
    with pytest.raises(
        InputError, match=r"no samples for joints \['finger_joint'\]; give them, attach them"
    ):
        check({}, [Attachment("block_planar", "finger", one)])
    with pytest.raises(InputError, match=r"q0: expected shape \(5,\), got \(4,\)"):
        check(q0=[0.3, 0.0, 1.0, 0.0])
    with pytest.raises(InputError, match=r"q0: is not normalized"):
        check(q0=[0.3, 0.0, 2.0, 0.0, 1.0])
    with pytest.raises(InputError, match=r"q0: fills the joints a by-name trajectory leaves out"):
        check(np.zeros((5, 5)) + [0, 0, 1, 0, 0], q0=[0.3, 0.0, 1.0, 0.0, 1.0])
    with pytest.raises(
        InputError,
        match=r"Attachment\('block_planar'\)\.placement: expected a pinocchio\.SE3, got ndarray",
    ):
        Attachment("block_planar", "finger", np.eye(4))
    with pytest.raises(InputError, match=r"Attachment\('box_joint'\)\.placement: has NaN or infinite"):
        Attachment("box_joint", HAND, pin.SE3(np.eye(3), np.array([np.nan, 0.0, 0.0])))
    with pytest.raises(
        InputError, match=r"attachments: expected a list of jampin\.Attachment, got Attachment"
    ):
        check(attachments=Attachment("block_planar", "finger", one))


def test_q0_fills_the_joints_left_out():
    # The block-in-palm push with the block held still at x = 0.3 by q0: the same as giving it.
    analyzer = block_in_palm().analyzer
    t = np.linspace(0.0, 0.2, 5)
    angles = np.arctan2(1.0, 0.3) - 0.1 * t
    block = np.array([0.3, 0.0, 1.0, 0.0])
    q = np.column_stack([np.tile(block, (5, 1)), angles])
    filled = with_attachments(
        analyzer.model, {"finger_joint": angles}, None, np.append(block, angles[0])
    )
    np.testing.assert_array_equal(filled, q)


def test_a_placement_is_copied():
    placement = pin.SE3.Identity()
    attachment = Attachment("box_joint", HAND, placement)
    placement.translation = np.ones(3)
    assert attachment.placement.isIdentity()
