"""JamAnalyzer: invariances, a 3D scene where jamming is possible, and input errors."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest
from conftest import pushed_box, pushed_box_contacts

from jampin import Contact, ContactError, InputError, JamAnalyzer, Verdict, VertexFaceContact
from jampin.exceptions import NoSlipError, PlanarSystemError, RoleError, UnknownNameError
from jampin.scenes.block_in_palm import block_in_palm_contacts, block_in_palm_model

ROLES = {"finger_joint": "position"}


def palm_q(x: float, alpha: float = 1.0) -> np.ndarray:
    return np.array([x, 0.0, 1.0, 0.0, math.atan2(alpha, x)])


def analyze_palm(analyzer: JamAnalyzer, x: float, alpha: float = 1.0, speed: float = -1.0):
    return analyzer.analyze(palm_q(x, alpha), {"finger_joint": speed})


def moved_world(model: pin.Model, world_from_old: pin.SE3) -> pin.Model:
    """A copy of ``model`` whose world frame is moved: every root joint placement and gravity."""
    moved = pin.Model(model)
    for j in range(1, moved.njoints):
        if moved.parents[j] == 0:
            moved.jointPlacements[j] = world_from_old * moved.jointPlacements[j]
    moved.gravity = pin.Motion(world_from_old.rotation @ model.gravity.linear, np.zeros(3))
    return moved


def moved_contact(contact: VertexFaceContact, world_from_old: pin.SE3) -> VertexFaceContact:
    """Express a contact whose face is on the universe in the moved world frame."""
    if contact.face_body != "universe":
        return contact
    return dataclasses.replace(
        contact,
        face_normal=tuple(world_from_old.rotation @ np.array(contact.face_normal, dtype=float)),
        face_point=tuple(world_from_old.act(np.array(contact.face_point, dtype=float))),
    )


def random_placement(seed: int, planar: bool) -> pin.SE3:
    rng = np.random.default_rng(seed)
    if planar:
        angle = rng.uniform(-math.pi, math.pi)
        rotation = pin.AngleAxis(angle, np.array([0.0, 0.0, 1.0])).toRotationMatrix()
        return pin.SE3(rotation, np.array([*rng.uniform(-5, 5, 2), 0.0]))
    return pin.SE3(pin.exp3(rng.normal(size=3)), rng.uniform(-5, 5, 3))


@pytest.mark.parametrize("seed", range(4))
def test_block_in_palm_world_frame_invariance(seed):
    """Move and rotate the whole world, including out of the xy plane."""
    model = block_in_palm_model(1.0, 2.0, 1.0, 1.0)
    contacts = block_in_palm_contacts(0.5, 1.0, 2.0)
    base = JamAnalyzer(model, contacts, ROLES, plane="xy")
    world_from_old = random_placement(seed, planar=seed % 2 == 0)
    moved = JamAnalyzer(
        moved_world(model, world_from_old),
        [moved_contact(c, world_from_old) for c in contacts],
        ROLES,
        plane=world_from_old.rotation @ np.array([0.0, 0.0, 1.0]),
    )
    for x in [0.2, 0.6, 0.9]:
        a, b = analyze_palm(base, x), analyze_palm(moved, x)
        assert a.verdict is b.verdict
        np.testing.assert_allclose(a.intensities, b.intensities, rtol=1e-9)
        np.testing.assert_allclose(np.asarray(a.jamming_matrix), np.asarray(b.jamming_matrix), rtol=1e-9)
        np.testing.assert_allclose(a.margin, b.margin, atol=1e-12)
        np.testing.assert_allclose(
            b.sliding_directions, a.sliding_directions @ world_from_old.rotation.T, atol=1e-12
        )


def test_contact_order_invariance():
    model = block_in_palm_model(1.0, 2.0, 1.0, 1.0)
    contacts = block_in_palm_contacts(0.5, 1.0, 2.0)
    order = [2, 0, 1]
    base = JamAnalyzer(model, contacts, ROLES, plane="xy")
    permuted = JamAnalyzer(model, [contacts[i] for i in order], ROLES, plane="xy")
    for x in [0.3, 0.7, 1.1]:
        a, b = analyze_palm(base, x), analyze_palm(permuted, x)
        assert a.verdict is b.verdict
        np.testing.assert_allclose(a.intensities[order], b.intensities, rtol=1e-12)
        np.testing.assert_allclose(np.asarray(a.jamming_matrix)[:, order], np.asarray(b.jamming_matrix), rtol=1e-12)
        assert b.jamming_matrix.columns == tuple(f"{contacts[i].name}:z" for i in order)


def palm_model_in_code(finger_first: bool) -> pin.Model:
    """The block-in-palm kinematics built joint by joint, in either joint order."""
    reference = block_in_palm_model(1.0, 2.0, 1.0, 1.0)
    model = pin.Model()
    model.gravity = reference.gravity
    joints = [("finger_joint", pin.JointModelRZ(), pin.Inertia.Zero()),
              ("block_planar", pin.JointModelPlanar(), reference.inertias[reference.getJointId("block_planar")])]
    for name, joint_model, inertia in joints if finger_first else joints[::-1]:
        j = model.addJoint(0, joint_model, pin.SE3.Identity(), name)
        model.appendBodyToJoint(j, inertia, pin.SE3.Identity())
        model.addBodyFrame({"finger_joint": "finger", "block_planar": "block"}[name], j, pin.SE3.Identity(), 0)
    return model


def test_joint_order_and_names_invariance():
    contacts = block_in_palm_contacts(0.5, 1.0, 2.0)
    results = []
    for finger_first in (True, False):
        model = palm_model_in_code(finger_first)
        analyzer = JamAnalyzer(model, contacts, ROLES, plane="xy")
        q = np.zeros(model.nq)
        finger = model.joints[model.getJointId("finger_joint")]
        block = model.joints[model.getJointId("block_planar")]
        for x in [0.3, 0.9]:
            q[block.idx_q : block.idx_q + 4] = [x, 0.0, 1.0, 0.0]
            q[finger.idx_q] = math.atan2(1.0, x)
            results.append(analyzer.analyze(q, {"finger_joint": -1.0}))
    renamed = pin.Model(block_in_palm_model(1.0, 2.0, 1.0, 1.0))
    renamed.names[renamed.getJointId("finger_joint")] = "stick"
    analyzer = JamAnalyzer(renamed, contacts, {"stick": "position"}, plane="xy")
    results += [analyzer.analyze(palm_q(x), {"stick": -1.0}) for x in [0.3, 0.9]]
    for i in range(2):
        group = results[i::2]
        assert len({r.verdict for r in group}) == 1
        for other in group[1:]:
            np.testing.assert_allclose(other.intensities, group[0].intensities, rtol=1e-12)
            np.testing.assert_allclose(np.asarray(other.jamming_matrix), np.asarray(group[0].jamming_matrix), rtol=1e-12)
    assert results[-1].jamming_matrix.rows == ("stick",)


@pytest.mark.parametrize("length, mass", [(1e-3, 1.0), (10.0, 1e-3), (0.01, 1e3), (100.0, 50.0)])
def test_unit_invariance(length, mass):
    """Scale lengths and masses uniformly: verdict and margin unchanged, efforts scale."""
    reference = JamAnalyzer(block_in_palm_model(1, 2, 1, 1), block_in_palm_contacts(0.5, 1, 2), ROLES, plane="xy")
    scaled = JamAnalyzer(
        block_in_palm_model(length, 2 * length, mass, 1.0),
        block_in_palm_contacts(0.5, length, 2 * length),
        ROLES,
        plane="xy",
    )
    for x in [0.2, 0.7, 1.3]:
        a = analyze_palm(reference, x)
        b = analyze_palm(scaled, x * length, alpha=length)
        assert a.verdict is b.verdict
        np.testing.assert_allclose(b.intensities, a.intensities * mass, rtol=1e-9)
        np.testing.assert_allclose(b.position_efforts, a.position_efforts * mass * length, rtol=1e-9)
        np.testing.assert_allclose(np.asarray(b.jamming_matrix), np.asarray(a.jamming_matrix) * length, rtol=1e-9)
        np.testing.assert_allclose(a.margin, b.margin, atol=1e-12)


def test_planar_system_in_3d_agrees_when_all_contacts_slide():
    """All-sliding block-in-palm in 3D: the transverse columns vanish, the verdict is the same."""
    analyzer = JamAnalyzer(block_in_palm_model(1, 2, 1, 1), block_in_palm_contacts(0.5, 1, 2), ROLES)
    result = analyze_palm(analyzer, 0.4)
    assert result.jamming_matrix.n_y == 3
    np.testing.assert_allclose(np.asarray(result.jamming_matrix)[:, :3], 0.0, atol=1e-12)
    assert result.verdict is Verdict.IMPOSSIBLE and result.verify()


def test_planar_system_in_3d_with_rolling_contact_is_refused():
    contacts = block_in_palm_contacts(0.5, 1, 2)
    rolling = [dataclasses.replace(contacts[2], mode="rolling"), contacts[0]]
    model = block_in_palm_model(1, 2, 1, 1)
    with pytest.raises(RoleError, match="impose 5 .* pass plane="):
        JamAnalyzer(model, rolling + [contacts[1]], ROLES)


def test_detects_planar_system_with_matching_counts():
    """One rolling contact on the planar block: 3 rows = 3 coordinates, but one row is zero."""
    contacts = block_in_palm_contacts(0.5, 1, 2)
    analyzer = JamAnalyzer(
        block_in_palm_model(1, 2, 1, 1), [dataclasses.replace(contacts[2], mode="rolling")], ROLES
    )
    with pytest.raises(PlanarSystemError, match="pass plane="):
        analyze_palm(analyzer, 0.4)


def test_3d_pushed_box_jamming_possible_with_witness():
    analyzer, q = pushed_box()
    result = analyzer.analyze(q, {"pusher_joint": 0.1})
    assert result.verdict is Verdict.POSSIBLE
    assert result.verify()
    matrix = np.asarray(result.jamming_matrix)
    n_y = result.jamming_matrix.n_y
    assert n_y == 6 and matrix.shape == (1, 12)
    assert np.all(result.witness[n_y:] >= 0)
    assert np.all(matrix @ result.witness > 0)
    assert result.margin > 0.1
    # the box slides along the fence: no sideways motion, no rotation
    np.testing.assert_allclose(result.velocity[1:6], 0.0, atol=1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_3d_pushed_box_world_frame_invariance(seed):
    analyzer, q = pushed_box()
    world_from_old = random_placement(seed, planar=False)
    moved_model = moved_world(analyzer.model, world_from_old)
    moved = JamAnalyzer(
        moved_model,
        [moved_contact(c, world_from_old) for c in pushed_box_contacts()],
        {"pusher_joint": "position"},
    )
    a = analyzer.analyze(q, {"pusher_joint": 0.1})
    b = moved.analyze(q, {"pusher_joint": 0.1})
    assert a.verdict is b.verdict
    np.testing.assert_allclose(a.intensities, b.intensities, rtol=1e-9)
    np.testing.assert_allclose(np.asarray(a.jamming_matrix), np.asarray(b.jamming_matrix), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(a.margin, b.margin, rtol=1e-9)


def test_error_unknown_role_joint_lists_valid_joints():
    with pytest.raises(UnknownNameError, match="'fingr'.*block_planar, finger_joint"):
        JamAnalyzer(block_in_palm_model(1, 2, 1, 1), block_in_palm_contacts(0.5, 1, 2), {"fingr": "position"})


def test_error_unnamed_actuated_joint():
    with pytest.raises(RoleError, match="no role given for: finger_joint"):
        JamAnalyzer(block_in_palm_model(1, 2, 1, 1), block_in_palm_contacts(0.5, 1, 2), {}, plane="xy")


def test_error_bad_role_value():
    with pytest.raises(RoleError, match="'finger_joint'.*'positoin'"):
        JamAnalyzer(block_in_palm_model(1, 2, 1, 1), block_in_palm_contacts(0.5, 1, 2), {"finger_joint": "positoin"})


def test_error_unknown_body_names_contact_and_lists_frames():
    bad = VertexFaceContact("tip", "blok", (0, 0, 0), face_body="universe", face_normal=(0, 1, 0), mode="sliding", mu=0.5)
    with pytest.raises(UnknownNameError, match="'blok' in contact 'tip'.*block"):
        JamAnalyzer(block_in_palm_model(1, 2, 1, 1), [bad], ROLES)


@pytest.mark.parametrize(
    "change, message",
    [
        (dict(mu=-0.1), "contact 'finger'.*mu = -0.1"),
        (dict(face_normal=(0, -2, 0)), "contact 'finger'.*norm 2"),
        (dict(face_normal=(0, 0, 0)), "contact 'finger'.*norm 0"),
        (dict(mode="stuck"), "contact 'finger'.*'stuck'"),
        (dict(vertex=(0, float("nan"), 0)), "contact 'finger' vertex.*NaN"),
        (dict(face_body="block"), "contact 'finger'.*same joint"),
    ],
)
def test_error_malformed_contact(change, message):
    contacts = block_in_palm_contacts(0.5, 1, 2)
    contacts[2] = dataclasses.replace(contacts[2], **change)
    with pytest.raises(ContactError if "NaN" not in message else InputError, match=message):
        JamAnalyzer(block_in_palm_model(1, 2, 1, 1), contacts, ROLES, plane="xy")


def test_error_duplicate_contact_names(palm):
    contacts = block_in_palm_contacts(0.5, 1, 2)
    contacts[1] = dataclasses.replace(contacts[1], name="left_palm")
    with pytest.raises(InputError, match="repeated: \\['left_palm'\\]"):
        JamAnalyzer(block_in_palm_model(1, 2, 1, 1), contacts, ROLES, plane="xy")


def test_error_role_counts_say_what_is_needed():
    contacts = block_in_palm_contacts(0.5, 1, 2)[:2]
    with pytest.raises(RoleError, match="impose 2 .* 3 coordinates are passive .*make 1 coordinate\\(s\\) fewer"):
        JamAnalyzer(block_in_palm_model(1, 2, 1, 1), contacts, ROLES, plane="xy")


def test_error_inputs_of_analyze(palm):
    analyzer = palm.analyzer
    with pytest.raises(InputError, match="q: expected shape \\(5,\\)"):
        analyzer.analyze(np.zeros(4), {"finger_joint": -1.0})
    with pytest.raises(InputError, match="q: contains NaN"):
        analyzer.analyze(np.array([np.nan, 0, 1, 0, 1]), {"finger_joint": -1.0})
    with pytest.raises(InputError, match="q: is not normalized .*block_planar \\[0.3, 0.0, 2.0, 0.0\\]"):
        analyzer.analyze(np.array([0.3, 0, 2, 0, 1]), {"finger_joint": -1.0})
    with pytest.raises(InputError, match="no planned velocity for position-controlled joints \\['finger_joint'\\]"):
        analyzer.analyze(palm_q(0.3), {})
    with pytest.raises(UnknownNameError, match="'block_planar' in v_plan.*finger_joint"):
        analyzer.analyze(palm_q(0.3), {"block_planar": 1.0, "finger_joint": -1.0})
    with pytest.raises(InputError, match="no position-controlled joint moves"):
        analyzer.analyze(palm_q(0.3), {"finger_joint": 0.0})
    with pytest.raises(UnknownNameError, match="'finger_joint' in tau"):
        analyzer.analyze(palm_q(0.3), {"finger_joint": -1.0}, tau={"finger_joint": 1.0})
    with pytest.raises(InputError, match="tau\\['block_planar'\\]: expected shape \\(3,\\)"):
        analyzer.analyze(palm_q(0.3), {"finger_joint": -1.0}, tau={"block_planar": 1.0})
    with pytest.raises(InputError, match="jammed: expected a list of joint names or a policy \\('moving', 'each'\\), got the string 'finger_joint'"):
        analyzer.analyze(palm_q(0.3), {"finger_joint": -1.0}, jammed="finger_joint")
    with pytest.raises(UnknownNameError, match="'block_planar' in jammed"):
        analyzer.analyze(palm_q(0.3), {"finger_joint": -1.0}, jammed=["block_planar"])


def test_error_vertex_not_on_face(palm):
    q = palm_q(0.3)
    q[-1] += 0.1
    with pytest.raises(ContactError, match="contact 'finger': vertex (is .* m away from|penetrates) the face"):
        palm.analyzer.analyze(q, {"finger_joint": -1.0})


def test_error_sliding_contact_that_does_not_slip():
    analyzer, q = pushed_box(slant=0.0)
    with pytest.raises(NoSlipError, match="contact 'pusher_tip': declared sliding .* does not slip"):
        analyzer.analyze(q, {"pusher_joint": 0.1})


def test_fixed_world_contact_source():
    """A `Contact` is fixed in the world: it gives the same point and normal at every q."""
    model = block_in_palm_model(1, 2, 1, 1)
    contact = Contact("palm_point", "universe", "block", (0.3, 0.0, 0.0), (0.0, 1.0, 0.0), "sliding", 0.5)
    bound = contact.bind(model)
    data = model.createData()
    pin.forwardKinematics(model, data, palm_q(0.3))
    points, normals = bound.locate(data)
    np.testing.assert_array_equal(points, [[0.3, 0.0, 0.0]])
    np.testing.assert_array_equal(normals, [[0.0, 1.0, 0.0]])
    assert bound.joint_a == (0,) and bound.joint_b == (model.getJointId("block_planar"),)
