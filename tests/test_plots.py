"""Pictures: Figure 4 style jamming-matrix plots and planar scene drawings (PNG, Agg)."""

import re

import matplotlib.image
import numpy as np
import pytest

from jampin.plots.plan_plots import draw_planar_scene, plot_jamming_matrix
from jampin.scenes import block_in_palm, peg_in_hole
from jampin.scenes.pictures import write_scene_images

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def check_png(path, width, height):
    assert path.read_bytes()[:8] == PNG_SIGNATURE
    assert path.stat().st_size > 4_000
    pixels = matplotlib.image.imread(path)
    assert pixels.shape[:2] == (height, width)
    assert np.std(pixels[..., :3]) > 0.05  # not a blank canvas


def test_jamming_matrix_plot(tmp_path):
    path = plot_jamming_matrix(
        lambda mu: peg_in_hole(mu=mu), (0.1, 0.3), tmp_path / "peg.png", samples=80
    )
    check_png(path, 1000, 580)  # 10 in x (2.4 * 2 + 1.0) in at 100 dpi


@pytest.mark.parametrize("scene, s", [(block_in_palm(), 0.5), (peg_in_hole(), 0.2)])
def test_scene_drawing(tmp_path, scene, s):
    path = draw_planar_scene(scene, s, tmp_path / f"{scene.name}.png")
    pixels = matplotlib.image.imread(path)
    assert pixels.shape[1] == 700 and 400 <= pixels.shape[0] <= 900
    check_png(path, 700, pixels.shape[0])


@pytest.mark.parametrize("scene, s", [(block_in_palm(), 0.5), (peg_in_hole(), 0.2)])
def test_outlines_touch_at_the_contacts(scene, s):
    # Every contact point lies on the outline of at least two drawn bodies (within 1e-9 m).
    from jampin.plots.plan_plots import _contact_frames

    points, _, _ = _contact_frames(scene.analyzer, scene.plan(s).q)
    bodies = scene.outlines(s)
    for point in points[:, :2]:
        assert sum(_on_boundary(polygon, point) for _, polygon in bodies if len(polygon) > 2) >= 2


def _on_boundary(polygon, point, tol=1e-9):
    for a, b in zip(polygon, np.roll(polygon, -1, axis=0)):
        edge, offset = b - a, point - a
        t = np.clip(offset @ edge / (edge @ edge), 0.0, 1.0)
        if np.linalg.norm(offset - t * edge) <= tol:
            return True
    return False


def test_write_scene_images(tmp_path):
    written = write_scene_images(tmp_path, block_mus=(0.5,), peg_mus=(0.3,))
    assert [p.name for p in written] == [
        "block_in_palm.png",
        "peg_in_hole.png",
        "block_in_palm_scene.png",
        "peg_in_hole_scene.png",
    ]
    for path in written[:2]:
        check_png(path, 1000, 340)


def test_zx_scene_is_drawn_in_x_and_z_without_warnings(tmp_path):
    # ur5_forearm_push is analysed in the zx plane: its contacts differ in x and z, not in y.
    import warnings

    from jampin.cli.output import plan_scene
    from jampin.files.scene_file import load, resolve
    from jampin.plots.plan_plots import drawing_plane

    file = load(resolve("ur5_forearm_push"))
    fixed = file.values()
    scene = plan_scene(file, "x", fixed, (0.0, 0.1))
    axes, names = drawing_plane(scene.analyzer.plane, np.asarray(scene.analyzer.model.gravity.linear))
    assert names == ("x", "z")
    from jampin.plots.plan_plots import _contact_frames

    points, _, _ = _contact_frames(scene.analyzer, scene.plan(0.03).q)
    drawn = points @ axes.T
    assert np.ptp(drawn[:, 1]) > 0.05  # the forearm is drawn above the supports
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        draw_planar_scene(scene, 0.03, tmp_path / "ur5.png")


def test_drawing_plane_of_each_world_plane_and_of_a_tilted_one():
    from jampin.plots.plan_plots import drawing_plane

    down_z, down_y = np.array([0.0, 0.0, -9.81]), np.array([0.0, -9.81, 0.0])
    assert drawing_plane(None, down_y)[1] == ("x", "y")
    assert drawing_plane(np.array([0.0, 1.0, 0.0]), down_z)[1] == ("x", "z")
    assert drawing_plane(np.array([1.0, 0.0, 0.0]), down_z)[1] == ("y", "z")
    normal = np.array([0.0, np.sin(0.3), np.cos(0.3)])
    axes, _ = drawing_plane(normal, down_z)
    np.testing.assert_allclose(axes @ axes.T, np.eye(2), atol=1e-12)  # orthonormal
    np.testing.assert_allclose(axes @ normal, 0.0, atol=1e-12)  # in the plane
    assert axes[1] @ -down_z > 0.0  # up is drawn up


def test_labels_of_coincident_contacts_are_grouped():
    from jampin.plots.plan_plots import contact_labels

    points = np.array([[0.0, 0.0], [1e-4, 0.0], [1.0, 0.0]])
    labels = contact_labels(points, ["forearm", "left_support", "right_support"], 0.01)
    assert [text for _, text in labels] == ["forearm\nleft_support", "right_support"]


def test_sweep_plot_with_many_elements_names_only_the_largest():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from jampin.plan.sweep import sweep
    from jampin.plots.plan_plots import SHOWN, _element_curves
    from jampin.scenes import stacked_boxes

    scene = stacked_boxes()
    values = sweep(scene.analyze, np.linspace(0.0, 0.1, 5), progress=False)
    elements = values.jamming_matrices.shape[1] * values.jamming_matrices.shape[2]
    assert elements > 40
    figure, ax = plt.subplots()
    _element_curves(ax, values)
    labels = [line.get_label() for line in ax.get_lines() if not line.get_label().startswith("_")]
    plt.close(figure)
    # equal elements share a curve: "a = b (+n equal)", wrapped over lines
    named = sum(label.count("=") + 1 + sum(int(n) for n in re.findall(r"\(\+(\d+)\s+equal\)", label))
                for label in labels[1:])
    assert len(labels) == SHOWN + 1 and named >= SHOWN and labels[0] == f"{elements - named} other elements"


def test_equal_elements_are_one_curve_and_the_sweep_axis_has_its_unit(tmp_path):
    # block_in_palm's two palm corners give equal elements at every x: one curve, both names;
    # the scene file's [sweep] unit = "m" puts "x [m]" on the picture's axis.
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from jampin.cli.output import plan_scene
    from jampin.files.scene_file import load, resolve
    from jampin.plan.sweep import sweep
    from jampin.plots.plan_plots import _element_curves

    values = sweep(block_in_palm().analyze, np.linspace(0.05, 0.7, 20), progress=False)
    figure, ax = plt.subplots()
    _element_curves(ax, values)
    labels = [line.get_label() for line in ax.get_lines() if not line.get_label().startswith("_")]
    plt.close(figure)
    assert labels == ["left_palm:z = right_palm:z", "finger:z"]
    for name in ("block_in_palm", "ur5_forearm_push"):
        file = load(resolve(name))
        assert file.sweep.unit == "m"
        assert plan_scene(file, "x", file.values(), (0.0, 0.1)).parameter == "x [m]"
