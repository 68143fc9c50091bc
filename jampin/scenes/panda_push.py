"""The Panda drags a grasped box across a table: a 3D scene with contacts found by coal.

The Panda of example-robot-data holds a box between the rubber tips of its two
fingers (collision boxes ``panda_leftfinger_3`` and ``panda_rightfinger_3``) and
moves its hand in a straight horizontal line, fingers pointing down, while one
bottom corner of the box slides on the table (a half-space z ≤ 0). The box is
tilted in the grasp, so each fingertip touches a side face of the box with one
corner and the box touches the table with one corner: three point contacts,
all found by coal at every configuration.

Modes and roles (first-order stable, docs/theory.md §3):

* both fingertips roll (the grasp holds), the table corner slides;
  7 constraint rows = 6 box coordinates + 1 effort-controlled coordinate;
* the right finger (``panda_finger_joint2``) is force-controlled and squeezes
  with ``grip`` [N]; the seven arm joints and the left finger are
  position-controlled (the left finger held still);
* the jammed joints are those that move: with the arm in its vertical plane,
  joints 2, 4 and 6; the others get rates at the level of the inverse
  kinematics' rounding (below 1e-6 of the largest), which carry no sign;
* two rolling point contacts leave the box free to spin about the line
  through them; the table contact fixes that spin, so the corner must be off
  that line (it trails behind it). Dragged the other way (speed < 0), the
  corner's friction would turn the box out of the table: not first-order stable.

The plan is parametrized by the hand's displacement s [m] along world x; the
configuration comes from inverse kinematics of the hand, and the finger
openings from the grasp geometry, so all three contacts touch exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from jampin.analysis.analyzer import JamAnalyzer
from jampin.exceptions import InputError
from jampin.geometry.geometry_contacts import ContactPair, GeometryContacts
from jampin.plan.plan_point import PlanPoint, PlanScene
from jampin.robots.models import Obstacle, Primitive, Robot, Workpiece, compose_scene, load_robot

ARM_JOINTS = tuple(f"panda_joint{k}" for k in range(1, 8))
LEFT_FINGER, RIGHT_FINGER = "panda_finger_joint1", "panda_finger_joint2"
LEFT_TIP, RIGHT_TIP = "panda_leftfinger_3", "panda_rightfinger_3"
HAND = "panda_hand"
#: Default touch tolerance [m] of the Panda scenes: their configurations touch to ~1e-12 m.
TOUCH_TOLERANCE = 1e-7


@dataclass(frozen=True)
class Grasp:
    """How the box sits in the hand.

    Attributes:
        size: box side lengths [m], (lx, ly, lz); ly is across the fingers.
        mass: box mass [kg].
        rpy: box orientation in the hand frame, roll-pitch-yaw [rad].
        offset: box centre in the hand frame [m] (hand z points along the fingers).
    """

    size: tuple[float, float, float] = (0.05, 0.05, 0.06)
    mass: float = 0.2
    rpy: tuple[float, float, float] = (0.12, -0.35, 0.08)
    offset: tuple[float, float, float] = (-0.012, 0.0, 0.112)


def panda_push(
    mu_table: float = 0.3,
    mu_fingers: float = 1.0,
    grip: float = 10.0,
    speed: float = 0.05,
    start: tuple[float, float] = (0.45, 0.0),
    grasp: Grasp = Grasp(),
    touch_tolerance: float = TOUCH_TOLERANCE,
) -> PlanScene:
    """The Panda dragging a grasped box on a table; ``scene.analyze(s)`` at hand displacement s [m].

    Args:
        mu_table: friction coefficient box–table.
        mu_fingers: friction coefficient box–fingertips (rubber).
        grip: squeezing force of the force-controlled right finger [N] (> 0).
        speed: planned hand speed along world +x [m/s] (its sign is the direction).
        start: hand position (x, y) in the world at s = 0 [m].
        grasp: the box and its pose in the hand.
        touch_tolerance: how far apart or into each other [m] the contact pairs'
            objects may be and still touch (:class:`GeometryContacts`). The
            default 1e-7 m holds the plan's own configurations (inverse
            kinematics to 1e-13) to a tight check; configurations from a
            planner's IK (pink with its default QP tolerances: ~6e-7 m off) need
            1e-6 m, coal's GJK tolerance.
    """
    if not grip > 0.0:
        raise InputError("grip", f"must be > 0 [N], got {grip!r}")
    if speed == 0.0:
        raise InputError("speed", "must be nonzero: a held plan cannot jam")
    scene = panda_push_world(grasp)
    model = scene.model
    relative = pin.SE3(pin.rpy.rpyToMatrix(*grasp.rpy), np.array(grasp.offset))
    fingers = finger_openings(scene, relative)
    height = hand_height(grasp, relative)
    contacts = GeometryContacts(
        scene.geometry,
        [
            ContactPair("left_tip", LEFT_TIP, "box", mu_fingers, "rolling"),
            ContactPair("right_tip", RIGHT_TIP, "box", mu_fingers, "rolling"),
            ContactPair("table", "table", "box", mu_table, "sliding"),
        ],
        touch_tolerance=touch_tolerance,
        tolerance_origin="panda_push(touch_tolerance=...)",
    )
    roles = {name: "position" for name in (*ARM_JOINTS, LEFT_FINGER)} | {RIGHT_FINGER: "effort"}
    analyzer = JamAnalyzer(model, [contacts], roles=roles)
    guess = scene.neutral()
    guess[[joint_q(model, LEFT_FINGER), joint_q(model, RIGHT_FINGER)]] = fingers
    orientation = pin.rpy.rpyToMatrix(np.pi, 0.0, 0.0)
    seed = hand_ik(model, guess, pin.SE3(orientation, np.array([start[0], start[1], height])))

    def plan(s: float) -> PlanPoint:
        target = pin.SE3(orientation, np.array([start[0] + s, start[1], height]))
        q = hand_ik(model, seed, target)
        place_box(model, q, relative)
        rates = arm_velocities(model, q, speed)
        largest = max(abs(rate) for rate in rates.values())
        moving = [name for name, rate in rates.items() if abs(rate) > 1e-6 * largest]
        return PlanPoint(q, rates | {LEFT_FINGER: 0.0}, {RIGHT_FINGER: -grip}, moving)

    return PlanScene(
        "panda_push",
        analyzer,
        "s [m]",
        plan,
        (-0.1, 0.1),
        "the Panda drags a box grasped between its fingertips; one corner slides on the table",
        geometry=panda_push_geometry,
    )


def panda_push_geometry(scene: PlanScene) -> pin.GeometryModel:
    """The collision geometry of :func:`panda_push` (default ``Grasp``), for its pictures: the Panda
    (its fingers are boxes; its links are meshes, not drawn), the box and the table half-space."""
    return panda_push_world().geometry


def panda_push_world(grasp: Grasp = Grasp()) -> Robot:
    """The scene's model and full collision geometry: the Panda, the box (``box_joint``), the table.

    The table is the half-space z ≤ 0 of the world; the Panda's base stands on it.
    """
    panda = load_robot("panda")
    box = Workpiece("box", Primitive("box", grasp.size, grasp.mass))
    table = Obstacle("table", coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0))
    return compose_scene([panda], [box], [table], name="panda_push")


def joint_q(model: pin.Model, name: str) -> int:
    """Index in q of a one-coordinate joint."""
    return model.joints[model.getJointId(name)].idx_q


def box_vertices(grasp: Grasp, relative: pin.SE3) -> np.ndarray:
    """Box corners in the hand frame [m], shape (8, 3)."""
    half = 0.5 * np.array(grasp.size)
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], dtype=float)
    return (signs * half) @ relative.rotation.T + relative.translation


def hand_height(grasp: Grasp, relative: pin.SE3) -> float:
    """Hand height above the table [m] that puts the box's lowest corner on it.

    The hand frame is ``Rx(π)`` in the world: its z points down.
    """
    world = box_vertices(grasp, relative) @ pin.rpy.rpyToMatrix(np.pi, 0.0, 0.0).T
    return -float(np.min(world[:, 2]))


def finger_openings(scene: Robot, relative: pin.SE3) -> np.ndarray:
    """Openings [m] of (left, right) finger at which each tip's innermost corner touches the box.

    Each tip touches the box side face it is closest to; the opening is where the
    first corner of the tip reaches that face when the finger closes (the tip
    moves along the finger's axis, linearly in the opening).
    """
    half = scene_box_half(scene)
    closed, opened = tip_corners_in_hand(scene, 0.0), tip_corners_in_hand(scene, 0.01)
    openings = []
    for tip in (LEFT_TIP, RIGHT_TIP):
        corners, axis = closed[tip], (opened[tip] - closed[tip])[0] / 0.01
        normal, offset = facing_face(relative, axis, half)
        openings.append(float(np.max((offset - corners @ normal) / (axis @ normal))))
    return np.array(openings)


def tip_corners_in_hand(scene: Robot, opening: float) -> dict[str, np.ndarray]:
    """Corners of both fingertip boxes in the hand frame [m], shape (8, 3) each, at ``opening``."""
    model, geometry = scene.model, scene.geometry
    q = pin.neutral(model)
    q[[joint_q(model, LEFT_FINGER), joint_q(model, RIGHT_FINGER)]] = opening
    data, geometry_data = model.createData(), pin.GeometryData(geometry)
    pin.framesForwardKinematics(model, data, q)
    pin.updateGeometryPlacements(model, data, geometry, geometry_data)
    hand = data.oMf[model.getFrameId(HAND)]
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], dtype=float)
    corners = {}
    for tip in (LEFT_TIP, RIGHT_TIP):
        index = geometry.getGeometryId(tip)
        local = signs * np.array(geometry.geometryObjects[index].geometry.halfSide)
        placement = hand.actInv(geometry_data.oMg[index])
        corners[tip] = local @ placement.rotation.T + placement.translation
    return corners


def scene_box_half(scene: Robot) -> np.ndarray:
    """Half side lengths of the box workpiece [m]."""
    box = scene.geometry.geometryObjects[scene.geometry.getGeometryId("box")]
    return np.array(box.geometry.halfSide)


def facing_face(relative: pin.SE3, direction: np.ndarray, half: np.ndarray) -> tuple[np.ndarray, float]:
    """The box face most facing ``direction`` (hand frame): outward normal and offset ``n·x``."""
    local = relative.rotation.T @ direction
    axis = int(np.argmax(np.abs(local)))
    sign = float(np.sign(local[axis]))
    normal = relative.rotation[:, axis] * sign
    return normal, float(normal @ relative.translation + half[axis])


def hand_ik(model: pin.Model, guess: np.ndarray, target: pin.SE3, tolerance: float = 1e-13) -> np.ndarray:
    """Arm configuration putting the hand frame at ``target`` (fingers kept as in ``guess``).

    Damped Gauss–Newton on the hand's SE(3) error over the arm joints, steps
    limited to 0.2 rad and configurations kept inside the joint limits, so the
    solution stays on the branch of ``guess``.

    Raises:
        InputError: no convergence (target out of reach).
    """
    data = model.createData()
    frame = model.getFrameId(HAND)
    arm = [model.joints[model.getJointId(n)].idx_v for n in ARM_JOINTS]
    q = guess.copy()
    for _ in range(500):
        pin.framesForwardKinematics(model, data, q)
        error = pin.log6(data.oMf[frame].actInv(target)).vector
        if np.linalg.norm(error) < tolerance:
            return q
        jacobian = pin.computeFrameJacobian(model, data, q, frame, pin.ReferenceFrame.LOCAL)[:, arm]
        step = np.zeros(model.nv)
        step[arm] = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + 1e-10 * np.eye(6), error)
        largest = float(np.max(np.abs(step)))
        if largest > 0.2:
            step *= 0.2 / largest
        q = pin.integrate(model, q, step)
        q[arm] = np.clip(q[arm], model.lowerPositionLimit[arm], model.upperPositionLimit[arm])
    raise InputError("target", f"inverse kinematics did not reach the hand pose {target}")


def place_box(model: pin.Model, q: np.ndarray, relative: pin.SE3) -> None:
    """Write into ``q`` the box pose ``hand · relative`` (the grasp holds the box)."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    world = data.oMf[model.getFrameId(HAND)] * relative
    joint = model.joints[model.getJointId("box_joint")]
    q[joint.idx_q : joint.idx_q + 7] = pin.SE3ToXYZQUAT(world)


def arm_velocities(
    model: pin.Model, q: np.ndarray, speed: float, direction: tuple[float, float, float] = (1.0, 0.0, 0.0)
) -> dict[str, float]:
    """Arm joint velocities [rad/s] that move the hand at ``speed`` [m/s] along ``direction``, no rotation.

    ``direction``: a unit vector, world (default x). Least-norm solution of
    ``J_hand q̇ = (speed · direction, 0, 0, 0)`` in world-aligned axes.
    """
    data = model.createData()
    frame = model.getFrameId(HAND)
    arm = [model.joints[model.getJointId(n)].idx_v for n in ARM_JOINTS]
    jacobian = pin.computeFrameJacobian(
        model, data, q, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    )[:, arm]
    twist = np.concatenate([speed * np.asarray(direction, dtype=float), np.zeros(3)])
    rates = np.linalg.lstsq(jacobian, twist, rcond=None)[0]
    return {name: float(rate) for name, rate in zip(ARM_JOINTS, rates)}
