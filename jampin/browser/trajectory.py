"""The browser view along a planner's trajectory: frames from :func:`jampin.check_trajectory`.

The trajectory file (CSV or NPZ, :mod:`jampin.files.trajectory_files`) gives the
samples; the scene file the model, contacts, roles and the plan's ``tau`` and
``jammed`` (as for ``jampin trajectory``). The verdicts are those of
:func:`jampin.check_trajectory` (its batched analysis, velocities from the
samples); the slider runs over the sample times.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from jampin.analysis.analyzer import JamAnalyzer
from jampin.browser.frames import ViewFrames, concatenate, frames_from_batch
from jampin.exceptions import InputError, JampinError
from jampin.files.scene_build import BuiltScene
from jampin.files.scene_file import SceneFile
from jampin.files.trajectory_files import read_trajectory
from jampin.trajectory.check import check_trajectory
from jampin.trajectory.report import TrajectoryReport

TIME = "t [s]"


def trajectory_frames(
    file: SceneFile, path: str | Path, fixed: Mapping[str, float] | None = None
) -> tuple[ViewFrames, BuiltScene]:
    """The frames of the trajectory in ``path`` on the scene of ``file``, one per sample.

    Raises:
        TrajectoryFileError: the file cannot be read or does not fit the model.
        InputError: the analysis fails at a sample (the message names the file and
            the time).
    """
    values = file.values(fixed)
    built = file.build(values)
    _, tau, jammed = file.trajectory_plan(built, values)
    times, q = read_trajectory(path, built.analyzer.model)
    try:
        report = check_trajectory(built.analyzer, q, times=times, tau=tau, jammed=jammed)
    except JampinError as error:
        notes = " ".join(getattr(error, "__notes__", []))
        raise InputError(str(path), f"{error} {notes}".strip()) from None
    return report_frames(report, built.analyzer), built


def report_frames(report: TrajectoryReport, analyzer: JamAnalyzer) -> ViewFrames:
    """The frames of a :class:`~jampin.trajectory.report.TrajectoryReport`, one per time.

    Its rows come in runs analysed in one batch each; every run gives its frames
    from that batch's arrays, without rebuilding results.
    """
    rows = report.samples
    parts, start = [], 0
    while start < len(rows):
        batch, stop = rows[start][0], start
        while stop < len(rows) and rows[stop][0] is batch:
            stop += 1
        part = slice(start, stop)
        parts.append(
            frames_from_batch(
                TIME, report.times[part], report.configurations[part], batch, analyzer,
                [i for _, i in rows[part]],
            )
        )
        start = stop
    return concatenate(parts)
