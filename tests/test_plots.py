"""Pictures: Figure 4 style jamming-matrix plots and planar scene drawings (PNG, Agg)."""

import matplotlib.image
import numpy as np
import pytest

from jampin.plots import draw_planar_scene, plot_jamming_matrix, write_scene_images
from jampin.scenes import block_in_palm, peg_in_hole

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
    check_png(path, 800, 560)  # 8 in x (2.4 * 2 + 0.8) in at 100 dpi


@pytest.mark.parametrize("scene, s", [(block_in_palm(), 0.5), (peg_in_hole(), 0.2)])
def test_scene_drawing(tmp_path, scene, s):
    path = draw_planar_scene(scene, s, tmp_path / f"{scene.name}.png")
    pixels = matplotlib.image.imread(path)
    assert pixels.shape[1] == 700 and 400 <= pixels.shape[0] <= 900
    check_png(path, 700, pixels.shape[0])


@pytest.mark.parametrize("scene, s", [(block_in_palm(), 0.5), (peg_in_hole(), 0.2)])
def test_outlines_touch_at_the_contacts(scene, s):
    # Every contact point lies on the outline of at least two drawn bodies (within 1e-9 m).
    from jampin.plots import _contact_frames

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
        check_png(path, 800, 320)
