"""Collision pairs that are not declared contacts (jampin.geometry.clearance, through GeometryContacts)."""

from __future__ import annotations

import time

import coal
import numpy as np
import pinocchio as pin
import pytest

from jampin import ContactError, JamAnalyzer
from jampin.exceptions import PenetrationError, UnknownNameError
from jampin.geometry.geometry_contacts import ContactPair, GeometryContacts
from jampin.geometry.polytope import MAX_HULL_VERTICES
from jampin.robots.models import Obstacle, compose_scene
from jampin.scenes.panda_push import (
    ARM_JOINTS,
    HAND,
    LEFT_FINGER,
    LEFT_TIP,
    RIGHT_FINGER,
    RIGHT_TIP,
    panda_push,
    panda_push_world,
)


@pytest.fixture(scope="module")
def push():
    scene = panda_push()
    point = scene.plan(0.0)
    return scene, point


def analyzer_with(obstacle: Obstacle, **options) -> JamAnalyzer:
    """The panda_push analyzer, with one more fixed obstacle in its collision geometry."""
    world = panda_push_world()
    scene = compose_scene([world], environment=[obstacle], name="panda_push_plus")
    contacts = GeometryContacts(
        scene.geometry,
        [
            ContactPair("left_tip", LEFT_TIP, "box", 1.0, "rolling"),
            ContactPair("right_tip", RIGHT_TIP, "box", 1.0, "rolling"),
            ContactPair("table", "table", "box", 0.3, "sliding"),
        ],
        touch_tolerance=1e-7,
        **options,
    )
    roles = {name: "position" for name in (*ARM_JOINTS, LEFT_FINGER)} | {RIGHT_FINGER: "effort"}
    return JamAnalyzer(scene.model, [contacts], roles=roles)


def placement_of(analyzer: JamAnalyzer, q: np.ndarray, frame: str) -> pin.SE3:
    data = analyzer.model.createData()
    pin.framesForwardKinematics(analyzer.model, data, q)
    return data.oMf[analyzer.model.getFrameId(frame)]


def test_the_plain_scene_is_safe_and_has_no_undeclared_touching(push):
    scene, point = push
    result = scene.analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)
    assert result.verdict.value == "impossible" and result.undeclared_touching == ()
    assert "not declared" not in result.explain()


def test_a_shelf_cutting_into_the_hand_refuses_the_analysis(push):
    _, point = push
    hand = placement_of(panda_push().analyzer, point.q, HAND)
    # a 1 cm thick shelf through the hand, 3 cm along its axis: above the fingers and the box
    shelf = Obstacle("shelf", coal.Box(0.3, 0.3, 0.01), pin.SE3(np.eye(3), hand.act(np.array([0, 0, 0.03]))))
    analyzer = analyzer_with(shelf)
    with pytest.raises(PenetrationError, match=r"'panda_hand_0' and 'shelf' penetrate by 0\.\d+ m .*not a declared contact") as error:
        analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)
    assert error.value.depth > 0.005 and {error.value.object_a, error.value.object_b} == {"shelf", "panda_hand_0"}
    ignored = analyzer_with(shelf, ignored_pairs=[("shelf", "panda_hand_0")])
    assert ignored.analyze(point.q, point.v_plan, point.tau, point.jammed).verdict.value == "impossible"
    with pytest.raises(UnknownNameError, match="unknown geometry object 'shelve' in ignored_pairs"):
        analyzer_with(shelf, ignored_pairs=[("shelve", "panda_hand_0")])


def test_an_undeclared_touching_pair_is_listed_in_the_result(push):
    _, point = push
    box = placement_of(panda_push().analyzer, point.q, "box")
    half = np.array(panda_push_world().geometry.geometryObjects[-2].geometry.halfSide)
    cube = 0.005
    # a 1 cm cube resting against the box's +x face, at the face's centre
    touching = Obstacle("stop", coal.Box(2 * cube, 2 * cube, 2 * cube), box * pin.SE3(np.eye(3), np.array([half[0] + cube, 0, 0])))
    result = analyzer_with(touching).analyze(point.q, point.v_plan, point.tau, point.jammed)
    assert result.undeclared_touching == ("box/stop",)
    assert "touching but not declared contacts (not analysed): box/stop" in result.explain()
    apart = Obstacle("stop", touching.shape, touching.placement * pin.SE3(np.eye(3), np.array([0.01, 0, 0])))
    assert analyzer_with(apart).analyze(point.q, point.v_plan, point.tau, point.jammed).undeclared_touching == ()


def test_a_large_mesh_hull_is_bounded():
    rng = np.random.default_rng(0)
    vertices = rng.normal(size=(30_000, 3))
    vertices = 0.05 * vertices / np.linalg.norm(vertices, axis=1, keepdims=True)
    mesh = coal.BVHModelOBBRSS()
    mesh.beginModel(len(vertices) // 3, len(vertices))
    mesh.addVertices(vertices)
    mesh.addTriangles(np.arange(len(vertices)).reshape(-1, 3))
    mesh.endModel()
    geometry = pin.GeometryModel()
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "ball_joint")
    geometry.addGeometryObject(pin.GeometryObject("ball", joint, pin.SE3.Identity(), mesh))
    geometry.addGeometryObject(pin.GeometryObject("floor", 0, pin.SE3.Identity(), coal.Halfspace(np.array([0, 0, 1.0]), 0.0)))
    contacts = GeometryContacts(geometry, [ContactPair("c", "floor", "ball", 0.5)], meshes="convex-hull")
    start = time.perf_counter()
    with pytest.raises(ContactError, match=rf"convex hull of mesh 'ball' has \d+ vertices, more than the {MAX_HULL_VERTICES}"):
        contacts.bind(model)
    assert time.perf_counter() - start < 30.0  # bounded, where the unbounded hull ran for minutes


def test_an_explicit_contact_off_its_face_is_named_when_checked_on_the_collision_geometry():
    from jampin import VertexFaceContact
    from jampin.geometry.clearance import OnSurfaces
    from jampin.robots.bundled_urdf import urdf_path
    from jampin.robots.models import load_urdf
    from jampin.scenes.block_in_palm import (
        block_in_palm,
        block_in_palm_contacts,
        block_in_palm_model,
    )

    point = block_in_palm().plan(0.3)
    geometry = load_urdf(urdf_path("block_in_palm.urdf")).geometry
    model = block_in_palm_model(1.0, 2.0, 1.0, 1.0)
    good = block_in_palm_contacts(0.5, 1.0, 2.0)
    roles = {"finger_joint": "position"}
    checked = JamAnalyzer(model, [OnSurfaces(geometry, good)], roles=roles, plane="xy")
    plain = JamAnalyzer(model, good, roles=roles, plane="xy")
    assert checked.analyze(point.q, point.v_plan).verdict == plain.analyze(point.q, point.v_plan).verdict
    # the finger's vertex 5 cm above the block's corner, with no face_point: nothing says it is off
    far = VertexFaceContact("finger", "block", (0.0, 1.05, 0.0), face_body="finger", face_normal=(0.0, -1.0, 0.0), mode="sliding", mu=0.5)
    contacts = [*good[:2], far]
    assert JamAnalyzer(model, contacts, roles=roles, plane="xy").analyze(point.q, point.v_plan).verdict.value
    analyzer = JamAnalyzer(model, [OnSurfaces(geometry, contacts)], roles=roles, plane="xy")
    with pytest.raises(ContactError, match=r"contact 'finger': its point \[0\.3, 1\.05, 0\.0\] is 0\.0\d+ m (inside|outside) the surface of body [AB] \(collision objects \['(finger_stick|block_box)'\]\)"):
        analyzer.analyze(point.q, point.v_plan)
