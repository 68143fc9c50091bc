"""The result of :func:`jampin.check_trajectory`: verdicts over time and their intervals."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from jampin.analysis.batch import BatchResult
from jampin.analysis.result import JamResult
from jampin.verdict import VERDICT_CODES, Verdict


@dataclass(frozen=True)
class Interval:
    """A stretch of the trajectory with one verdict at every point evaluated in it.

    Attributes:
        start, end: the first and last evaluated times with this verdict [s];
            the change to the neighbouring interval lies in the gap between
            this ``end`` and the next ``start`` (at most ``tol`` wide for a
            callable path, one sample step for samples).
        verdict: the verdict throughout.
    """

    start: float
    end: float
    verdict: Verdict

    def __str__(self) -> str:
        return f"[{self.start:.9g}, {self.end:.9g}] s: {self.verdict.value}"


@dataclass(frozen=True)
class TrajectoryReport:
    """The verdicts along a trajectory.

    Attributes:
        times: evaluated times [s], increasing, shape (N,) (the samples, or for
            a callable the grid and every bisection point).
        verdicts: verdict per time, length N.
        intervals: maximal runs of equal verdict, in time order.
        first_unsafe: earliest evaluated time whose verdict is not
            ``impossible`` [s]; None when jamming is impossible throughout.
        configurations: q per time, shape (N, nq).
        velocities: planned generalized velocity per time, from the path,
            shape (N, nv) [m/s, rad/s; free-flyer and planar body-local].
        phases: the phase index of each time, shape (N,).
        tol: time tolerance of refined changes [s] (callable paths), as asked;
            :attr:`resolution` is the width achieved.
        source: ``"samples"`` or ``"path"``.
        samples: per evaluated time, the batch that analysed it and its row in that batch.
    """

    times: np.ndarray
    verdicts: tuple[Verdict, ...]
    intervals: tuple[Interval, ...]
    first_unsafe: float | None
    configurations: np.ndarray = field(repr=False)
    velocities: np.ndarray = field(repr=False)
    phases: np.ndarray = field(repr=False)
    tol: float
    source: str
    samples: tuple[tuple[BatchResult, int], ...] = field(repr=False)  # per sample: its batch and row

    @cached_property
    def results(self) -> tuple[JamResult, ...]:
        """The :class:`JamResult` at each time (built on first access)."""
        return tuple(batch.result(i) for batch, i in self.samples)

    @property
    def resolution(self) -> float:
        """Widest gap [s] between neighbouring evaluated times with different verdicts in the
        same phase (0.0 if there is none): at most ``tol`` for a callable path, unless the float
        resolution at those times is coarser (then one float spacing, e.g. 2.4e-7 s at
        t = 1.7e9); for samples, the widest sample step across a change."""
        codes = np.array([batch.verdict[i] for batch, i in self.samples])
        change = (codes[1:] != codes[:-1]) & (self.phases[1:] == self.phases[:-1])
        return float(np.diff(self.times)[change].max()) if change.any() else 0.0

    @property
    def margins(self) -> np.ndarray:
        """Jam margin per time, shape (N,) (NaN where it does not apply)."""
        return np.array([batch.margin[i] for batch, i in self.samples])

    @property
    def failed_conditions(self) -> np.ndarray:
        """First-order stability condition that failed per time (0: none), shape (N,)."""
        return np.array([batch.failed[i] for batch, i in self.samples], dtype=int)

    def jammed_joints(self) -> tuple[tuple[tuple[str, ...], dict[str, str]], ...]:
        """Per time: E_J by label, and the position-controlled coordinates left out with their
        reasons (:attr:`jampin.JamResult.left_out`)."""
        return tuple(batch.jammed_joints(i) for batch, i in self.samples)

    def matrix_entries(self) -> dict[str, np.ndarray]:
        """Every entry of ``X E_J M`` over time, by ``"row/column"`` label, each shape (N,).

        NaN where the entry does not exist at a time (the joint is not jammed
        there, or conditions 1 or 2 failed).
        """
        entries: dict[str, np.ndarray] = {}
        for k, (batch, i) in enumerate(self.samples):
            matrix = batch.jamming_matrix(i)
            if matrix is None:
                continue
            for r, row in enumerate(matrix.rows):
                for c, column in enumerate(matrix.columns):
                    label = f"{row}/{column}"
                    if label not in entries:
                        entries[label] = np.full(len(self.samples), np.nan)
                    entries[label][k] = matrix.values[r, c]
        return entries

    def explain(self) -> str:
        """A few readable lines: the intervals, and why the first unsafe point is unsafe."""
        kind = "samples" if self.source == "samples" else f"points (changes refined to {self.tol:.2g} s)"
        if self.source != "samples" and self.resolution > self.tol:
            kind = f"points (changes refined to {self.resolution:.2g} s, the float resolution there; tol {self.tol:.2g} s)"
        lines = [f"trajectory: {len(self.times)} {kind} over [{self.times[0]:.9g}, {self.times[-1]:.9g}] s"]
        lines += [f"  {interval}" for interval in self.intervals]
        if self.first_unsafe is None:
            lines.append("jamming is impossible at every evaluated point")
            return "\n".join(lines)
        i = int(np.searchsorted(self.times, self.first_unsafe))
        before = f" (after t = {self.times[i - 1]:.9g} s)" if i > 0 else ""
        lines.append(f"first unsafe at t = {self.first_unsafe:.9g} s{before}:")
        lines += ["  " + line for line in self.results[i].explain().splitlines()]
        return "\n".join(lines)


def trajectory_report(
    t: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    phase: np.ndarray,
    rows: list[tuple[BatchResult, int]],
    tol: float,
    source: str,
) -> TrajectoryReport:
    """The report of points sorted by time: each point's (batch, row), its phase, q and v."""
    verdicts = tuple(VERDICT_CODES[int(batch.verdict[i])] for batch, i in rows)
    intervals: list[Interval] = []
    start = 0
    for k in range(1, len(t) + 1):
        if k == len(t) or verdicts[k] is not verdicts[start]:
            intervals.append(Interval(float(t[start]), float(t[k - 1]), verdicts[start]))
            start = k
    unsafe = next((float(t[k]) for k, verdict in enumerate(verdicts) if verdict is not Verdict.IMPOSSIBLE), None)
    return TrajectoryReport(
        t, verdicts, tuple(intervals), unsafe, q, v, phase, tol, source, tuple(rows)
    )
