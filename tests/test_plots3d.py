"""Pictures of the 3D scenes (mplot3d, Agg): files, geometry clipping, display axes, errors."""

import dataclasses
import re
from pathlib import Path

import coal
import matplotlib.image
import numpy as np
import pinocchio as pin
import pytest

from jampin.exceptions import InputError
from jampin.plots.scene_plots import (
    Focus,
    clip_polygon,
    clip_segment,
    contact_frames,
    display_axes,
    draw_scene_3d,
)
from jampin.scenes import allegro_ball, panda_peg_in_hole, stacked_boxes
from jampin.scenes.pictures import write_3d_scene_images

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
DOC = Path(__file__).resolve().parents[1] / "docs" / "pictures.md"


def check_png(path):
    assert path.read_bytes()[:8] == PNG_SIGNATURE
    assert 4_000 < path.stat().st_size < 60_000
    pixels = matplotlib.image.imread(path)
    assert pixels.shape[:2] == (560, 700)  # 7 x 5.6 in at 100 dpi
    assert np.std(pixels[..., :3]) > 0.05  # not a blank canvas


def test_write_stacked_boxes_image(tmp_path):
    (path,) = write_3d_scene_images(tmp_path / "images", ["stacked_boxes"])
    assert path == tmp_path / "images" / "stacked_boxes.png"
    check_png(path)


def test_draw_peg_in_hole_with_cutaway(tmp_path):
    scene = panda_peg_in_hole()
    path = draw_scene_3d(scene, 0.2, tmp_path / "peg.png", half=0.024, cut=((0, -1, 0), 0.0))
    check_png(path)


def test_unknown_scene_name_lists_the_known_ones(tmp_path):
    with pytest.raises(InputError, match="panda_push.*stacked_boxes"):
        write_3d_scene_images(tmp_path, ["block_in_palm"])


def test_geometry_of_another_model_is_refused(tmp_path):
    scene = stacked_boxes()
    other = pin.GeometryModel()
    other.addGeometryObject(pin.GeometryObject("far", 40, pin.SE3.Identity(), coal.Sphere(0.1)))
    with pytest.raises(InputError, match="far"):
        draw_scene_3d(scene, 0.0, tmp_path / "x.png", geometry=other)


def test_bundled_geometry_touches_the_contacts():
    # Every stacked-boxes contact point lies on the surface of the two boxes' collision
    # shapes drawn from the URDF (the contacts are given separately, as vertices on faces).
    scene = stacked_boxes()
    model = scene.analyzer.model
    geometry = scene.geometry(scene)
    data, geometry_data = model.createData(), pin.GeometryData(geometry)
    pin.framesForwardKinematics(model, data, scene.plan(0.05).q)
    pin.updateGeometryPlacements(model, data, geometry, geometry_data)
    boxes = [geometry.getGeometryId(n) for n in ("lower_box", "upper_box")]
    points, _ = contact_frames(scene, data)
    assert len(points) == 12
    for point in points:
        gaps = []
        for index in boxes:
            placement = geometry_data.oMg[index]
            half = np.asarray(geometry.geometryObjects[index].geometry.halfSide)
            local = np.abs(placement.actInv(point))
            gaps.append(np.max(local - half))  # 0 on the surface, < 0 inside
        assert min(abs(g) for g in gaps) < 1e-9


def test_clipping_keeps_the_inside():
    focus = Focus(np.zeros(3), 1.0)
    square = np.array([[-3.0, -3.0, 0.5], [3.0, -3.0, 0.5], [3.0, 3.0, 0.5], [-3.0, 3.0, 0.5]])
    clipped = clip_polygon(square, focus.planes())
    assert np.allclose(np.sort(np.abs(clipped[:, :2]).ravel()), 1.0)
    assert np.allclose(clipped[:, 2], 0.5)
    a, b = clip_segment(np.array([-2.0, 0.0, 0.0]), np.array([0.5, 0.0, 0.0]), focus)
    assert np.allclose(a, [-1.0, 0.0, 0.0]) and np.allclose(b, [0.5, 0.0, 0.0])
    assert clip_segment(np.array([2.0, 2.0, 0.0]), np.array([3.0, 2.0, 0.0]), focus) is None


def test_display_axes_put_up_on_top():
    # The Allegro hand is mounted palm up: gravity is -x, so world x is drawn vertically.
    model = allegro_ball().analyzer.model
    axes, names = display_axes(model)
    assert np.allclose(axes @ axes.T, np.eye(3)) and np.isclose(np.linalg.det(axes), 1.0)
    g = axes @ model.gravity.linear
    assert np.allclose(g / np.linalg.norm(g), [0.0, 0.0, -1.0])
    assert names[2] == "x"
    flipped = pin.Model(model)
    flipped.gravity = pin.Motion(np.array([0.0, 9.81, 0.0]), np.zeros(3))
    axes, names = display_axes(flipped)
    assert np.allclose(axes @ flipped.gravity.linear, [0.0, 0.0, -9.81]) and names[2] == "-y"


def test_a_scene_without_geometry_is_drawn_from_its_model(tmp_path):
    # No geometry function: only the skeleton (pusher rods skipped) and contacts.
    scene = dataclasses.replace(stacked_boxes(), name="my_boxes", geometry=None)
    check_png(draw_scene_3d(scene, 0.0, tmp_path / "my_boxes.png"))


def test_pictures_doc_example_runs(tmp_path, monkeypatch):
    (block,) = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.DOTALL)
    monkeypatch.chdir(tmp_path)
    exec(compile(block, str(DOC), "exec"), {})  # noqa: S102 (the documented example)
    written = sorted(p.name for p in (tmp_path / "docs" / "images").iterdir())
    assert written == [
        "allegro_ball.png",
        "panda_peg_in_hole.png",
        "panda_push.png",
        "stacked_boxes.png",
    ]
    for name in written:
        check_png(tmp_path / "docs" / "images" / name)
        assert f"](images/{name})" in DOC.read_text()


def test_link_meshes_are_drawn_from_their_files_and_replace_the_skeleton():
    # The Panda's links in panda_push are collision meshes (STL); trimesh's triangles of the file
    # must be coal's triangles of the same mesh (same area and bounds), and the links whose
    # meshes are drawn get no skeleton segment.
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from jampin.plots.scene_plots import contact_focus, draw_geometry, skeleton_segments
    from jampin.plots.shapes3d import bvh_triangles, mesh_triangles
    from jampin.scenes import panda_push

    scene = panda_push()
    geometry = scene.geometry(scene)
    meshes = [o for o in geometry.geometryObjects if isinstance(o.geometry, coal.BVHModelBase)]
    assert len(meshes) >= 8
    for obj in meshes:
        from_file = mesh_triangles(obj.meshPath, tuple(obj.meshScale))
        from_coal = bvh_triangles(obj.geometry)
        area = lambda t: 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1).sum()  # noqa: E731
        assert len(from_file) == len(from_coal) > 50
        np.testing.assert_allclose(area(from_file), area(from_coal), rtol=1e-6)
        np.testing.assert_allclose(from_file.reshape(-1, 3).min(0), from_coal.reshape(-1, 3).min(0), atol=1e-7)
    model = scene.analyzer.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, scene.plan(0.05).q)
    points, _ = contact_frames(scene, data)
    figure = plt.figure()
    ax = figure.add_subplot(projection="3d")
    drawn = draw_geometry(ax, model, data, geometry, contact_focus(points, 0.2), np.eye(3))
    plt.close(figure)
    hand = model.frames[model.getFrameId("panda_hand")].parentJoint
    assert hand in drawn  # the hand's mesh reaches into the cube
    assert len(skeleton_segments(model, data, drawn)) < len(skeleton_segments(model, data))
