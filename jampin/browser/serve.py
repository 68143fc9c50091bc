"""``jampin.view(SCENE)``: a scene file's frames, then a :class:`~jampin.browser.viewer.Viewer` serving them."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from jampin.browser.frames import scene_frames
from jampin.browser.scene import view_geometry
from jampin.browser.viewer import Viewer, check_options, viser_modules
from jampin.exceptions import InputError
from jampin.files.scene_file import SceneFile, load, resolve


def view(
    scene: str | Path | SceneFile,
    *,
    parameter: str | None = None,
    values: Sequence[float] | np.ndarray | None = None,
    fixed: Mapping[str, float] | None = None,
    trajectory: str | Path | None = None,
    port: int = 0,
    fps: float = 10.0,
    lighting: str = "plain",
) -> Viewer:
    """Serve a scene file in the browser, with a slider along its plan; returns at once.

    The slider runs along ``parameter`` (default: the file's ``[sweep]``; without
    one, the view shows the ``[plan]`` alone), or along the samples of a
    ``trajectory`` file (CSV or .npz of t and q, analysed by
    :func:`jampin.check_trajectory` with the ``[plan]``'s ``tau`` and ``jammed``).
    Open :attr:`Viewer.url` (it holds the session's token; other web pages and
    addresses are refused, see :mod:`jampin.browser.guard`);
    :meth:`Viewer.wait` serves until Ctrl-C, :meth:`Viewer.close` stops.

    Args:
        scene: a scene file path, a bundled scene name, or a loaded :class:`SceneFile`.
        parameter: a parameter of the file, or ``"configuration"`` for its list.
        values: the parameter's values (default: the file's ``[sweep]`` values).
        fixed: the other parameters' values (default: the file's).
        trajectory: a trajectory file, instead of ``parameter``.
        port: TCP port on 127.0.0.1 (0, the default: any free port; a busy port: the next free one).
        fps: positions per second when playing.
        lighting: ``"plain"`` or ``"environment"`` (see :class:`Viewer`).

    Raises:
        SceneFileError: the file or a parameter is wrong, or the analysis fails at a position.
        InputError: a port outside 0..65535, fps not positive, an unknown lighting,
            both a trajectory and a parameter, or the analysis fails along the trajectory.
        TrajectoryFileError: the trajectory file cannot be read or does not fit the model.
        ViewerUnavailableError: viser is not installed.
    """
    check_options(port, fps, lighting)
    viser_modules()
    if trajectory is not None and (parameter is not None or values is not None):
        raise InputError("trajectory", "give a trajectory or a parameter to view along, not both")
    file = scene if isinstance(scene, SceneFile) else load(resolve(scene))
    if trajectory is not None:
        from jampin.browser.trajectory import trajectory_frames

        frames, built = trajectory_frames(file, trajectory, fixed)
    else:
        frames, built = scene_frames(file, parameter, values, fixed)
    return Viewer(
        frames, built.analyzer.model, view_geometry(file, built), file.name,
        built.analyzer.plane, port, fps, lighting,
    )
