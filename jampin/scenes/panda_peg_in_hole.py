"""3D peg-in-hole on a real arm: a Panda inserts a cylindrical peg into a round hole.

The Panda of example-robot-data holds a cylindrical peg (radius ``PEG_RADIUS``,
length ``PEG_LENGTH``, ``PEG_MASS``) rigidly in its hand, its axis along the
hand's fingers, and inserts it into a round hole (radius ``HOLE_RADIUS``) in a
fixed plate whose mouth is centred at ``HOLE_MOUTH``. The hole is a ring of
``SEGMENTS`` boxes (coal has no concave shapes): the ring's inner faces are the
sides of a regular polygon whose apothem is the hole radius, so the walls the
peg touches in its tilt plane are exactly at ±``HOLE_RADIUS``.

The peg's collision shape is by default a 32-sided prism (a coal ``Convex``
whose vertices lie on the cylinder, one vertex line in the tilt plane on each
side), so the contacts are polytope features that
:class:`jampin.geometry.geometry_contacts.GeometryContacts` computes exactly; ``peg="cylinder"``
uses coal's ``Cylinder``, whose contact normals come from coal's curved-shape
patch and are only good to ~1e-6 rad — enough to give the transverse (y)
columns of the jamming matrix spurious entries of that size (see docs).

Two-point contact (the paper's §4.2, Whitney's jamming-prone phase), both
sliding, found by coal on the collision geometry at every configuration:

* ``wall``: the peg's bottom rim on the hole's wall at +x (segment ``hole_0``);
* ``corner``: the hole's top edge at −x (segment ``hole_<SEGMENTS/2>``) on the
  peg's side.

The arm works in its vertical xz plane (joints 1, 3, 5 at 0 and joint 7 at
π/4), so the tilt plane of the peg is the world xz plane: joints 2, 4 and 6
(axes along y) move the peg in that plane; joints 1, 3, 5, 7 and the fingers
are position-controlled and held still. Two contact rows need two effort-
controlled joints: by default joints 4 and 6 (:func:`jampin.advice.compliance.search_roles`
finds that only pairs of the pitch joints 2, 4, 6 are first-order stable), which
apply the efforts that hold ``HOLDING`` [N] at the two contacts (recomputed
along the plan); joint 2 is position-controlled and drives the insertion.

The plan's parameter is the tilt φ [rad] of the peg in the xz plane (its top
leaning towards −x); the insertion depth l (from the peg's bottom to the
corner contact, along the peg) follows from Whitney's relation
``l sin φ + d cos φ = D`` (d, D the peg and hole diameters), as in the planar
scene. Insertion starts near ``arccos(d/D)`` and proceeds towards φ = 0; the
configuration at each φ comes from inverse kinematics of joints 2, 4 and 6.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import coal
import numpy as np
import pinocchio as pin

from jampin.advice.compliance import bound_holding_efforts
from jampin.analysis.analyzer import JamAnalyzer
from jampin.contacts.contact import BoundContacts
from jampin.contacts.kinematics import contact_kinematics
from jampin.exceptions import InputError
from jampin.geometry.geometry_contacts import ContactPair, GeometryContacts
from jampin.plan.plan_point import PlanPoint, PlanScene
from jampin.scenes.panda_push import TOUCH_TOLERANCE
from jampin.scenes.robot_data import load_example_robot

PEG_RADIUS = 0.0095  # [m]
HOLE_RADIUS = 0.010  # [m]
PEG_LENGTH = 0.08  # [m]
PEG_MASS = 0.05  # [kg]
PEG_IN_HAND = 0.14  # [m], the peg's bottom face centre on the hand's z axis (fingers' direction)
HOLE_MOUTH = (0.45, 0.0, 0.15)  # [m], centre of the hole's mouth
PLATE_THICKNESS = 0.06  # [m], deeper than the insertion depth at the end of the range (50 mm)
RING_THICKNESS = 0.02  # [m], radial size of each hole segment
SEGMENTS = 16
ARM = tuple(f"panda_joint{k}" for k in range(1, 8))
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")
PITCH = ("panda_joint2", "panda_joint4", "panda_joint6")
HELD = {"panda_joint1": 0.0, "panda_joint3": 0.0, "panda_joint5": 0.0, "panda_joint7": math.pi / 4,
        "panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02}
NOMINAL = {"panda_joint2": 0.3, "panda_joint4": -2.2, "panda_joint6": 2.5}  # IK start [rad]
INSERTION_SPEED = 0.1  # [rad/s] of joint 2, signed so that the peg goes down
HOLDING = (5.0, 5.0)  # [N], intensities held by the effort-controlled joints (wall, corner)
COMPLIANT = ("panda_joint4", "panda_joint6")
HAND = "panda_hand"
START_GAP = 0.02  # the default range starts this fraction below arccos(d/D)


def start_tilt() -> float:
    """The largest tilt of the two-point contact, ``arccos(d/D)`` [rad]."""
    return math.acos(PEG_RADIUS / HOLE_RADIUS)


def insertion_depth(phi: float) -> float:
    """Whitney's insertion depth l [m] at tilt φ: ``(D − d cos φ) / sin φ``."""
    return 2.0 * (HOLE_RADIUS - PEG_RADIUS * math.cos(phi)) / math.sin(phi)


def peg_pose(phi: float) -> pin.SE3:
    """World pose of the peg frame (bottom-face centre, z up the peg axis) at tilt φ."""
    axis = np.array([-math.sin(phi), 0.0, math.cos(phi)])
    right = np.array([math.cos(phi), 0.0, math.sin(phi)])
    mouth = np.asarray(HOLE_MOUTH)
    corner = mouth - np.array([HOLE_RADIUS, 0.0, 0.0])
    bottom = corner + PEG_RADIUS * right - insertion_depth(phi) * axis
    return pin.SE3(np.column_stack([right, np.cross(axis, right), axis]), bottom)


PEG_SHAPES = ("prism", "cylinder")
PRISM_SIDES = 32


def peg_shape(peg: str) -> coal.CollisionGeometry:
    """The peg's coal shape, centred, axis z: a prism on the cylinder or the cylinder itself."""
    if peg == "cylinder":
        return coal.Cylinder(PEG_RADIUS, PEG_LENGTH)
    if peg != "prism":
        raise InputError("peg", f"{peg!r} is not one of {list(PEG_SHAPES)}")
    angles = 2.0 * math.pi * np.arange(PRISM_SIDES) / PRISM_SIDES  # a vertex at angle 0 and π
    vertices = coal.StdVec_Vec3s()
    for z in (-PEG_LENGTH / 2, PEG_LENGTH / 2):
        for angle in angles:
            vertices.append(np.array([PEG_RADIUS * math.cos(angle), PEG_RADIUS * math.sin(angle), z]))
    return coal.Convex.convexHull(vertices, True, "Qt")


def panda_peg_model(peg: str = "prism") -> tuple[pin.Model, pin.GeometryModel]:
    """The Panda (example-robot-data) with the peg's inertia on joint 7, and the collision
    geometry of the peg and the hole (the arm's own collision meshes are not needed)."""
    model = load_example_robot("panda_description/urdf/panda.urdf")
    hand = model.frames[model.getFrameId(HAND)]
    peg_inertia = pin.Inertia.FromCylinder(PEG_MASS, PEG_RADIUS, PEG_LENGTH).se3Action(
        _joint_from_peg_centre(hand)
    )
    model.inertias[hand.parentJoint] = model.inertias[hand.parentJoint] + peg_inertia
    return model, peg_geometry(model, peg)


def _joint_from_peg_centre(hand: pin.Frame) -> pin.SE3:
    joint_from_peg = hand.placement * pin.SE3(pin.utils.rotate("x", math.pi), np.array([0, 0, PEG_IN_HAND]))
    return joint_from_peg * pin.SE3(np.eye(3), np.array([0.0, 0.0, PEG_LENGTH / 2]))


def peg_scene_geometry(scene: PlanScene) -> pin.GeometryModel:
    """The collision geometry of a peg-in-hole scene's model, for its pictures: the peg prism and
    the hole's ring of boxes."""
    return peg_geometry(scene.analyzer.model)


def peg_geometry(model: pin.Model, peg: str = "prism") -> pin.GeometryModel:
    """Collision geometry for ``model``: the peg on the body of frame ``panda_hand``, the hole's ring.

    Built for each model (rather than reduced with ``pin.buildReducedModel``,
    which crashed copying a coal ``Convex`` here), so a reduced arm gets the
    peg on the joint that now carries the hand.
    """
    hand = model.frames[model.getFrameId(HAND)]
    geometry = pin.GeometryModel()
    geometry.addGeometryObject(
        pin.GeometryObject("peg", hand.parentJoint, _joint_from_peg_centre(hand), peg_shape(peg))
    )
    width = 2.0 * HOLE_RADIUS * math.tan(math.pi / SEGMENTS)
    for k in range(SEGMENTS):
        angle = 2.0 * math.pi * k / SEGMENTS
        radial = np.array([math.cos(angle), math.sin(angle), 0.0])
        centre_k = np.asarray(HOLE_MOUTH) + (HOLE_RADIUS + RING_THICKNESS / 2) * radial
        centre_k[2] -= PLATE_THICKNESS / 2
        placement = pin.SE3(pin.utils.rotate("z", angle), centre_k)
        box = coal.Box(RING_THICKNESS, width, PLATE_THICKNESS)
        geometry.addGeometryObject(pin.GeometryObject(f"hole_{k}", 0, placement, box))
    return geometry


def peg_contacts(
    geometry: pin.GeometryModel,
    mu_wall: float,
    mu_corner: float,
    plane: str | None = None,
    touch_tolerance: float = TOUCH_TOLERANCE,
) -> GeometryContacts:
    """The two sliding contacts found by coal: ``wall`` then ``corner`` (touching within ``touch_tolerance`` [m])."""
    pairs = [
        ContactPair("wall", "hole_0", "peg", mu_wall, "sliding", point_names=("wall",)),
        ContactPair("corner", f"hole_{SEGMENTS // 2}", "peg", mu_corner, "sliding", point_names=("corner",)),
    ]
    return GeometryContacts(
        geometry, pairs, touch_tolerance=touch_tolerance, plane=plane,
        tolerance_origin="panda_peg_in_hole(touch_tolerance=...)",
    )


def configuration(model: pin.Model, phi: float) -> np.ndarray:
    """Arm configuration with the peg at tilt φ: IK of joints 2, 4, 6 (Newton, in the xz plane).

    Raises:
        InputError: IK does not converge to 1e-12 m / rad (the pose is out of reach).
    """
    data = model.createData()
    q = pin.neutral(model)
    for name, value in {**HELD, **NOMINAL}.items():
        q[model.joints[model.getJointId(name)].idx_q] = value
    target = peg_pose(phi) * pin.SE3(pin.utils.rotate("x", math.pi), np.array([0, 0, PEG_IN_HAND])).inverse()
    frame = model.getFrameId(HAND)
    columns = [model.joints[model.getJointId(n)].idx_v for n in PITCH]
    for _ in range(50):
        pin.framesForwardKinematics(model, data, q)
        current = data.oMf[frame]
        error = np.r_[target.translation - current.translation,
                      pin.log3(target.rotation @ current.rotation.T)]
        if np.linalg.norm(error) < 1e-13:
            return q
        jacobian = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
        rows = [0, 2, 4]  # x, z, rotation about y: the arm's plane
        step = np.zeros(model.nv)
        step[columns] = np.linalg.solve(jacobian[np.ix_(rows, columns)], error[rows])
        q = pin.integrate(model, q, step)
    raise InputError("phi", f"inverse kinematics did not converge at tilt {phi!r} rad (error {np.linalg.norm(error):.3g})")


def insertion_velocity(model: pin.Model, bound: Sequence[BoundContacts], q: np.ndarray) -> np.ndarray:
    """The arm's velocity that keeps both contacts sliding, joint 2 at ``INSERTION_SPEED``, shape (nv,).

    Joints 4 and 6 follow from the two contact rows ``nᵀ D v = 0`` (exact null space).
    The sign of ``INSERTION_SPEED`` is chosen so that the tilt decreases (insertion).
    """
    kinematics = contact_kinematics(model, model.createData(), q, bound)
    rows = np.einsum("ki,kij->kj", kinematics.normals, kinematics.jacobians)
    two, four, six = (model.joints[model.getJointId(n)].idx_v for n in PITCH)
    v = np.zeros(model.nv)
    v[two] = 1.0
    v[[four, six]] = -np.linalg.solve(rows[:, [four, six]], rows[:, two])
    # the peg's angular rate about y is +φ̇ sign-flipped: insertion decreases φ, so ω_y > 0
    data = model.createData()
    jacobian = pin.computeFrameJacobian(model, data, q, model.getFrameId(HAND), pin.LOCAL_WORLD_ALIGNED)
    omega_y = jacobian[4] @ v
    return v * INSERTION_SPEED * (1.0 if omega_y > 0 else -1.0)


def panda_peg_in_hole(
    mu: float | Sequence[float] = 0.3,
    compliant: tuple[str, str] = COMPLIANT,
    holding: tuple[float, float] = HOLDING,
    plane: str | None = None,
    peg: str = "prism",
    touch_tolerance: float = TOUCH_TOLERANCE,
) -> PlanScene:
    """The Panda peg-in-hole scene; ``scene.analyze(phi)`` analyses tilt φ [rad].

    Args:
        mu: friction coefficient, or (wall, corner).
        compliant: the two effort-controlled arm joints.
        holding: intensities [N] (wall, corner) the effort joints hold.
        plane: None for the 3D analysis of the full arm; ``"zx"`` for the
            planar analysis of the arm reduced to joints 2, 4, 6 (the others
            locked at their held values), the same geometry in its tilt plane.
        peg: ``"prism"`` (32 sides, exact contacts) or ``"cylinder"`` (coal's).
        touch_tolerance: how far apart or into each other [m] peg and hole may
            be and still touch; default 1e-7 m (the plan's IK converges to
            1e-13), 1e-6 m (coal's GJK tolerance) for a planner's configurations.
    """
    mu_wall, mu_corner = (mu, mu) if np.isscalar(mu) else tuple(mu)
    full, geometry = panda_peg_model(peg)
    if plane is None:
        model = full
        roles = {name: "position" for name in ARM + FINGERS}
    else:
        locked = [full.getJointId(n) for n in HELD]
        reference = configuration(full, 0.2)
        model = pin.buildReducedModel(full, locked, reference)
        geometry = peg_geometry(model, peg)
        roles = {name: "position" for name in PITCH}
    roles.update({name: "effort" for name in compliant})
    contacts = peg_contacts(geometry, mu_wall, mu_corner, plane, touch_tolerance)
    analyzer = JamAnalyzer(model, [contacts], roles, plane=plane)

    def plan(phi: float) -> PlanPoint:
        q = _reduced(full, model, configuration(full, phi))
        v = insertion_velocity(model, analyzer.bound_contacts, q)
        efforts = bound_holding_efforts(model, analyzer.bound_contacts, q, v, holding, plane)
        v_plan = {n: float(v[model.joints[model.getJointId(n)].idx_v]) for n in analyzer.partition.joints_with_role("position")}
        return PlanPoint(q, v_plan, {n: efforts[n] for n in compliant})

    top = start_tilt() * (1.0 - START_GAP)
    return PlanScene(
        "panda_peg_in_hole" + ("" if plane is None else "_planar"),
        analyzer,
        "tilt phi [rad]",
        plan,
        (0.02, top),
        "a Panda inserts a cylindrical peg into a round hole with two-point contact",
        geometry=peg_scene_geometry,
    )


def _reduced(full: pin.Model, model: pin.Model, q_full: np.ndarray) -> np.ndarray:
    """``q_full`` restricted to the joints of ``model`` (identity when ``model`` is ``full``)."""
    if model is full:
        return q_full
    q = np.zeros(model.nq)
    for j in range(1, model.njoints):
        source = full.joints[full.getJointId(model.names[j])]
        target = model.joints[j]
        q[target.idx_q : target.idx_q + target.nq] = q_full[source.idx_q : source.idx_q + source.nq]
    return q
