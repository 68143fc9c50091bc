"""The Panda pushing a box lying flat on a table: one sliding face contact from coal's patch."""

from __future__ import annotations

import numpy as np
import pytest
from test_scene_file import assert_same_result

from jampin import ContactError, ContactPair, FaceContact, GeometryContacts, JamAnalyzer, Verdict
from jampin.files.scene_file import bundled_files, load
from jampin.geometry.clearance import OnSurfaces
from jampin.scenes import panda_face_push
from jampin.scenes.panda_face_push import BOX, FENCE_Y, face_push_contacts
from jampin.scenes.panda_push import panda_push_world

S_VALUES = np.linspace(-0.04, 0.02, 4)


@pytest.fixture(scope="module")
def scene():
    return panda_face_push()


def test_geometry_face_is_one_face_contact(scene):
    analyzer = scene.analyzer
    assert analyzer.intensity_labels[3:] == ("table:n", "table:m1", "table:m2")
    assert [n for n in analyzer.contact_names if n.startswith("table")] == [f"table[{k}]" for k in range(4)]
    result = scene.analyze(0.0)
    assert result.verdict is not Verdict.NOT_STABLE and result.verify()
    assert result.intensities[3] == pytest.approx(9.81 * BOX.mass, rel=1e-6)  # the pushes are horizontal
    centre = result.centre_of_pressure("table")
    point = scene.plan(0.0)
    box_x = point.q[scene.analyzer.model.joints[scene.analyzer.model.getJointId("box_joint")].idx_q]
    assert abs(centre[0] - box_x) < 0.05 and abs(centre[1] - (FENCE_Y - 0.05)) < 0.05 and abs(centre[2]) < 1e-7


def test_geometry_face_equals_explicit_face(scene):
    """The same box with an explicit FaceContact of its 4 bottom corners gives the same analysis."""
    analyzer = scene.analyzer
    half = 0.5 * np.array(BOX.size)
    corners = [(-half[0], -half[1], -half[2]), (half[0], -half[1], -half[2]), (half[0], half[1], -half[2]), (-half[0], half[1], -half[2])]
    explicit = FaceContact("table", "box", corners, "universe", (0, 0, 1), (0, 0, 0), mu=0.3, touch_tolerance=1e-7)
    others = [c for c in _sources(scene) if not isinstance(c, GeometryContacts)]
    checked = OnSurfaces(panda_push_world(BOX).geometry, [explicit], touch_tolerance=1e-7)  # keeps the face
    twin = JamAnalyzer(analyzer.model, [*others, checked], roles=dict(analyzer.partition.joint_roles))
    assert twin.intensity_labels == analyzer.intensity_labels
    for s in S_VALUES:
        point = scene.plan(float(s))
        a = scene.analyze(float(s))
        b = twin.analyze(point.q, point.v_plan, point.tau, point.jammed)
        assert a.verdict is b.verdict
        np.testing.assert_allclose(a.position_efforts, b.position_efforts, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(a.centre_of_pressure("table"), b.centre_of_pressure("table"), atol=1e-9)
        np.testing.assert_allclose(a.intensities[3], b.intensities[3], rtol=1e-9)


def _sources(scene):
    return face_push_contacts(panda_push_world(BOX), 0.3, 0.2, 0.5)


def test_file_matches_builder(scene):
    file = load(bundled_files()["panda_face_push"])
    analyze = file.sweep_function("configuration")
    for k, s in enumerate(S_VALUES):
        assert_same_result(analyze(k), scene.analyze(float(s)), tol=1e-9)
    assert_same_result(file.analyze(), scene.analyze(0.0), tol=1e-9)


def test_fence_leaving_is_not_stable(scene):
    result = scene.analyze(0.04)
    assert result.verdict is Verdict.NOT_STABLE and result.failure.where == ("fence_front",)


def test_face_pair_must_slide(scene):
    model = scene.analyzer.model
    geometry = _sources(scene)[-1].geometry
    with pytest.raises(ContactError, match="faces only slide"):
        GeometryContacts(geometry, [ContactPair("table", "table", "box", 0.3, "rolling", points="face")]).bind(model)


def test_planar_face_pair_keeps_two_points():
    """points = "face" in a planar analysis is today's two determinate points."""
    from jampin.scenes.block_in_palm import block_in_palm_model
    from jampin.scenes.block_in_palm_geometry import (
        block_in_palm_collisions,
        block_in_palm_geometry,
    )

    reference = block_in_palm_geometry()
    contacts = GeometryContacts(
        block_in_palm_collisions(1.0, 2.0),
        [
            ContactPair("palm", "palm", "block_box", 0.5, "sliding", "face", ("left_palm", "right_palm")),
            ContactPair("finger", "finger_stick", "block_box", 0.5, "sliding", 1, ("finger",)),
        ],
        touch_tolerance=1e-9,
        plane="xy",
    )
    analyzer = JamAnalyzer(block_in_palm_model(1.0, 2.0, 1.0, 1.0), [contacts], roles={"finger_joint": "position"}, plane="xy")
    assert analyzer.intensity_labels == reference.analyzer.intensity_labels
    for x in (0.3, 0.6, 1.0):
        point = reference.plan(x)
        assert_same_result(analyzer.analyze(point.q, point.v_plan), reference.analyze(x), tol=1e-12)
