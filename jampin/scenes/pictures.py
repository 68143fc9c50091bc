"""Pictures of the bundled scenes: those in ``docs/images`` and the ``jampin`` command's demo.

* :func:`write_scene_images`: the jamming-matrix elements of block-in-palm and
  peg-in-hole for several μ (the paper's Figure 4) and a drawing of each at one
  configuration (:mod:`jampin.plots.plan_plots`);
* :func:`write_3d_scene_images`: one picture per bundled 3D scene
  (:mod:`jampin.plots.scene_plots`), each as :data:`PICTURES` says.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from jampin import scenes
from jampin.exceptions import InputError
from jampin.plots.plan_plots import draw_planar_scene, plot_jamming_matrix
from jampin.plots.scene_plots import draw_scene_3d
from jampin.scenes.block_in_palm import block_in_palm
from jampin.scenes.peg_in_hole import peg_in_hole


def write_scene_images(
    folder: str | Path,
    block_mus: Sequence[float] = (0.3, 0.5, 0.7),
    peg_mus: Sequence[float] = (0.1, 0.3, 0.6),
) -> list[Path]:
    """Write the pictures of both bundled scenes into ``folder``; returns the paths.

    Files: ``block_in_palm.png`` / ``peg_in_hole.png`` (jamming-matrix elements
    for several μ) and ``block_in_palm_scene.png`` / ``peg_in_hole_scene.png``
    (the scene at one configuration).
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = [
        plot_jamming_matrix(
            lambda mu: block_in_palm(mu=mu), block_mus, folder / "block_in_palm.png"
        ),
        plot_jamming_matrix(lambda mu: peg_in_hole(mu=mu), peg_mus, folder / "peg_in_hole.png"),
        draw_planar_scene(block_in_palm(), 0.5, folder / "block_in_palm_scene.png"),
        draw_planar_scene(peg_in_hole(), 0.2, folder / "peg_in_hole_scene.png"),
    ]
    return written


@dataclass(frozen=True)
class Picture:
    """How a bundled scene is pictured: plan parameter, camera, cube half side [m]."""

    s: float
    view: tuple[float, float]
    half: float | None = None
    labels: bool = True
    cut: tuple[tuple[float, float, float], float] | None = None


PICTURES = {
    "panda_push": Picture(0.05, (16.0, -40.0), 0.065),
    "panda_peg_in_hole": Picture(0.2, (25.0, -70.0), 0.024, cut=((0.0, -1.0, 0.0), 0.0)),
    "allegro_ball": Picture(0.5, (25.0, 35.0), 0.065),
    "stacked_boxes": Picture(0.05, (24.0, -58.0), 0.42, labels=False),
}


def write_3d_scene_images(folder: str | Path, names: Sequence[str] = tuple(PICTURES)) -> list[Path]:
    """Write ``<name>.png`` into ``folder`` for the bundled 3D scenes; returns the paths.

    Args:
        folder: output folder (created).
        names: which of ``panda_push``, ``panda_peg_in_hole``, ``allegro_ball``,
            ``stacked_boxes`` (default: all four).

    Raises:
        InputError: an unknown scene name (the message lists the known ones).
    """
    unknown = [name for name in names if name not in PICTURES]
    if unknown:
        raise InputError("names", f"{unknown} are not bundled 3D scenes; known: {list(PICTURES)}")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name in names:
        picture = PICTURES[name]
        scene = getattr(scenes, name)()
        written.append(
            draw_scene_3d(
                scene,
                picture.s,
                folder / f"{name}.png",
                view=picture.view,
                half=picture.half,
                labels=picture.labels,
                cut=picture.cut,
            )
        )
    return written
