"""Contacts found by coal on collision geometry (jampin.geometry.geometry_contacts, jampin.geometry.polytope)."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest

from jampin import ContactError, ContactPair, GeometryContacts, InputError, Verdict
from jampin.analysis.constraints import constraint_matrix
from jampin.analysis.statics import wrench_matrix
from jampin.contacts.kinematics import contact_kinematics
from jampin.exceptions import UnknownNameError
from jampin.geometry.polytope import box_polytope, polytope_contact
from jampin.robots.models import Obstacle, Primitive, Workpiece, compose_scene, load_robot
from jampin.scenes import block_in_palm, block_in_palm_geometry
from jampin.scenes.block_in_palm import block_in_palm_model
from jampin.scenes.block_in_palm_geometry import block_in_palm_collisions

GRID = np.linspace(0.02, 1.48, 25)
PALM = ContactPair("palm", "palm", "block_box", 0.5, "sliding", 2, ("left_palm", "right_palm"))
FINGER = ContactPair("finger", "finger_stick", "block_box", 0.5, "sliding", 1, ("finger",))


@pytest.fixture(scope="module")
def scenes():
    return block_in_palm_geometry(), block_in_palm()


def located(scene, x):
    """Points and normals of the scene's contacts at plan parameter x, after FK."""
    point = scene.plan(x)
    analyzer = scene.analyzer
    kinematics = contact_kinematics(analyzer.model, analyzer.data, point.q, analyzer.bound_contacts)
    return kinematics


def close(a, b):
    np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("x", GRID)
def test_geometry_block_in_palm_agrees_with_explicit_contacts(scenes, x):
    """The issue's agreement test: same A, Φ, jamming matrix, margin and verdict to 1e-9."""
    geometric, explicit = scenes
    mine, theirs = geometric.analyze(x), explicit.analyze(x)
    assert mine.verdict == theirs.verdict
    assert mine.contact_names == theirs.contact_names == ("left_palm", "right_palm", "finger")
    close(mine.velocity, theirs.velocity)
    if theirs.intensities is not None:
        close(mine.intensities, theirs.intensities)
        close(mine.position_efforts, theirs.position_efforts)
        close(mine.jamming_matrix, theirs.jamming_matrix)
        close(mine.sliding_directions, theirs.sliding_directions)
    if np.isfinite(theirs.margin):
        close(mine.margin, theirs.margin)
    a, b = located(geometric, x), located(explicit, x)
    close(a.points[:, :2], b.points[:, :2])
    close(a.normals, b.normals)
    modes, plane, mu = geometric.analyzer.modes, geometric.analyzer.plane, geometric.analyzer.mu
    close(constraint_matrix(a, modes, plane), constraint_matrix(b, modes, plane))
    if theirs.sliding_directions is not None:
        directions = theirs.sliding_directions
        close(wrench_matrix(a, modes, mu, directions, plane), wrench_matrix(b, modes, mu, directions, plane))


def test_agreement_covers_both_sides_of_the_jam(scenes):
    verdicts = {scenes[0].analyze(x).verdict for x in GRID}
    assert verdicts == {Verdict.IMPOSSIBLE, Verdict.NOT_STABLE}


def test_resized_block_still_agrees():
    mine = block_in_palm_geometry(mu=0.3, alpha=0.7, beta=1.3).analyze(0.4)
    theirs = block_in_palm(mu=0.3, alpha=0.7, beta=1.3).analyze(0.4)
    close(mine.intensities, theirs.intensities)
    close(mine.jamming_matrix, theirs.jamming_matrix)


def block_model_and_data(x, lift=0.0):
    model = block_in_palm_model(1.0, 2.0, 1.0, 1.0)
    data = model.createData()
    q = np.array([x, lift, 1.0, 0.0, np.arctan2(1.0, x)])
    pin.forwardKinematics(model, data, q)
    return model, data


def bind(pairs, plane=None, tolerance=1e-9, geometry=None):
    model, data = block_model_and_data(0.3)
    contacts = GeometryContacts(
        geometry or block_in_palm_collisions(1.0, 2.0), pairs, tolerance, plane
    )
    return model, data, contacts.bind(model)


def test_in_3d_a_face_contact_is_its_four_corners_and_an_edge_its_two():
    _, data, bound = bind(
        [
            ContactPair("palm", "palm", "block_box", 0.5, "sliding", 4),
            ContactPair("finger", "finger_stick", "block_box", 0.5, "sliding", 2),
        ]
    )
    points, normals = bound.locate(data)
    expected = [[0.3, 0, -0.1], [0.3, 0, 0.1], [2.3, 0, -0.1], [2.3, 0, 0.1], [0.3, 1, -0.1], [0.3, 1, 0.1]]
    np.testing.assert_allclose(points, expected, atol=1e-12)
    theta = np.arctan2(1.0, 0.3)
    np.testing.assert_allclose(normals[:4], np.tile([0.0, 1.0, 0.0], (4, 1)), atol=1e-15)
    np.testing.assert_allclose(normals[4:], np.tile([np.sin(theta), -np.cos(theta), 0.0], (2, 1)), atol=1e-15)
    assert bound.names == ("palm[0]", "palm[1]", "palm[2]", "palm[3]", "finger[0]", "finger[1]")


def test_normal_is_the_force_on_b_so_swapping_the_pair_flips_it():
    _, data, bound = bind([ContactPair("palm", "block_box", "palm", 0.5, "sliding", 2)], "xy")
    _, normals = bound.locate(data)
    np.testing.assert_allclose(normals, [[0.0, -1.0, 0.0]] * 2, atol=1e-15)
    assert bound.joint_a == (1, 1) and bound.joint_b == (0, 0)


@pytest.mark.parametrize("lift, state", [(1e-3, "apart"), (-1e-3, "penetrating")])
def test_apart_or_penetrating_pairs_are_errors_with_distance_and_names(lift, state):
    _, _, bound = bind([PALM], "xy")
    _, data = block_model_and_data(0.3, lift)
    with pytest.raises(ContactError, match=rf"'palm'.*'block_box' are {state}: signed distance {lift:g} m"):
        bound.locate(data)


def test_a_different_point_count_is_an_error_naming_the_pair():
    _, data, bound = bind([ContactPair("palm", "palm", "block_box", 0.5, "sliding", 3)], "xy")
    with pytest.raises(ContactError, match=r"contact 'palm': coal found 2 contact point\(s\).*declares 3"):
        bound.locate(data)


def test_unknown_object_lists_valid_names():
    with pytest.raises(UnknownNameError, match=r"unknown geometry object 'hand'.*block_box, finger_stick, palm"):
        bind([ContactPair("p", "palm", "hand", 0.5)])


def test_objects_on_the_same_joint_are_refused():
    with pytest.raises(ContactError, match="move with the same joint"):
        bind([ContactPair("p", "block_box", "block_box", 0.5)])


def test_modes_per_point_and_anchors_fix_contact_identity():
    anchors = [[2.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    pair = ContactPair("palm", "palm", "block_box", 0.5, ("rolling", "sliding"), anchors=anchors)
    _, data, bound = bind([pair], "xy")
    points, _ = bound.locate(data)
    np.testing.assert_allclose(points[:, 0], [2.3, 0.3], atol=1e-12)
    assert [m.value for m in bound.modes] == ["rolling", "sliding"]


def test_default_order_is_lexicographic_in_b_frame_along_a_path():
    model = block_in_palm_model(1.0, 2.0, 1.0, 1.0)
    # only the palm is declared; the finger stick cuts through the block at these q
    contacts = GeometryContacts(block_in_palm_collisions(1.0, 2.0), [PALM], 1e-9, "xy", check_undeclared=False)
    bound = contacts.bind(model)
    data = model.createData()
    for x in (0.1, 0.7, 1.3):
        pin.forwardKinematics(model, data, np.array([x, 0.0, 1.0, 0.0, 1.0]))
        points, _ = bound.locate(data)
        np.testing.assert_allclose(points[:, 0], [x, x + 2.0], atol=1e-12)


def test_bad_pair_declarations_are_refused():
    with pytest.raises(ContactError, match="2 modes given for 3 points"):
        bind([ContactPair("palm", "palm", "block_box", 0.5, ("sliding", "sliding"), points=3)])
    with pytest.raises(ContactError, match="mu = -1"):
        bind([ContactPair("palm", "palm", "block_box", -1.0, "sliding", 2)])
    with pytest.raises(ContactError, match=r"anchors must be finite with shape \(2, 3\)"):
        bind([ContactPair("palm", "palm", "block_box", 0.5, "sliding", 2, anchors=[[0, 0, 0]])])
    with pytest.raises(InputError, match="pair names must be unique"):
        bind([PALM, PALM])
    with pytest.raises(InputError, match="meshes"):
        GeometryContacts(block_in_palm_collisions(1.0, 2.0), [PALM], meshes="bvh").bind(
            block_in_palm_model(1.0, 2.0, 1.0, 1.0)
        )


def test_geometry_of_another_model_is_refused():
    panda = load_robot("panda")
    contacts = GeometryContacts(panda.geometry, [ContactPair("p", "panda_leftfinger_3", "panda_rightfinger_3", 0.5)])
    with pytest.raises(InputError, match="does not belong to this model"):
        contacts.bind(block_in_palm_model(1.0, 2.0, 1.0, 1.0))


@pytest.fixture(scope="module")
def hand_on_table():
    """The Panda's hand mesh resting on a table placed under its lowest hull vertex."""
    panda = load_robot("panda")
    model, data = panda.model, panda.model.createData()
    q = panda.neutral()
    pin.forwardKinematics(model, data, q)
    hand = panda.geometry.geometryObjects[panda.geometry.getGeometryId("panda_hand_0")]
    mesh = hand.geometry.clone()
    mesh.buildConvexRepresentation(False)
    placement = data.oMi[hand.parentJoint] * hand.placement
    lowest = float(np.min((np.array(mesh.convex.points()) @ placement.rotation.T + placement.translation)[:, 2]))
    scene = compose_scene([panda], environment=[Obstacle("table", coal.Halfspace(np.array([0, 0, 1.0]), lowest))])
    return scene, q


def test_meshes_are_refused_unless_their_convex_hull_is_asked_for(hand_on_table):
    scene, q = hand_on_table
    pair = [ContactPair("hand", "table", "panda_hand_0", 0.5, "sliding")]
    with pytest.raises(ContactError, match=r"'panda_hand_0' is a mesh.*meshes='convex-hull'"):
        GeometryContacts(scene.geometry, pair).bind(scene.model)
    # the table is at the hand's height, so it cuts through the arm: no undeclared check here
    bound = GeometryContacts(scene.geometry, pair, meshes="convex-hull", check_undeclared=False).bind(scene.model)
    data = scene.model.createData()
    pin.forwardKinematics(scene.model, data, q)
    points, normals = bound.locate(data)
    np.testing.assert_allclose(normals, [[0.0, 0.0, 1.0]], atol=1e-12)
    assert abs(points[0, 2] - scene.geometry.geometryObjects[-1].geometry.d) < 1e-9
    hand = scene.geometry.geometryObjects[scene.geometry.getGeometryId("panda_hand_0")]
    assert hand.geometry.convex is None  # the caller's mesh was not modified


def test_binding_leaves_the_callers_geometry_alone():
    geometry = block_in_palm_collisions(1.0, 2.0)
    before = [(g.name, g.parentJoint, g.placement.copy()) for g in geometry.geometryObjects]
    pairs_before = len(geometry.collisionPairs)
    bind([PALM, FINGER], "xy", geometry=geometry)
    after = [(g.name, g.parentJoint, g.placement) for g in geometry.geometryObjects]
    assert [(n, j) for n, j, _ in before] == [(n, j) for n, j, _ in after]
    assert all(p.isApprox(r) for (_, _, p), (_, _, r) in zip(before, after))
    assert len(geometry.collisionPairs) == pairs_before


def test_exact_face_contact_normal_and_corners():
    """coal's EPA normal on this face contact is ~1e-5 rad off (its patch then keeps 1 of the
    4 corners, coal 3.0.3); the separating-axis computation is exact."""
    model, data = block_model_and_data(0.3)
    geometry = block_in_palm_collisions(1.0, 2.0)
    geometry_data = pin.GeometryData(geometry)
    pin.updateGeometryPlacements(model, data, geometry, geometry_data)
    palm, block = (geometry.getGeometryId(n) for n in ("palm", "block_box"))
    halves = [np.array(geometry.geometryObjects[i].geometry.halfSide) for i in (palm, block)]
    contact = polytope_contact(
        box_polytope(halves[0]),
        (geometry_data.oMg[palm].rotation, geometry_data.oMg[palm].translation),
        box_polytope(halves[1]),
        (geometry_data.oMg[block].rotation, geometry_data.oMg[block].translation),
        1e-9,
    )
    np.testing.assert_allclose(contact.normal, [0.0, 1.0, 0.0], atol=1e-15)
    corners = sorted(map(tuple, np.round(contact.points, 12)))
    assert corners == [(0.3, 0.0, -0.1), (0.3, 0.0, 0.1), (2.3, 0.0, -0.1), (2.3, 0.0, 0.1)]
    assert abs(contact.separation) < 1e-15


def test_crossing_edges_touch_at_one_point_with_the_cross_product_normal():
    half = np.array([0.5, 0.5, 0.5])
    turn_x = pin.utils.rotate("x", np.pi / 4)
    turn_y = pin.utils.rotate("y", np.pi / 4)
    top = np.sqrt(0.5)
    contact = polytope_contact(
        box_polytope(half), (turn_x, np.zeros(3)),
        box_polytope(half), (turn_y, np.array([0.1, -0.2, 2 * top])), 1e-9,
    )
    np.testing.assert_allclose(contact.normal, [0.0, 0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(contact.points, [[0.1, 0.0, top]], atol=1e-12)
    assert abs(contact.separation) < 1e-12


def test_curved_shapes_use_coals_patch():
    ball = Workpiece("ball", Primitive("sphere", (0.1,), 1.0), placement=pin.SE3(np.eye(3), np.array([0.2, 0.3, 0.1])))
    floor = Obstacle("floor", coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0))
    scene = compose_scene(workpieces=[ball], environment=[floor])
    bound = GeometryContacts(scene.geometry, [ContactPair("floor", "floor", "ball", 0.5, "rolling")]).bind(scene.model)
    data = scene.model.createData()
    pin.forwardKinematics(scene.model, data, pin.neutral(scene.model))
    points, normals = bound.locate(data)
    np.testing.assert_allclose(points, [[0.2, 0.3, 0.0]], atol=1e-9)
    np.testing.assert_allclose(normals, [[0.0, 0.0, 1.0]], atol=1e-9)


def test_documentation_examples_run():
    """Every python block of docs/geometry.md runs, and the first prints the paper's numbers."""
    import contextlib
    import io
    import pathlib
    import re

    text = (pathlib.Path(__file__).parents[1] / "docs" / "geometry.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.DOTALL)
    assert len(blocks) == 2
    output = io.StringIO()
    with contextlib.redirect_stdout(output):
        namespace: dict = {}
        exec(blocks[0], namespace)
        exec(blocks[1], {})
    assert namespace["result"].verdict is Verdict.IMPOSSIBLE
    np.testing.assert_allclose(namespace["result"].intensities, [0.91666667, 0.97222222, 1.16003406], atol=1e-8)
    assert output.getvalue().startswith("impossible")


@pytest.mark.parametrize("seed", range(5))
def test_random_vertex_on_face_is_found_exactly(seed):
    """A randomly turned box lowered until its lowest corner touches a box's top face."""
    rng = np.random.default_rng(seed)
    table_half, box_half = np.array([1.0, 1.0, 0.1]), np.array([0.1, 0.15, 0.2])
    rotation = pin.exp3(rng.normal(size=3))
    corners = box_polytope(box_half).vertices @ rotation.T
    lowest = int(np.argmin(corners[:, 2]))
    position = np.array([rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), 0.1 - corners[lowest, 2]])
    contact = polytope_contact(
        box_polytope(table_half), (np.eye(3), np.zeros(3)),
        box_polytope(box_half), (rotation, position), 1e-9,
    )
    np.testing.assert_allclose(contact.normal, [0.0, 0.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(contact.points, [corners[lowest] + position], atol=1e-12)
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "box_joint")
    geometry = pin.GeometryModel()
    geometry.addGeometryObject(pin.GeometryObject("table", 0, 0, pin.SE3.Identity(), coal.Box(*(2 * table_half))))
    geometry.addGeometryObject(pin.GeometryObject("box", joint, 0, pin.SE3.Identity(), coal.Box(*(2 * box_half))))
    bound = GeometryContacts(geometry, [ContactPair("t", "table", "box", 0.5)], 1e-9).bind(model)
    data = model.createData()
    pin.forwardKinematics(model, data, pin.SE3ToXYZQUAT(pin.SE3(rotation, position)))
    points, normals = bound.locate(data)
    np.testing.assert_allclose(points, contact.points, atol=1e-12)
    np.testing.assert_allclose(normals, [[0.0, 0.0, 1.0]], atol=1e-15)


def test_tilted_peg_in_a_hole_has_the_classic_two_point_contact():
    """Peg (1 wide) tilted by θ in a 1.02 hole: its corner edge on the left wall, its right
    face on the right wall's top edge. In 3D each is an edge (2 points); in xy, 1 point."""
    width, hole, theta, depth = 1.0, 1.02, 0.1, 0.2
    c, s = np.cos(theta), np.sin(theta)
    corner_y = width * s - c * (hole - width * c) / s
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelPlanar(), pin.SE3.Identity(), "peg_joint")
    geometry = pin.GeometryModel()
    walls = {"left_wall": -hole / 2 - 0.5, "right_wall": hole / 2 + 0.5}
    for name, x in walls.items():
        geometry.addGeometryObject(
            pin.GeometryObject(name, 0, 0, pin.SE3(np.eye(3), np.array([x, -1.0, 0.0])), coal.Box(1.0, 2.0, depth))
        )
    peg_box = pin.SE3(np.eye(3), np.array([width / 2, 1.0, 0.0]))
    geometry.addGeometryObject(pin.GeometryObject("peg", joint, 0, peg_box, coal.Box(width, 2.0, depth)))
    q = np.array([-hole / 2, corner_y, c, -s])
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    pairs = [ContactPair("left", "left_wall", "peg", 0.3), ContactPair("right", "right_wall", "peg", 0.3)]
    planar = GeometryContacts(geometry, pairs, 1e-9, "xy").bind(model)
    points, normals = planar.locate(data)
    np.testing.assert_allclose(points, [[-hole / 2, corner_y, 0.0], [hole / 2, 0.0, 0.0]], atol=1e-12)
    np.testing.assert_allclose(normals, [[1.0, 0.0, 0.0], [-c, s, 0.0]], atol=1e-12)
    spatial = GeometryContacts(
        geometry, [ContactPair("left", "left_wall", "peg", 0.3, points=2), ContactPair("right", "right_wall", "peg", 0.3, points=2)], 1e-9
    ).bind(model)
    points, _ = spatial.locate(data)
    np.testing.assert_allclose(points[:, 2], [-depth / 2, depth / 2, -depth / 2, depth / 2], atol=1e-12)


def test_unsupported_shapes_are_refused_by_name():
    geometry = block_in_palm_collisions(1.0, 2.0)
    geometry.geometryObjects[geometry.getGeometryId("palm")].geometry = coal.Plane(np.array([0.0, 1.0, 0.0]), 0.0)
    with pytest.raises(ContactError, match=r"contact 'palm': object 'palm' is a Plane.*use Halfspace"):
        bind([PALM], "xy", geometry=geometry)
