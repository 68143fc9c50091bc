"""Property tests (hypothesis): the verdict does not depend on how the world is described.

docs/theory.md §6: moving and rotating the whole world, permuting contacts and joints, and
scaling lengths and masses uniformly leave verdict and margin unchanged; efforts scale as
they must (forces with mass, torques with mass × length). Every verdict's proof re-verifies.

The transformed systems are rebuilt from scratch as new Pinocchio models (joints added in
a new order, root placements moved, lengths and inertias scaled), then analysed by a fresh
analyzer: nothing is shared with the original but the numbers.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from jampin import JamAnalyzer, Tolerances, Verdict, VertexFaceContact

KEEP_WRIST_3 = Tolerances(moving=1e-6)
from jampin.advice.compliance import holding_efforts
from jampin.scenes import allegro_ball, block_in_palm
from jampin.scenes.allegro_ball import allegro_ball_contacts, allegro_ball_model
from jampin.scenes.robot_data import load_example_robot
from jampin.scenes.stacked_boxes import (
    PUSHER_JOINTS,
    stacked_boxes,
    stacked_boxes_contacts,
    stacked_boxes_model,
)

SETTINGS = settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])

quaternions = st.tuples(*[st.floats(-1.0, 1.0)] * 4).filter(lambda v: np.linalg.norm(v) > 0.2)
translations = st.tuples(*[st.floats(-3.0, 3.0)] * 3)
scales = st.floats(0.05, 20.0)


def world_transform(quaternion, translation) -> pin.SE3:
    q = np.asarray(quaternion) / np.linalg.norm(quaternion)
    return pin.SE3(pin.Quaternion(q[3], q[0], q[1], q[2]).toRotationMatrix(), np.asarray(translation))


@dataclasses.dataclass
class Rebuilt:
    model: pin.Model
    new_joint: dict[int, int]  # old joint index -> new joint index


def rebuild(model: pin.Model, order: list[int], world: pin.SE3, length: float, mass: float) -> Rebuilt:
    """A copy of ``model`` with joints added in ``order`` (parents first), the world moved by
    ``world``, lengths scaled by ``length`` and masses by ``mass``."""
    new = pin.Model()
    new.name = model.name
    mapping = {0: 0}
    for j in order:
        placement = model.jointPlacements[j].copy()
        placement.translation = placement.translation * length
        parent = model.parents[j]
        if parent == 0:
            placement = world * placement
        mapping[j] = new.addJoint(mapping[parent], model.joints[j], placement, model.names[j])
        inertia = model.inertias[j]
        new.appendBodyToJoint(
            mapping[j],
            pin.Inertia(inertia.mass * mass, inertia.lever * length, inertia.inertia * mass * length**2),
            pin.SE3.Identity(),
        )
    frames = {0: 0}
    for index, frame in enumerate(model.frames):
        if index == 0:
            continue
        placement = frame.placement.copy()
        placement.translation = placement.translation * length
        if frame.parentJoint == 0:
            placement = world * placement
        frames[index] = new.addFrame(
            pin.Frame(frame.name, mapping[frame.parentJoint], frames[frame.parentFrame], placement, frame.type)
        )
    new.gravity = pin.Motion(world.rotation @ model.gravity.linear, np.zeros(3))
    return Rebuilt(new, mapping)


def map_configuration(old: pin.Model, rebuilt: Rebuilt, q: np.ndarray, length: float) -> np.ndarray:
    new = rebuilt.model
    out = pin.neutral(new)
    for j in range(1, old.njoints):
        joint, target = old.joints[j], new.joints[rebuilt.new_joint[j]]
        part = q[joint.idx_q : joint.idx_q + joint.nq].copy()
        if joint.shortname() == "JointModelFreeFlyer":
            part[:3] *= length
        elif "Prismatic" in joint.shortname():
            part *= length
        out[target.idx_q : target.idx_q + target.nq] = part
    return out


def map_velocity(old: pin.Model, rebuilt: Rebuilt, v: np.ndarray, length: float) -> np.ndarray:
    new = rebuilt.model
    out = np.zeros(new.nv)
    for j in range(1, old.njoints):
        joint, target = old.joints[j], new.joints[rebuilt.new_joint[j]]
        part = v[joint.idx_v : joint.idx_v + joint.nv].copy()
        if joint.shortname() == "JointModelFreeFlyer":
            part[:3] *= length  # body-local linear velocity
        elif "Prismatic" in joint.shortname():
            part *= length
        out[target.idx_v : target.idx_v + target.nv] = part
    return out


def effort_scale(model: pin.Model, name: str, length: float, mass: float) -> float:
    """A prismatic joint's effort is a force (∝ mass), a revolute one's a torque (∝ mass·length)."""
    kind = model.joints[model.getJointId(name)].shortname()
    return mass if "Prismatic" in kind else mass * length


def map_contact(contact: VertexFaceContact, world: pin.SE3, length: float) -> VertexFaceContact:
    changes = dict(vertex=tuple(np.asarray(contact.vertex) * length))
    face_point = None if contact.face_point is None else np.asarray(contact.face_point) * length
    if contact.face_body == "universe":
        changes["face_normal"] = tuple(world.rotation @ np.asarray(contact.face_normal))
        face_point = world.act(face_point)
    if face_point is not None:
        changes["face_point"] = tuple(face_point)
    changes["touch_tolerance"] = contact.touch_tolerance * max(length, 1.0) * 10
    return dataclasses.replace(contact, **changes)


def topological_orders(model: pin.Model):
    """Strategy: joint orders with parents before children."""
    roots = [j for j in range(1, model.njoints) if model.parents[j] == 0]
    return st.permutations(roots)


def full_order(model: pin.Model, roots: list[int]) -> list[int]:
    order = []
    for root in roots:
        stack = [root]
        while stack:
            j = stack.pop(0)
            order.append(j)
            stack += [c for c in range(1, model.njoints) if model.parents[c] == j]
    return order


def assert_same_decision(reference, transformed):
    assert transformed.verdict is reference.verdict
    if reference.verdict is Verdict.POSSIBLE:
        assert transformed.margin == pytest.approx(reference.margin, rel=1e-6, abs=1e-8)
    assert transformed.verify() == reference.verify() == (
        reference.verdict in (Verdict.POSSIBLE, Verdict.IMPOSSIBLE)
    )


# -- stacked boxes: two free-flyers, two prismatic pushers, twelve sliding contacts -------


@pytest.fixture(scope="module")
def boxes():
    scene = stacked_boxes()
    point = scene.plan(0.05)
    return scene, point, scene.analyze(0.05)


STACK_ORDER = topological_orders(stacked_boxes_model())


@SETTINGS
@given(
    quaternion=quaternions,
    translation=translations,
    roots=STACK_ORDER,
    contact_order=st.permutations(range(12)),
    length=scales,
    mass=scales,
)
def test_stacked_boxes_invariance(boxes, quaternion, translation, roots, contact_order, length, mass):
    scene, point, reference = boxes
    model = scene.analyzer.model
    world = world_transform(quaternion, translation)
    rebuilt = rebuild(model, full_order(model, list(roots)), world, length, mass)
    contacts = [map_contact(c, world, length) for c in stacked_boxes_contacts()]
    contacts = [contacts[k] for k in contact_order]
    analyzer = JamAnalyzer(rebuilt.model, contacts, {n: "position" for n in PUSHER_JOINTS})
    q = map_configuration(model, rebuilt, point.q, length)
    v_plan = {n: v * length for n, v in point.v_plan.items()}
    result = analyzer.analyze(q, v_plan)
    assert_same_decision(reference, result)
    names = scene.analyzer.contact_names
    permuted = [names[k] for k in contact_order]
    expected = dict(zip(names, reference.intensities * mass))
    np.testing.assert_allclose(result.intensities, [expected[n] for n in permuted], rtol=1e-7)
    reference_efforts = dict(zip(scene.analyzer.position_labels, reference.position_efforts))
    for label, effort in zip(analyzer.position_labels, result.position_efforts):
        assert effort == pytest.approx(
            reference_efforts[label] * effort_scale(model, label, length, mass), rel=1e-7
        )
    # the normalized jamming matrix is the same up to permuting rows and columns
    matrix, original = result.jamming_matrix, reference.jamming_matrix
    rows = [original.rows.index(r) for r in matrix.rows]
    columns = [original.columns.index(c) for c in matrix.columns]
    np.testing.assert_allclose(matrix.normalized, original.normalized[rows][:, columns], atol=1e-9)


# -- UR5 wiping: a serial arm with revolute joints and given efforts --------------------


@pytest.fixture(scope="module", params=[("wrist_1_joint", "wrist_2_joint"), ("shoulder_lift_joint", "wrist_2_joint")])
def wiping(request):
    """Impossible (wrist_1 + wrist_2 compliant) and possible (shoulder_lift + wrist_2), see test_compliance."""
    model = load_example_robot("ur_description/urdf/ur5_robot.urdf")
    data = model.createData()
    q = np.array([0.0, -1.2, 1.6, -1.97, -1.3, 0.3])
    pin.framesForwardKinematics(model, data, q)
    tool = model.getFrameId("tool0")
    placement = data.oMf[tool]
    normal = placement.rotation @ np.array([0.0, 0.0, -1.0])  # the tool's face is a plane
    tips = [(0.03, 0.0, 0.05), (-0.03, 0.0, 0.05)]
    contacts = [
        VertexFaceContact(
            f"tip_{k}", "tool0", tip, "universe", tuple(normal), "sliding", 0.4,
            face_point=tuple(placement.act(np.array(tip))), touch_tolerance=1e-9,
        )
        for k, tip in enumerate(tips)
    ]
    jacobian = pin.computeFrameJacobian(model, data, q, tool, pin.LOCAL_WORLD_ALIGNED)
    along = np.array([1.0, 0.0, 0.0]) - normal * normal[0]  # world x, in the table (as test_compliance)
    v = np.linalg.solve(jacobian, np.r_[0.1 * along / np.linalg.norm(along), 0, 0, 0])
    # rounding-level joint speeds (~1e-17 rad/s) would count as moving, hence jammed, with a
    # sign set by rounding (the default E_J tests v != 0 exactly): hold those joints instead
    v[np.abs(v) < 1e-12 * np.abs(v).max()] = 0.0
    roles = {n: "position" for n in model.names[1:]}
    roles.update({n: "effort" for n in request.param})
    tau = holding_efforts(model, contacts, q, v, [4.0, 6.0])
    effort = {n: tau[n] for n in request.param}
    # wrist_3 turns at 6.3e-6 of the elbow's speed at the contacts: kept in E_J (moving=1e-6), as
    # the impossible partition's certificate needs its row (test_compliance)
    analyzer = JamAnalyzer(model, contacts, roles, tolerances=KEEP_WRIST_3)
    v_plan = {n: v[model.joints[model.getJointId(n)].idx_v] for n in analyzer.partition.joints_with_role("position")}
    result = analyzer.analyze(q, v_plan, effort)
    assert result.verdict is (Verdict.IMPOSSIBLE if "wrist_1_joint" in request.param else Verdict.POSSIBLE)
    return model, contacts, roles, q, v_plan, effort, result


@SETTINGS
@given(quaternion=quaternions, translation=translations, length=scales, mass=scales)
def test_arm_invariance(wiping, quaternion, translation, length, mass):
    model, contacts, roles, q, v_plan, effort, reference = wiping
    world = world_transform(quaternion, translation)
    rebuilt = rebuild(model, list(range(1, model.njoints)), world, length, mass)
    moved = [map_contact(c, world, length) for c in contacts]
    analyzer = JamAnalyzer(rebuilt.model, moved, roles, tolerances=KEEP_WRIST_3)
    scaled_effort = {n: t * mass * length for n, t in effort.items()}
    result = analyzer.analyze(q, v_plan, scaled_effort)
    assert_same_decision(reference, result)
    np.testing.assert_allclose(result.intensities, reference.intensities * mass, rtol=1e-6)
    np.testing.assert_allclose(result.position_efforts, reference.position_efforts * mass * length, rtol=1e-6, atol=1e-9 * mass * length)


# -- proofs always re-verify --------------------------------------------------------------


@SETTINGS
@given(
    s=st.floats(0.0, 0.1),
    mu=st.tuples(st.floats(0.05, 1.0), st.floats(0.05, 1.0), st.floats(0.05, 1.0), st.floats(0.0, 1.0)),
)
def test_stacked_boxes_proofs_verify(s, mu):
    scene = stacked_boxes(*mu)
    result = scene.analyze(s)
    if result.verdict in (Verdict.POSSIBLE, Verdict.IMPOSSIBLE):
        assert result.verify()
    if result.jamming_matrix is not None and result.verdict is Verdict.NOT_STABLE:
        assert result.failure is not None


@SETTINGS
@given(x=st.floats(0.02, 1.5).filter(lambda x: abs(x - 0.75) > 1e-3), mu=st.floats(0.05, 1.0))
def test_block_in_palm_proofs_verify(x, mu):
    result = block_in_palm(mu=mu).analyze(x)
    if result.verdict in (Verdict.POSSIBLE, Verdict.IMPOSSIBLE):
        assert result.verify()
        if result.verdict is Verdict.IMPOSSIBLE:
            matrix = result.jamming_matrix
            weights = result.certificate * matrix.row_scale
            assert np.all(matrix.normalized.T @ (weights / weights.sum()) <= result.tolerances.certificate_residual)


# -- Allegro hand: rolling fingertips, whose tangent bases depend on the world axes ------------


@pytest.fixture(scope="module")
def hand():
    scene = allegro_ball()
    point = scene.plan(0.3)
    return scene, point, scene.analyze(0.3)


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(quaternion=quaternions, translation=translations, length=scales, mass=scales)
def test_rolling_contacts_invariance(hand, quaternion, translation, length, mass):
    scene, point, reference = hand
    model = scene.analyzer.model
    world = world_transform(quaternion, translation)
    rebuilt = rebuild(model, list(range(1, model.njoints)), world, length, mass)
    contacts = [
        dataclasses.replace(c, tip_radius=c.tip_radius * length, ball_radius=c.ball_radius * length,
                            touch_tolerance=1e-7 * max(length, 1.0))
        for c in allegro_ball_contacts(allegro_ball_model()[1])
    ]
    roles = scene.analyzer.partition.joint_roles
    analyzer = JamAnalyzer(rebuilt.model, contacts, {n: r.value for n, r in roles.items()})
    q = map_configuration(model, rebuilt, point.q, length)
    tau = {n: t * mass * length for n, t in point.tau.items()}
    result = analyzer.analyze(q, point.v_plan, tau)
    assert_same_decision(reference, result)
    # normal intensities are frame-free; a rolling contact's tangential pair turns with the world
    labels = analyzer.intensity_labels
    for name in analyzer.contact_names:
        k = labels.index(f"{name}:n")
        assert result.intensities[k] == pytest.approx(reference.intensities[k] * mass, rel=1e-7)
        if f"{name}:t1" in labels:
            assert np.linalg.norm(result.intensities[k + 1 : k + 3]) == pytest.approx(
                np.linalg.norm(reference.intensities[k + 1 : k + 3]) * mass, rel=1e-6
            )
