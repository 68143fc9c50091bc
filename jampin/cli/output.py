"""Files the ``jampin`` command writes into ``--out``: sweep CSVs (as the sweep streams) and pictures.

Names come from the scene's name made a safe file stem
(:func:`jampin.files.output_files.safe_stem`), so every file stays inside ``--out``;
every file is written atomically (:mod:`jampin.files.output_files`).
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Mapping
from contextlib import ExitStack
from pathlib import Path

import numpy as np

from jampin.cli.sweep import SweepRun, boundary_search, sample_scan, stream_sweep, sweep_executor
from jampin.exceptions import JampinError
from jampin.files.output_files import atomic_file, note_sha256, output_path
from jampin.files.scene_batch import stack_points
from jampin.files.scene_file import CONFIGURATION, BuiltScene, SceneFile
from jampin.files.sweep_csv import SweepTable
from jampin.plan.boundaries import BoundarySearch
from jampin.plan.plan_point import PlanBatch, PlanScene

PICTURE_SAMPLES = 2000
"""Most points per curve of a sweep picture (finer than its pixels)."""


def sweep_outputs(
    file: SceneFile,
    parameter: str,
    s_values: np.ndarray,
    fixed: Mapping[str, float],
    progress: bool | None,
    folder: Path | None,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    keep: bool = False,
    assemble: bool = False,
    written: Callable[[Path], object] = lambda path: None,
) -> tuple[SweepRun, BoundarySearch | None]:
    """The sweep (:func:`jampin.cli.sweep.stream_sweep`) and its boundaries.

    As the chunks arrive they go to the boundary scan and, with a ``folder``,
    to ``<scene>_sweep.csv`` in it (written atomically, ``written(path)`` called
    once it is complete, before the boundary search; its rows formatted and written by
    a thread of their own while the next chunks are analysed, their SHA-256 noted for
    the manifest as they are written); the temporary files are
    in ``folder`` and removed whatever happens. The executor of ``workers`` or
    ``scheduler`` (:func:`jampin.cli.sweep.sweep_executor`) serves the sweep only.
    """
    scan = sample_scan(parameter, s_values, folder)
    consumers = [] if scan is None else [scan]
    try:
        with ExitStack() as files, sweep_executor(workers, scheduler) as executor:
            path = table = None
            if folder is not None:
                path = output_path(folder, file.name, "_sweep.csv")
                handle = files.enter_context(atomic_file(path, "wb"))
                labels = lambda: file.analyzer(fixed).position_labels  # noqa: E731 (after the first chunk)
                table = SweepTable(handle, parameter, labels, len(s_values), background=True)
                files.callback(table.stop)  # on an error: the thread ends before the file is removed
                consumers.append(table)
            done = stream_sweep(
                file, parameter, s_values, fixed, progress, executor, keep=keep, assemble=assemble,
                consumers=consumers, folder=folder,
            )
            if table is not None:
                table.close()  # every row written (the thread's error raised here), then renamed
        if path is not None:
            note_sha256(path, table.sha256)
            written(path)
        return done, boundary_search(file, parameter, s_values, fixed, scan)
    finally:
        if scan is not None:
            scan.close()


def plan_scene(
    file: SceneFile, parameter: str, fixed: Mapping[str, float], s_range: tuple[float, float]
) -> PlanScene:
    """The scene file as a :class:`PlanScene` along ``parameter`` (a plan parameter: one analyzer),
    named with the ``[sweep]``'s unit if it has one (``"x [m]"``: the pictures' axis label).

    Its ``plan_batch`` evaluates the file's expressions once over an array of values
    (:meth:`jampin.files.scene_batch.SceneFileBatch.plan_batch`), the same points as
    ``plan`` value by value; where the array cannot be planned at once, the points are
    planned one by one, so an error says at which value and why, as ``plan`` does.
    """
    built = file.build(fixed)

    def plan_batch(s_values: np.ndarray) -> PlanBatch:
        try:
            point = file.plan(built, {**fixed, parameter: np.asarray(s_values, dtype=float)})
        except JampinError:
            point = None
        if point is None or np.ndim(point.q) != 2:
            points = [file.plan(built, {**fixed, parameter: s}) for s in np.asarray(s_values).tolist()]
            return stack_points(points)
        return PlanBatch(point.q, point.v_plan, point.tau, point.jammed)

    return PlanScene(
        file.name,
        built.analyzer,
        file.sweep.label(parameter) if file.sweep is not None else parameter,
        lambda s: file.plan(built, {**fixed, parameter: s}),
        s_range,
        file.description,
        plan_batch=plan_batch if parameter != CONFIGURATION and parameter not in file.model_parameters else None,
    )


def write_sweep_picture(
    file: SceneFile, parameter: str, s_values: np.ndarray, folder: Path, fixed: Mapping[str, float]
) -> Path | None:
    """``<scene>_sweep.png``: the jamming-matrix elements along the sweep (:mod:`jampin.plots.plan_plots`).

    Written for a plan parameter swept over an interval; a parameter that
    changes the model (μ, sizes) or a list of configurations gets no picture.
    """
    from jampin.plots.plan_plots import plot_jamming_matrix

    file.build(fixed)
    if parameter == CONFIGURATION or parameter in file.model_parameters or len(s_values) < 2:
        return None
    scene = plan_scene(file, parameter, fixed, (float(s_values[0]), float(s_values[-1])))
    mu = np.unique(scene.analyzer.mu)
    path = output_path(folder, file.name, "_sweep.png")
    title = f"{file.name}: X E_J M along {parameter}"  # mu per contact: on the axis label
    samples = min(max(len(s_values), 200), PICTURE_SAMPLES)
    plot_jamming_matrix(lambda _: scene, [float(mu[0])], path, samples=samples, title=title)
    return path


def write_scene_picture(
    file: SceneFile, built: BuiltScene, values: Mapping[str, float], folder: Path
) -> Path | None:
    """``<scene>.png``: a planar scene at its plan, drawn by :func:`jampin.plots.plan_plots.draw_planar_scene`."""
    from jampin.plots.plan_plots import draw_planar_scene

    if not built.analyzer.planar:
        print("no picture: jampin draws planar scenes only", file=sys.stderr)
        return None
    scene = PlanScene(
        file.name,
        built.analyzer,
        "s",
        lambda s: file.plan(built, values),
        (0.0, 1.0),
        file.description,
    )
    path = output_path(folder, file.name, ".png")
    swept = file.sweep.parameter if file.sweep is not None else None
    at = f" at {swept} = {values[swept]:.4g}" if swept in values else ""
    draw_planar_scene(scene, 0.0, path, title=f"{file.name}{at} (contacts only)")
    return path


def demo_pictures(folder: Path) -> list[Path]:
    """The main job's pictures: Figure 4 and a drawing for each planar scene, one per 3D scene."""
    from jampin.scenes.pictures import write_3d_scene_images, write_scene_images

    return write_scene_images(folder) + write_3d_scene_images(folder)
