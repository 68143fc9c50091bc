"""Dexterous manipulation in 3D: an Allegro hand turns a ball with its fingertips.

The paper's "simple dexterous manipulation task" on a real hand: the Allegro
right hand of example-robot-data (16 revolute joints, fingertip spheres of
radius 12 mm), mounted palm up (gravity along −x of the palm frame), holds a
free ball (a free-flyer, 100 g) with four fingertips, turns it about the
hand's long axis (z, along the fingers) at ``SPIN`` rad/s while drawing it
towards the palm (−x) at 1 cm/s (``LIFT``; drawing it away at the same speed
needs more friction than μ = 0.8 gives: :func:`grasp_intensities` finds no
grasp inside the cones):

* the thumb (``link_15.0_tip``) and the index (``link_3.0_tip``) **roll** on
  the ball: their fingertips move with the ball's surface;
* the middle (``link_7.0_tip``) and ring (``link_11.0_tip``) fingertips
  **slide**: they only follow the ball's surface along the normal, and the
  ball slips under them.

Counting (the paper's §3): the ball's 6 coordinates plus two effort-controlled
joints balance 3 + 3 + 1 + 1 = 8 constraint rows. Which two joints to make
compliant is chosen by :func:`jampin.advice.compliance.search_roles` over all
C(16, 2) = 120 partitions (``COMPLIANT`` holds the best one; a test re-runs
the search), with the efforts that hold the grasp forces of
:func:`grasp_intensities` at the start. Those efforts stay fixed along the
plan, as a compliant controller would hold them.

The start configuration ``Q_HAND`` was found by a random search over the
hand's joint ranges for four fingertips on a common sphere whose centre lies
well inside their tetrahedron (the ball's radius then follows: 34.2 mm). The
plan is integrated from the velocity model (the ball's motion follows from the
rolling contacts), and after each step every finger is corrected along its
normal so that every fingertip touches the ball exactly.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import coal
import numpy as np
import pinocchio as pin

from jampin import solvers
from jampin.advice.holding import holding_efforts
from jampin.analysis.analyzer import JamAnalyzer
from jampin.analysis.stacked_analysis import configuration_view
from jampin.contacts.kinematics import contact_kinematics, point_jacobian
from jampin.exceptions import InputError
from jampin.plan.plan_point import PlanPoint, PlanScene
from jampin.scenes.fingertip import FingertipOnBall
from jampin.scenes.robot_data import example_robot_urdf, load_example_robot
from jampin.solvers import LinearProgram

HAND_URDF = "allegro_hand_description/urdf/allegro_right_hand.urdf"
TIP_RADIUS = 0.012  # [m], the collision spheres of the URDF's *_tip links
BALL_MASS = 0.1  # [kg]
SPIN = 0.5  # [rad/s] about the palm's z axis
LIFT = -0.01  # [m/s] of the ball's centre along x (negative: towards the palm)
STEP = 0.05  # [s] integration step of the plan
GRAVITY = (-9.81, 0.0, 0.0)  # [m/s²] in the palm frame: palm up
FINGERS = {  # contact name -> (tip frame, finger joints, mode)
    "thumb": ("link_15.0_tip", ("joint_12.0", "joint_13.0", "joint_14.0", "joint_15.0"), "rolling"),
    "index": ("link_3.0_tip", ("joint_0.0", "joint_1.0", "joint_2.0", "joint_3.0"), "rolling"),
    "middle": ("link_7.0_tip", ("joint_4.0", "joint_5.0", "joint_6.0", "joint_7.0"), "sliding"),
    "ring": ("link_11.0_tip", ("joint_8.0", "joint_9.0", "joint_10.0", "joint_11.0"), "sliding"),
}
Q_HAND = {  # [rad]
    "joint_0.0": -0.055, "joint_1.0": 0.357, "joint_2.0": 0.948, "joint_3.0": 0.680,
    "joint_12.0": 1.283, "joint_13.0": 0.575, "joint_14.0": 0.960, "joint_15.0": 0.862,
    "joint_4.0": 0.115, "joint_5.0": 0.428, "joint_6.0": 0.393, "joint_7.0": 0.919,
    "joint_8.0": 0.193, "joint_9.0": 1.119, "joint_10.0": 0.672, "joint_11.0": 0.603,
}
COMPLIANT = ("joint_1.0", "joint_12.0")  # best partition found by search_roles (see tests)
MAX_GRASP_FORCE = 5.0  # [N], bound on each normal intensity in grasp_intensities


def allegro_ball_model(ball_radius: float | None = None) -> tuple[pin.Model, float]:
    """The Allegro hand with a free ball at the start grasp; returns ``(model, ball_radius)``.

    The ball's joint ``ball_joint`` is a free-flyer whose frame ``ball`` is
    the ball's centre; the hand's palm is the universe.
    """
    model = load_example_robot(HAND_URDF)
    model.gravity = pin.Motion(np.array(GRAVITY), np.zeros(3))
    centre, radius = _start_ball(model)
    joint = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "ball_joint")
    inertia = pin.Inertia.FromSphere(BALL_MASS, radius)
    model.appendBodyToJoint(joint, inertia, pin.SE3.Identity())
    frame = model.addJointFrame(joint, 0)
    model.addBodyFrame("ball", joint, pin.SE3.Identity(), frame)
    return model, radius


def _start_ball(model: pin.Model) -> tuple[np.ndarray, float]:
    """Centre and radius of the ball touching all four fingertips at ``Q_HAND``."""
    centres = _tip_centres(model, _hand_configuration(model, Q_HAND))
    lhs = 2.0 * (centres[1:] - centres[0])
    rhs = (centres[1:] ** 2).sum(axis=1) - (centres[0] ** 2).sum()
    centre = np.linalg.solve(lhs, rhs)
    return centre, float(np.linalg.norm(centres[0] - centre)) - TIP_RADIUS


def _hand_configuration(model: pin.Model, values: Mapping[str, float]) -> np.ndarray:
    q = pin.neutral(model)
    for name, value in values.items():
        q[model.joints[model.getJointId(name)].idx_q] = value
    return q


def _tip_centres(model: pin.Model, q: np.ndarray) -> np.ndarray:
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return np.array([data.oMf[model.getFrameId(tip)].translation for tip, _, _ in FINGERS.values()])


def allegro_ball_contacts(ball_radius: float, mu: float = 0.8) -> list[FingertipOnBall]:
    """Thumb and index rolling, middle and ring sliding, all with friction ``mu``."""
    return [
        FingertipOnBall(name, tip, TIP_RADIUS, "ball", ball_radius, mode, mu)
        for name, (tip, _, mode) in FINGERS.items()
    ]


def start_configuration(model: pin.Model) -> np.ndarray:
    """``Q_HAND`` with the ball touching all four fingertips, shape (nq,)."""
    centre, _ = _start_ball(model)
    q = _hand_configuration(model, Q_HAND)
    ball = model.joints[model.getJointId("ball_joint")]
    q[ball.idx_q : ball.idx_q + 7] = np.r_[centre, 0.0, 0.0, 0.0, 1.0]
    return q


def planned_velocity(model: pin.Model, contacts_bound, q: np.ndarray) -> np.ndarray:
    """The whole system's velocity at ``q``, shape (nv,): the ball spins and lifts.

    Rolling fingertips move with the ball's surface at their contact points
    (3 equations, least-norm over the finger's 4 joints); sliding fingertips
    follow its normal velocity only. The ball's free-flyer velocity is
    body-local, as Pinocchio's. Joint speeds below 1e-12 of the largest are
    set to 0 (rounding would otherwise make a held joint "moving", hence
    jammed, with a sign chosen by rounding).
    """
    data = model.createData()
    kinematics = contact_kinematics(model, data, q, contacts_bound)
    ball_joint = model.getJointId("ball_joint")
    placement = data.oMi[ball_joint]
    omega = np.array([0.0, 0.0, SPIN])
    lift = np.array([LIFT, 0.0, 0.0])
    v = np.zeros(model.nv)
    for (name, (tip, joints, mode)), point, normal in zip(FINGERS.items(), kinematics.points, kinematics.normals):
        surface = lift + np.cross(omega, point - placement.translation)
        target = surface if mode == "rolling" else normal * (normal @ surface)
        tip_joint = model.frames[model.getFrameId(tip)].parentJoint
        columns = [model.joints[model.getJointId(j)].idx_v for j in joints]
        jacobian = point_jacobian(model, data, tip_joint, point)[:, columns]
        v[columns] = np.linalg.lstsq(jacobian, target, rcond=None)[0]
    v[np.abs(v) < 1e-12 * np.abs(v).max()] = 0.0
    ball = model.joints[ball_joint]
    v[ball.idx_v : ball.idx_v + 6] = np.r_[placement.rotation.T @ lift, placement.rotation.T @ omega]
    return v


def grasp_intensities(analyzer: JamAnalyzer, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Contact intensities that hold the ball with the most friction slack.

    Maximizes ``t`` subject to the ball's equilibrium ``Φ_ball c = g_ball``,
    sliding intensities ``≥ t``, rolling ones ``μ c_n − |c_t1| − |c_t2| ≥ t``
    (a pyramid inside the cone) and ``c_n ≤ MAX_GRASP_FORCE`` (an LP of
    :mod:`jampin.solvers`; its point is re-checked against the constraints).

    Returns:
        c [N] in ``analyzer.intensity_labels`` order.

    Raises:
        InputError: the LP has no solution with ``t > 0``.
    """
    model = analyzer.model
    result = analyzer.analyze(q, {n: _joint_velocity(model, n, v) for n in analyzer.partition.joints_with_role("position")})
    view = configuration_view(analyzer.setup, q, result.sliding_directions)  # the analysis's own Φ and g(q)
    m = analyzer.layout.rows
    wrench, gravity = view.wrenches[0, :, :m], view.gravity[0]
    ball = model.joints[model.getJointId("ball_joint")]
    rows = slice(ball.idx_v, ball.idx_v + 6)
    # variables: c (m), u (m, |c| bounds for tangential entries), t
    cost = np.zeros(2 * m + 1)
    cost[-1] = -1.0
    inequalities, bounds_rhs = [], []
    labels = analyzer.intensity_labels
    for k, label in enumerate(labels):
        if label.endswith((":t1", ":t2")):
            for sign in (1.0, -1.0):  # ±c_k ≤ u_k
                row = np.zeros(2 * m + 1)
                row[k], row[m + k] = sign, -1.0
                inequalities.append(row)
                bounds_rhs.append(0.0)
    for name, mode, mu in zip(analyzer.contact_names, analyzer.modes, analyzer.mu):
        k = labels.index(f"{name}:n")
        row = np.zeros(2 * m + 1)
        row[-1] = 1.0
        row[k] = -(mu if mode.value == "rolling" else 1.0)
        if mode.value == "rolling":
            row[m + k + 1] = row[m + k + 2] = 1.0
        inequalities.append(row)  # t − μ c_n + u_t1 + u_t2 ≤ 0  (sliding: t − c_n ≤ 0)
        bounds_rhs.append(0.0)
    equality = np.hstack([wrench[rows], np.zeros((6, m + 1))])
    normal = np.array([label.endswith(":n") for label in labels])
    lower = np.r_[np.where(normal, 0.0, -MAX_GRASP_FORCE), np.zeros(m), -np.inf]
    upper = np.r_[np.full(m, MAX_GRASP_FORCE), np.full(m + 1, np.inf)]
    problem = LinearProgram.build(
        cost, np.array(inequalities), np.array(bounds_rhs), equality, gravity[rows], lower, upper
    )
    solution = solvers.solve(problem)
    if not solution.found or problem.violation(solution.x) > 1e-7 or solution.x[-1] <= 0.0:
        raise InputError(
            "grasp",
            f"no grasp force holds the ball inside the friction cones (solver: {solution.status.value})",
        )
    return solution.x[:m]


def _joint_velocity(model: pin.Model, name: str, v: np.ndarray) -> float:
    return float(v[model.joints[model.getJointId(name)].idx_v])


def _correct_sliding_fingers(model: pin.Model, contacts: list[FingertipOnBall], q: np.ndarray) -> np.ndarray:
    """Move every finger along its normal (least-norm, Newton) until its tip touches the ball."""
    data = model.createData()
    ball_joint = model.getJointId("ball_joint")
    radius = contacts[0].ball_radius + TIP_RADIUS
    for _ in range(4):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        centre = data.oMi[ball_joint].translation
        step = np.zeros(model.nv)
        for tip, joints, _ in FINGERS.values():
            frame = model.frames[model.getFrameId(tip)]
            offset = data.oMf[model.getFrameId(tip)].translation - centre
            gap = np.linalg.norm(offset) - radius
            columns = [model.joints[model.getJointId(j)].idx_v for j in joints]
            jacobian = point_jacobian(model, data, frame.parentJoint, centre + offset)[:, columns]
            gradient = (offset / np.linalg.norm(offset)) @ jacobian
            step[columns] = -gradient * gap / (gradient @ gradient)
        q = pin.integrate(model, q, step)
    return q


def allegro_ball(mu: float = 0.8, compliant: tuple[str, str] = COMPLIANT) -> PlanScene:
    """The Allegro-turns-a-ball scene; ``scene.analyze(t)`` analyses the plan at time t ∈ [0, 1] s.

    Args:
        mu: friction coefficient of all four fingertips.
        compliant: the two hand joints that are effort-controlled.
    """
    model, radius = allegro_ball_model()
    contacts = allegro_ball_contacts(radius, mu)
    roles = {name: "position" for name in Q_HAND}
    roles.update({name: "effort" for name in compliant})
    analyzer = JamAnalyzer(model, contacts, roles)
    q0 = start_configuration(model)
    v0 = planned_velocity(model, analyzer.bound_contacts, q0)
    c0 = grasp_intensities(analyzer, q0, v0)
    efforts = holding_efforts(model, contacts, q0, v0, c0)
    tau = {name: efforts[name] for name in compliant}
    nodes = _integrate(model, analyzer, contacts, q0, 1.0)

    def plan(t: float) -> PlanPoint:
        if not 0.0 <= t <= 1.0 + 1e-12:
            raise InputError("t", f"{t!r} is outside the plan [0, 1] s")
        k = min(int(math.floor(t / STEP + 1e-9)), len(nodes) - 1)
        q = nodes[k]
        if t - k * STEP > 1e-12:
            q = _advance(model, analyzer, contacts, q, t - k * STEP)
        v = planned_velocity(model, analyzer.bound_contacts, q)
        v_plan = {n: _joint_velocity(model, n, v) for n in analyzer.partition.joints_with_role("position")}
        return PlanPoint(q, v_plan, tau)

    return PlanScene(
        "allegro_ball",
        analyzer,
        "t [s]",
        plan,
        (0.0, 1.0),
        "an Allegro hand turns a ball: thumb and index roll, middle and ring slide",
        geometry=allegro_scene_geometry,
    )


def _advance(model, analyzer, contacts, q: np.ndarray, dt: float) -> np.ndarray:
    v = planned_velocity(model, analyzer.bound_contacts, q)
    return _correct_sliding_fingers(model, contacts, pin.integrate(model, q, v * dt))


def _integrate(model, analyzer, contacts, q0: np.ndarray, duration: float) -> list[np.ndarray]:
    nodes = [q0]
    for _ in range(int(round(duration / STEP))):
        nodes.append(_advance(model, analyzer, contacts, nodes[-1], STEP))
    return nodes


def allegro_scene_geometry(scene: PlanScene) -> pin.GeometryModel:
    """The collision geometry of :func:`allegro_ball`'s model, for its pictures."""
    return allegro_geometry(scene.analyzer.model)


def allegro_geometry(model: pin.Model) -> pin.GeometryModel:
    """The Allegro hand's URDF collision geometry plus the ball (sphere on ``ball_joint``)."""
    from jampin.robots.models import example_robot_data_share

    urdf = str(example_robot_urdf(HAND_URDF))
    geometry = pin.buildGeomFromUrdf(
        model, urdf, pin.GeometryType.COLLISION, None, [str(example_robot_data_share())]
    )
    radius = allegro_ball_model()[1]
    ball = pin.GeometryObject(
        "ball", model.getJointId("ball_joint"), pin.SE3.Identity(), coal.Sphere(radius)
    )
    geometry.addGeometryObject(ball)
    return geometry
