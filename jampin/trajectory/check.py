"""Trajectories in, verdict intervals out: :func:`check_trajectory`.

A planner's trajectory is a path ``q(t)``, given as samples at strictly
increasing times or as a callable. The planned velocities of the
position-controlled joints are the path's own: its geometric direction (so any
retiming of the same samples gets the same verdicts, and the rest at either end
of a rest-to-rest trajectory gets the path's one-sided direction, not the
rounding noise of a vanishing derivative) times its speed
(:mod:`jampin.trajectory.path`), or the planner's ``velocities`` when given;
a joint that stands still at a point is not jammed there. Every point is analysed through
:meth:`jampin.JamAnalyzer.analyze_batch` (Pinocchio per configuration, the
rest stacked), phase by phase, so that roles, efforts and the jammed joints
may change along the plan (:class:`Phase`).

For samples the verdict is known at the samples only: a change of verdict
lies between the two neighbouring samples that bracket it. For a callable
path a grid is evaluated first, then every neighbouring pair with different
verdicts is bisected, all pairs in one batch per step, until it is at most
``tol`` wide or its two times are neighbouring floats (a ``tol`` below the
float resolution at ``|t|``, e.g. 1e-9 s on Unix timestamps, where floats are
2.4e-7 s apart, is met by that resolution; :attr:`TrajectoryReport.resolution`
is the width achieved). A change that happens and reverts between two grid points goes
unseen; pass a finer grid through ``times`` where that matters.

With an ``executor`` the batches of the samples (or of a callable's grid) go
to its workers in chunks (:mod:`jampin.trajectory.batches`); configurations
and velocities are computed here, and a callable's bisection steps, one small
batch each, run here too.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, replace

import numpy as np

from jampin.analysis.analyzer import JamAnalyzer
from jampin.analysis.batch import BatchResult
from jampin.exceptions import InputError
from jampin.tolerances import BISECTION, beside, bisection_tol, bracket_open, midpoint
from jampin.trajectory.attachments import Attachment, with_attachments
from jampin.trajectory.batches import AnalyzerSource, Chunk, Efforts, analyze_chunks, analyzer_of
from jampin.trajectory.path import (
    Path,
    configuration_samples,
    difference_step,
    path_velocities,
    sample_times,
    sample_velocities,
    velocity_samples,
)
from jampin.trajectory.report import Interval, TrajectoryReport, trajectory_report

__all__ = ["Interval", "Phase", "TrajectoryReport", "check_trajectory"]

DEFAULT_GRID = 101  # evaluation points of a callable path when no times are given
MAX_EVALUATIONS = 100_000
HELD = 1e-12  # a coordinate slower than this fraction of the plan's fastest one stands still


@dataclass(frozen=True)
class Phase:
    """A part of the plan with its own analysis settings, from ``t_start`` to the next phase.

    Attributes:
        t_start: time the phase begins [s].
        analyzer: the analyzer of this phase (its roles and contacts), or a
            :class:`jampin.SceneRecipe` building it; None: the analyzer passed to
            :func:`check_trajectory`. Its model must have the same joints as that analyzer's.
        tau: efforts of the passive and effort-controlled joints [N, N·m], as
            for :meth:`JamAnalyzer.analyze_batch`; None: ``check_trajectory``'s ``tau``.
        jammed: names of the position-controlled joints that may jam; None:
            ``check_trajectory``'s ``jammed``.
    """

    t_start: float
    analyzer: AnalyzerSource | None = None
    tau: Efforts | None = None
    jammed: Sequence[str] | None = None


def check_trajectory(
    analyzer: AnalyzerSource,
    trajectory: np.ndarray | Mapping[str, object] | Path,
    *,
    times: Sequence[float] | np.ndarray | None = None,
    t_range: tuple[float, float] | None = None,
    tau: Efforts | None = None,
    jammed: Sequence[str] | str | None = None,
    phases: Sequence[Phase] | None = None,
    tol: float = BISECTION,
    executor: Executor | None = None,
    chunk: int = 4096,
    moving: float | None = None,
    attachments: Sequence[Attachment] | None = None,
    q0: Sequence[float] | np.ndarray | None = None,
    velocities: np.ndarray | Mapping[str, object] | None = None,
) -> TrajectoryReport:
    """Whether jamming is impossible along a planned trajectory, as verdict intervals.

    With an ``executor`` the points' batches run on its workers, ``chunk``
    points at a time, and come back in order; the report is identical to the
    serial one. Every analyzer must then be a :class:`jampin.SceneRecipe` (a
    module-level builder and its arguments), built once per worker; the
    configurations and velocities are computed here, and so are a callable
    path's bisection steps.

    Args:
        analyzer: the analyzer (model, contacts, roles) of the plan, or a
            :class:`jampin.SceneRecipe` whose builder returns one or a scene
            holding one as ``.analyzer`` (such as :class:`jampin.plan.plan_point.PlanScene`).
        trajectory: configurations, shape (T, nq) in Pinocchio's order or a
            mapping from joint name to samples, with ``times``; or a callable
            ``t -> q`` (shape (nq,)) with ``t_range``.
        times: sample times [s], strictly increasing, uneven spacing allowed;
            for a callable, the initial evaluation grid inside ``t_range``
            (default 101 equally spaced times).
        t_range: ``(t0, t1)`` [s] of a callable path.
        tau: efforts of the passive and effort-controlled joints [N, N·m], constant
            (numbers by joint name, or shape (n_I,) in group-I order; default 0);
            efforts that change along the plan are phases.
        jammed: the position-controlled joints that may jam: a list of names,
            or a policy (``"moving"``, the default, or ``"each"``; see
            :meth:`JamAnalyzer.analyze`). At a point where one of them stands
            still, or no conversion force loads it, it is not jammed there, and
            the report says so per point (``jammed_joints()``, the CSV).
        phases: optional phases with their own analyzer, efforts or jammed
            joints; the first must start at or before the trajectory's start.
        tol: width [s] to which each change of verdict of a callable path is refined,
            or the float resolution at the change's time where that is coarser (module
            docstring); a finite positive number (not a bool).
        executor: where to analyse the points: None here, or any
            :class:`concurrent.futures.Executor` or ``distributed.Client``
            (see :mod:`jampin.plan.executor`).
        chunk: points per batch [-] (the same with or without an executor).
        moving: ``Tolerances.moving`` for this trajectory (default: each
            analyzer's own): a joint whose speed at the contacts is at most this
            fraction of the fastest joint's stands still (docs/theory.md §4).
        attachments: workpiece joints riding on a frame (:class:`jampin.Attachment`), filled
            at every point from that frame; the trajectory (by name) leaves them out.
        q0: a full configuration (nq,) giving every joint a by-name trajectory leaves out.
        velocities: the planner's own velocities at the samples [m/s, rad/s], shape
            (T, nv) or a mapping from joint name to velocities (like the trajectory's);
            used instead of the path's (only their direction at each sample matters).
            A sample whose given velocity is exactly zero in every coordinate (rest)
            takes the path's velocity there. Samples only.

    Returns:
        A :class:`TrajectoryReport`.

    Raises:
        InputError: malformed trajectory, times, range, phases, tolerance or
            chunk, an executor with an analyzer that is no recipe, or a point
            where no position-controlled joint moves (the error names the time).
        The analyzer's errors (e.g. :class:`jampin.exceptions.NoSlipError`), with a note
        naming the time.
    """
    tol = bisection_tol(tol)
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise InputError("chunk", f"must be a positive integer, got {chunk!r}")
    own = analyzer_of(analyzer, "analyzer")
    if moving is not None:
        replace(own.tolerances, moving=moving)  # refuses a value outside the safe range, naming it
    model = own.model
    trajectory = with_attachments(model, trajectory, attachments, q0)  # jampin.trajectory.attachments
    if callable(trajectory):
        if velocities is not None:
            raise InputError("velocities", "only sampled configurations take velocities; a callable's come from the path")
        if t_range is None:
            raise InputError("t_range", "a callable trajectory needs t_range=(t0, t1)")
        lo, hi = _time_range(t_range)
        grid = np.linspace(lo, hi, DEFAULT_GRID) if times is None else sample_times(times, len(times))
        if grid[0] < lo or grid[-1] > hi:
            raise InputError("times", f"the evaluation grid must lie inside t_range = ({lo!r}, {hi!r})")
        plan = _Plan(analyzer, phases, tau, jammed, lo, hi, chunk, moving)
        step = difference_step((lo, hi), tol)
        grid = np.union1d(grid, plan.edges(tol))
        return _refine(plan, trajectory, grid, (lo, hi), step, tol, executor)
    if t_range is not None:
        raise InputError("t_range", "only a callable trajectory takes t_range; samples take times")
    if times is None:
        raise InputError("times", "sampled configurations need their times")
    q = configuration_samples(model, trajectory)
    t = sample_times(times, len(q))
    plan = _Plan(analyzer, phases, tau, jammed, float(t[0]), float(t[-1]), chunk, moving)
    v = sample_velocities(model, t, q)
    if velocities is not None:
        given = velocity_samples(model, velocities, t)
        rest = np.all(given == 0.0, axis=1)  # at rest the direction is the path's
        v = np.where(rest[:, None], v, given)
    phase = plan.phase_of(t)
    rows = plan.analyze(t, q, v, phase, executor)
    return trajectory_report(t, q, v, phase, rows, tol, "samples")


class _Plan:
    """The phases of a trajectory, resolved: one (analyzer, tau, jammed) per phase, and
    the analyzer's source (itself or its recipe)."""

    def __init__(
        self,
        source: AnalyzerSource,
        phases: Sequence[Phase] | None,
        tau: Efforts | None,
        jammed: Sequence[str] | str | None,
        lo: float,
        hi: float,
        chunk: int,
        moving: float | None = None,
    ) -> None:
        phases = [Phase(lo)] if not phases else list(phases)
        starts = [float(p.t_start) for p in phases]
        if not all(math.isfinite(s) for s in starts) or any(b <= a for a, b in zip(starts, starts[1:])):
            raise InputError("phases", f"t_start must be finite and strictly increasing, got {starts}")
        if starts[0] > lo:
            raise InputError("phases", f"the first phase starts at t = {starts[0]!r}, after the trajectory (t = {lo!r})")
        self.starts = np.array(starts)
        self.settings = []
        self.sources: list[AnalyzerSource] = []
        self.keys: list[str] = []
        analyzer = analyzer_of(source, "analyzer")
        for k, p in enumerate(phases):
            key = "analyzer" if p.analyzer is None else f"phases[{k}].analyzer"
            self.sources.append(source if p.analyzer is None else p.analyzer)
            self.keys.append(key)
            own = analyzer_of(self.sources[-1], key)
            if own is not analyzer and list(own.model.names) != list(analyzer.model.names):
                raise InputError(f"phases[{k}].analyzer", "its model has other joints than the trajectory's analyzer")
            efforts = tau if p.tau is None else p.tau
            if _varying(own, efforts):
                raise InputError(
                    f"phases[{k}].tau" if p.tau is not None else "tau",
                    "efforts are constant within a phase (numbers by joint name, or shape (n_I,)); "
                    "give efforts that change along the plan as phases",
                )
            self.settings.append((own, efforts, jammed if p.jammed is None else p.jammed))
        self.lo, self.hi, self.chunk, self.moving = lo, hi, chunk, moving

    def edges(self, tol: float) -> np.ndarray:
        """Times where each inner phase begins, and its predecessor's last point ``tol/2`` before
        (the float just before, where ``tol/2`` is below the resolution there)."""
        inner = self.starts[(self.starts > self.lo) & (self.starts < self.hi)]
        before = beside(inner, tol / 2.0)[0]
        return np.concatenate([inner, before[before > self.lo]])

    def phase_of(self, t: np.ndarray) -> np.ndarray:
        """Phase index of each time, shape (len(t),)."""
        return np.searchsorted(self.starts, t, side="right") - 1

    def analyze(
        self, t: np.ndarray, q: np.ndarray, v: np.ndarray, phase: np.ndarray, executor: Executor | None = None
    ) -> list[tuple[BatchResult, int]]:
        """Analyse every point in batches (per phase, at most ``chunk`` points each), here or on
        ``executor``; (batch, row) per point."""
        chunks: list[Chunk] = []
        points: list[np.ndarray | slice] = []
        for k in [0] if len(self.settings) == 1 else np.unique(phase).tolist():
            analyzer, tau, jammed = self.settings[k]
            if len(self.settings) == 1:  # one phase: every point, in order (views, no gathers)
                members, times, v_two = np.arange(len(t)), t, v[:, analyzer.partition.group_two]
            else:
                members = np.flatnonzero(phase == k)
                times, v_two = t[members], v[members][:, analyzer.partition.group_two]
            names = _jammed_key(analyzer, times, v_two, jammed)
            for first in range(0, len(members), self.chunk):
                part = slice(first, first + self.chunk)
                picked = part if len(self.settings) == 1 else members[part]
                chunks.append(Chunk(k, t[picked], q[picked], v_two[part], tau, names, self.moving))
                points.append(members[part])
        if len(chunks) == 1:  # the usual case: one batch, its rows in time order
            batch, = analyze_chunks(self.sources, self.keys, chunks, executor)
            return list(zip(itertools.repeat(batch, len(t)), range(len(t))))
        rows: list[tuple[BatchResult, int] | None] = [None] * len(t)
        for picked, batch in zip(points, analyze_chunks(self.sources, self.keys, chunks, executor)):
            for row, i in enumerate(picked.tolist()):
                rows[i] = (batch, row)
        return rows


def _varying(analyzer: JamAnalyzer, efforts: Efforts | None) -> bool:
    """True if ``efforts`` has a value per point (shape (B, ...)) rather than one per coordinate."""
    if efforts is None:
        return False
    if not isinstance(efforts, Mapping):
        return np.ndim(efforts) > 1
    model = analyzer.model
    return any(
        np.ndim(value) > 1 or (np.ndim(value) == 1 and name in model.names and model.joints[model.getJointId(name)].nv == 1)
        for name, value in efforts.items()
    )


def _jammed_key(
    analyzer: JamAnalyzer, t: np.ndarray, v_two: np.ndarray, jammed: Sequence[str] | str | None
) -> tuple[str, ...] | str | None:
    """The phase's jammed joints for its chunks (names, a policy, or None: the moving ones),
    checked at every time ``t`` (the analyzer leaves out, point by point, the named joints
    that stand still)."""
    speed = np.abs(v_two)
    moving = speed > HELD * speed.max(axis=1, keepdims=True)
    idle = ~moving.any(axis=1)
    if idle.any():
        raise InputError(
            "trajectory",
            f"at t = {float(t[int(np.argmax(idle))])!r} s no position-controlled joint moves, so nothing can "
            "jam and no sliding contact slips; start the trajectory after the rest or split it into phases",
        )
    _, named = analyzer.policy_of(jammed)  # refuses an unknown policy or joint name
    if named is None:
        return jammed
    stopped = ~(moving & named).any(axis=1)
    if stopped.any():
        raise InputError("jammed", f"at t = {float(t[int(np.argmax(stopped))])!r} s none of the jammed joints {list(jammed)} moves")
    return tuple(jammed)


def _time_range(t_range: object) -> tuple[float, float]:
    try:
        lo, hi = (float(x) for x in t_range)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        raise InputError("t_range", f"expected (t0, t1) in seconds, got {t_range!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError("t_range", f"need finite t0 < t1, got ({lo!r}, {hi!r})")
    return lo, hi


def _refine(
    plan: _Plan,
    path: Callable,
    grid: np.ndarray,
    t_range: tuple[float, float],
    step: float,
    tol: float,
    executor: Executor | None,
) -> TrajectoryReport:
    """Evaluate ``grid`` (on ``executor``), then bisect every change of verdict within a phase
    to ``tol`` or the float resolution (here: one small batch per step)."""
    model = plan.settings[0][0].model
    t = grid
    q, v = path_velocities(model, path, t, t_range, step)
    phase = plan.phase_of(t)
    rows = plan.analyze(t, q, v, phase, executor)
    while True:
        order = np.argsort(t, kind="stable")
        t, q, v, phase = t[order], q[order], v[order], phase[order]
        rows = [rows[i] for i in order.tolist()]
        codes = np.array([batch.verdict[i] for batch, i in rows])
        split = (codes[1:] != codes[:-1]) & (phase[1:] == phase[:-1]) & bracket_open(t[:-1], t[1:], tol)
        if not split.any():
            break
        if len(t) > MAX_EVALUATIONS:
            raise InputError("trajectory", f"more than {MAX_EVALUATIONS} evaluations needed to refine its changes")
        left = np.flatnonzero(split)
        middle = midpoint(t[left], t[left + 1])
        q_new, v_new = path_velocities(model, path, middle, t_range, step)
        phase_new = phase[left]
        rows += plan.analyze(middle, q_new, v_new, phase_new)
        t = np.concatenate([t, middle])
        q, v, phase = np.concatenate([q, q_new]), np.concatenate([v, v_new]), np.concatenate([phase, phase_new])
    return trajectory_report(t, q, v, phase, rows, tol, "path")
