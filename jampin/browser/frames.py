"""What the browser view shows at each position of its slider, computed before it is served.

A :class:`ViewFrames` holds, for N positions along a plan parameter or a
trajectory, the configuration, the verdict, the contact points, normals and
sliding directions, which contacts a failed stability condition names, and one
line of text per position. Everything is computed up front, through the
batched analysis (:meth:`jampin.JamAnalyzer.analyze_points`) wherever the
analyzer does not depend on the parameter, so that moving the slider only
looks up rows.

* :func:`scene_frames`: along a parameter (or the configuration list) of a scene file.
* :func:`frames_from_batch`: from configurations and their :class:`~jampin.analysis.batch.BatchResult`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import partial
from typing import TypeVar

import numpy as np

from jampin.analysis.analyzer import JamAnalyzer
from jampin.analysis.batch import BatchResult
from jampin.analysis.result import JamResult
from jampin.contacts.contact import Mode
from jampin.exceptions import InputError, JampinError, SceneFileError
from jampin.files.scene_build import BuiltScene
from jampin.files.scene_file import SceneFile
from jampin.files.scene_values import CONFIGURATION
from jampin.verdict import Verdict

#: Slider steps equal within this (relative) are evenly spaced.
EVEN_STEPS = 1e-6

T = TypeVar("T")


@dataclass(frozen=True)
class ViewFrames:
    """The view's data at N slider positions, for k contacts.

    Attributes:
        parameter: what the slider moves along (a parameter name, ``"configuration"``
            or ``"t [s]"``).
        values: the parameter value at each position, shape (N,).
        q: configurations, shape (N, nq).
        verdicts: verdict at each position, length N.
        points: contact points in the world [m], shape (N, k, 3).
        normals: unit contact normals in the world (force on body B), shape (N, k, 3).
        slides: unit sliding directions of B relative to A, shape (N, k, 3); zero
            rows for rolling contacts, NaN where the velocities are not determined.
        at_fault: contacts named by a failed stability condition, shape (N, k) bool.
        notes: one line per position: the verdict and why.
        contact_names, modes: per contact, length k.
        mu: friction coefficients, shape (k,) (those of the first position).
    """

    parameter: str
    values: np.ndarray
    q: np.ndarray
    verdicts: tuple[Verdict, ...]
    points: np.ndarray
    normals: np.ndarray
    slides: np.ndarray
    at_fault: np.ndarray
    notes: tuple[str, ...]
    contact_names: tuple[str, ...]
    modes: tuple[Mode, ...]
    mu: np.ndarray
    samples: tuple[tuple[BatchResult, int], ...] = field(repr=False, default=())

    def __len__(self) -> int:
        return len(self.values)

    def result(self, i: int) -> JamResult:
        """The full :class:`JamResult` at position ``i`` (built on demand)."""
        batch, row = self.samples[i]
        return batch.result(row)

    @property
    def even(self) -> bool:
        """Whether the values are increasing and evenly spaced (a slider can run over them)."""
        if len(self.values) < 2:
            return False
        steps = np.diff(self.values)
        return bool(steps[0] > 0.0 and np.allclose(steps, steps[0], rtol=EVEN_STEPS, atol=0.0))

    def position(self, slider_value: float) -> int:
        """The position a slider value stands for (a value when :attr:`even`, else a position)."""
        if not self.even:
            return int(np.clip(round(slider_value), 0, len(self) - 1))
        return int(np.argmin(np.abs(self.values - slider_value)))

    def slider_value(self, i: int) -> float:
        """The slider value of position ``i`` (the inverse of :meth:`position`)."""
        return float(self.values[i]) if self.even else i

    def changes(self) -> list[int]:
        """Positions whose verdict differs from the one before."""
        return [i for i in range(1, len(self)) if self.verdicts[i] is not self.verdicts[i - 1]]


def frames_from_batch(
    parameter: str,
    values: np.ndarray,
    q: np.ndarray,
    batch: BatchResult,
    analyzer: JamAnalyzer,
    rows: Sequence[int] | None = None,
) -> ViewFrames:
    """The frames of configurations ``q`` (N, nq): rows ``rows`` (default: all) of ``batch``.

    Contact points and normals come from ``analyzer`` (the batch's) and its own contact
    kinematics (:class:`jampin.contacts.kinematics.KinematicsPlan`), on a fresh ``pin.Data``.

    Raises:
        The error of a contact that cannot be located at some configuration
        (e.g. geometry contacts that came apart), with a note naming it.
    """
    rows = list(range(len(batch)) if rows is None else rows)
    model = analyzer.model
    q = np.asarray(q, dtype=float).reshape(len(rows), model.nq)
    kinematics = analyzer.kinematics_plan.evaluate(model, model.createData(), q)
    if kinematics.errors:
        i, (_, error) = min(kinematics.errors.items())
        error.add_note(f"at {parameter} = {float(values[i]):.9g}")
        raise error
    names = analyzer.contact_names
    at_fault = np.zeros((len(rows), len(names)), dtype=bool)
    notes = []
    for k, i in enumerate(rows):
        verdict, failure = batch.verdicts[i], batch.failure(i)
        if failure is not None:
            at_fault[k] = [name in failure.where for name in names]
        notes.append(note(verdict, failure.detail if failure else None, float(batch.margin[i]),
                          batch.solver_status[i]))
    return ViewFrames(
        parameter,
        np.asarray(values, dtype=float).ravel(),
        q,
        tuple(batch.verdicts[i] for i in rows),
        kinematics.points,
        kinematics.normals,
        np.array(batch.slip[rows], dtype=float),
        at_fault,
        tuple(notes),
        names,
        analyzer.modes,
        np.array(analyzer.mu, dtype=float),
        tuple((batch, i) for i in rows),
    )


def note(verdict: Verdict, failure: str | None, margin: float, status: object) -> str:
    """One line saying what the verdict at a position rests on."""
    if verdict is Verdict.IMPOSSIBLE:
        return "impossible: no sliding contact can stick (certificate checked)"
    if verdict is Verdict.POSSIBLE:
        return f"possible: the jamming inequalities hold with margin {margin:.3g}"
    if verdict is Verdict.UNDETERMINED:
        return f"undetermined: neither proof verified ({status})" if status else "undetermined"
    return f"not-stable: {failure}" if failure else "not-stable"


def concatenate(parts: Sequence[ViewFrames]) -> ViewFrames:
    """The frames of ``parts`` one after the other (same parameter).

    Raises:
        InputError: the parts have different contacts (e.g. trajectory phases
            analysed with other contacts); one view shows one set of contacts.
    """
    first = parts[0]
    for part in parts[1:]:
        if part.contact_names != first.contact_names:
            raise InputError(
                "frames", f"contacts {list(part.contact_names)} differ from {list(first.contact_names)}"
            )
    return ViewFrames(
        first.parameter,
        np.concatenate([p.values for p in parts]),
        np.concatenate([p.q for p in parts]),
        tuple(v for p in parts for v in p.verdicts),
        np.concatenate([p.points for p in parts]),
        np.concatenate([p.normals for p in parts]),
        np.concatenate([p.slides for p in parts]),
        np.concatenate([p.at_fault for p in parts]),
        tuple(n for p in parts for n in p.notes),
        first.contact_names,
        first.modes,
        first.mu,
        tuple(row for p in parts for row in p.samples),
    )


def scene_frames(
    file: SceneFile,
    parameter: str | None = None,
    values: Sequence[float] | np.ndarray | None = None,
    fixed: Mapping[str, float] | None = None,
) -> tuple[ViewFrames, BuiltScene]:
    """The frames of a scene file along ``parameter`` (default: its ``[sweep]``).

    Without ``parameter`` and without a ``[sweep]`` section the view has one
    position: the ``[plan]``. When the analyzer does not depend on
    ``parameter`` (a plan parameter, or the configuration list) all positions
    go through one batched analysis; otherwise (μ, a size) the scene is built
    again at every value.

    Args:
        file: the scene file.
        parameter: a parameter of the file or ``"configuration"``.
        values: the parameter values (default: the ``[sweep]`` values).
        fixed: values of the other parameters (default: the file's).

    Returns:
        The frames and the scene built at the first position (what is drawn).

    Raises:
        SceneFileError: an unknown parameter, or an error at some position
            (the message names the value).
    """
    fixed = file.values(fixed)
    if parameter is None and file.sweep is not None:
        parameter, values = file.sweep.parameter, file.sweep.values
    if parameter is None:
        built = file.build(fixed)
        return _batched(file, built, "plan", np.zeros(1), [file.plan(built, fixed)]), built
    if values is None:
        if file.sweep is None or file.sweep.parameter != parameter:
            raise SceneFileError(file.path, "sweep", f"give the values of {parameter!r} to view")
        values = file.sweep.values
    values = np.asarray(values, dtype=float).ravel()
    if len(values) == 0:
        raise SceneFileError(file.path, "sweep", f"no values of {parameter!r} to view")
    if parameter == CONFIGURATION:
        if file.sweep is None or file.sweep.parameter != CONFIGURATION:
            raise SceneFileError(file.path, "sweep.configurations", "the file has no list of configurations")
        built = file.build(fixed)
        points = [_at(file, parameter, s, partial(file.plan, built, fixed, round(s))) for s in values]
        return _batched(file, built, parameter, values, points), built
    if parameter not in fixed:
        raise SceneFileError(file.path, "parameters", "no such parameter to view", parameter, sorted(fixed))
    first = {**fixed, parameter: float(values[0])}
    built = file.build(first)
    if parameter not in file.model_parameters:
        points = [
            _at(file, parameter, s, partial(file.plan, built, {**fixed, parameter: float(s)}))
            for s in values
        ]
        return _batched(file, built, parameter, values, points), built
    parts = []
    for i, s in enumerate(values):
        at = {**fixed, parameter: float(s)}
        here = built if i == 0 else _at(file, parameter, s, partial(file.build, at))
        point = _at(file, parameter, s, partial(file.plan, here, at))
        parts.append(_batched(file, here, parameter, np.array([s]), [point]))
    return concatenate(parts), built


def _batched(
    file: SceneFile, built: BuiltScene, parameter: str, values: np.ndarray, points: Sequence
) -> ViewFrames:
    """Analyse plan ``points`` in one batch; errors become the file's, naming the value."""
    analyzer = built.analyzer
    try:
        batch = analyzer.analyze_points(points)
        return frames_from_batch(parameter, values, np.array([p.q for p in points]), batch, analyzer)
    except JampinError as error:
        notes = " ".join(getattr(error, "__notes__", []))
        raise SceneFileError(file.path, "plan", f"{error} {notes}".strip()) from None


def _at(file: SceneFile, parameter: str, s: float, make: Callable[[], T]) -> T:
    """``make()``, its scene-file errors saying at which value of ``parameter`` they arose."""
    try:
        return make()
    except SceneFileError as error:
        raise SceneFileError(error.file, error.key, f"at {parameter} = {s:.9g}: {error.message}") from None
