"""Sweeps: analyse a plan at many values of its parameter, into plain arrays.

Chunks of values are analysed here or on any :class:`concurrent.futures.Executor`
(:mod:`jampin.plan.executor`); the chunks' arrays (:mod:`jampin.plan.sweep_parts`) are
assembled in order, in memory or streamed into ``.npy`` files.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from functools import cached_property, partial
from pathlib import Path

import numpy as np

from jampin.analysis.result import JamResult
from jampin.plan.executor import map_chunks
from jampin.plan.sweep_parts import (
    Assembly,
    Layout,
    SweepBlock,
    SweepPart,
    part_of_batch,
    part_of_results,
)
from jampin.verdict import VERDICT_CODES, Verdict


@dataclass(frozen=True)
class Sweep:
    """Results along a plan, as arrays indexed by the sweep position.

    Attributes:
        s: parameter values, shape (N,).
        verdicts: verdict per value, length N.
        margins: jam margin per value, shape (N,) (NaN where not applicable).
        intensities: contact intensities c_A [N], shape (N, m); NaN rows where
            conditions 1 or 2 failed.
        intensity_labels: labels of the columns of ``intensities``.
        position_efforts: τ_II [N or N·m], shape (N, n_II); NaN where unknown.
        jamming_matrices: ``X E_J M``, shape (N, rows, columns); NaN where not
            computed (rows and columns follow the first result that has one).
        matrix_rows, matrix_columns: labels of the jamming-matrix entries.
        failed_condition: first-order stability condition that failed (1–3), 0 if none, shape (N,).
        statics_condition: condition number of Φ_I, shape (N,).
        seconds: wall-clock time of the sweep [s].
    """

    s: np.ndarray
    verdicts: tuple[Verdict, ...]
    margins: np.ndarray
    intensities: np.ndarray
    intensity_labels: tuple[str, ...]
    position_efforts: np.ndarray
    jamming_matrices: np.ndarray
    matrix_rows: tuple[str, ...]
    matrix_columns: tuple[str, ...]
    failed_condition: np.ndarray
    statics_condition: np.ndarray
    seconds: float

    def layout(self) -> Layout:
        """The columns of this sweep's blocks (:class:`jampin.plan.sweep_parts.Layout`)."""
        layout = Layout()
        layout.intensity_labels, layout.n_efforts = self.intensity_labels, self.position_efforts.shape[1]
        layout.rows, layout.columns = self.matrix_rows, self.matrix_columns
        return layout

    def blocks(self, size: int) -> Iterator[SweepBlock]:
        """The samples as blocks of ``size`` (the last may be shorter)."""
        for first in range(0, len(self.s), max(int(size), 1)):
            part = slice(first, first + size)
            yield SweepBlock(
                first, self.s[part], self.verdict_codes[part], self.margins[part],
                self.failed_condition[part], self.statics_condition[part], self.intensities[part],
                self.position_efforts[part], self.jamming_matrices[part],
            )

    @cached_property
    def verdict_codes(self) -> np.ndarray:
        """Verdicts as integers, index into ``tuple(Verdict)``, shape (N,) (made once)."""
        index = {verdict: k for k, verdict in enumerate(VERDICT_CODES)}
        codes = np.fromiter(map(index.__getitem__, self.verdicts), dtype=int, count=len(self.verdicts))
        codes.flags.writeable = False
        return codes

    def changes(self) -> list[tuple[float, float, Verdict, Verdict]]:
        """Consecutive sample pairs ``(s_i, s_{i+1}, verdict_i, verdict_{i+1})`` where the verdict changes."""
        codes = self.verdict_codes
        return [
            (float(self.s[i]), float(self.s[i + 1]), self.verdicts[i], self.verdicts[i + 1])
            for i in np.flatnonzero(codes[1:] != codes[:-1]).tolist()
        ]

    @classmethod
    def load(cls, folder: str | Path) -> Sweep:
        """A sweep streamed to ``folder`` by ``sweep(..., out=folder)`` (arrays memory-mapped)."""
        return Assembly.load(Path(folder), cls)


def sweep(
    analyze: Callable[[float], JamResult],
    s_values: Sequence[float] | np.ndarray,
    progress: bool | None = None,
    chunk: int = 4096,
    executor: Executor | None = None,
    out: str | Path | None = None,
) -> Sweep:
    """Analyse ``analyze(s)`` for every ``s`` in ``s_values`` and collect arrays.

    When ``analyze`` is a scene (anything with ``analyze_batch(s_values)``, such
    as :class:`jampin.plan.plan_point.PlanScene` or :class:`jampin.SceneRecipe`) or such
    a scene's bound ``analyze`` method, the sweep runs batched: ``chunk`` values
    at a time through :meth:`jampin.JamAnalyzer.analyze_batch` (Pinocchio per
    configuration, the linear algebra stacked). Any other callable is called
    once per value. Both give the same arrays.

    With an ``executor`` the chunks run on its workers and come back in order;
    the work must pickle, so give a :class:`jampin.SceneRecipe` (the scene is
    rebuilt in each worker) or a picklable callable. The result is identical to
    the serial one (see :mod:`jampin.plan.executor` for what happens when a worker dies).

    Args:
        analyze: returns a :class:`JamResult` for a parameter value, e.g.
            ``scene.analyze``; or a scene.
        s_values: parameter values, shape (N,).
        progress: show a progress bar with rate and time left (default: when
            stderr is a terminal).
        chunk: configurations per batch [-] (for a per-value callable, at most
            this many, and at least 100 chunks when there are enough values).
        executor: where to analyse the chunks (None: in this process).
        out: a folder to stream the arrays into as each chunk arrives (``.npy``
            files, read back with :meth:`Sweep.load`); the returned sweep's
            arrays are then memory-mapped from it. None keeps them in memory.
    """
    start = time.perf_counter()
    s = np.asarray(s_values, dtype=float).ravel()
    scene = batched_scene(analyze)
    if scene is not None:
        work, size = partial(analyze_part, scene), max(int(chunk), 1)
    else:
        work = partial(call_part, analyze)
        size = max(1, min(int(chunk), math.ceil(len(s) / 100)))
    assembly = Assembly(s, None if out is None else Path(out))
    try:
        pieces = chunked(s, size)
        for first, part in zip(range(0, len(s), size), map_chunks(executor, work, pieces, progress=progress)):
            assembly.add(first, part)
    except BaseException:
        assembly.discard()
        raise
    return assembly.finish(Sweep, time.perf_counter() - start)


def chunked(s: np.ndarray, size: int) -> list[np.ndarray]:
    """``s`` cut into consecutive pieces of ``size`` values (the last may be shorter)."""
    return [s[first : first + size] for first in range(0, len(s), max(int(size), 1))]


def analyze_part(scene: object, s: np.ndarray) -> SweepPart:
    """The arrays of ``scene.analyze_batch(s)`` (picklable; runs in a worker)."""
    return part_of_batch(scene.analyze_batch(s))


def analyze_values(analyze: Callable[[float], JamResult], s: np.ndarray) -> list[JamResult]:
    """``analyze(s_i)`` for each value (picklable if ``analyze`` is; runs in a worker)."""
    return [analyze(float(value)) for value in s]


def call_part(analyze: Callable[[float], JamResult], s: np.ndarray) -> SweepPart:
    """The arrays of ``analyze(s_i)`` for each value (picklable if ``analyze`` is)."""
    return part_of_results(analyze_values(analyze, s))


def batched_scene(analyze: object) -> object | None:
    """The scene behind ``analyze`` if it can be analysed in batches, else None."""
    if callable(getattr(analyze, "analyze_batch", None)):
        return analyze
    owner = getattr(analyze, "__self__", None)
    if getattr(analyze, "__name__", None) == "analyze" and callable(getattr(owner, "analyze_batch", None)):
        return owner
    return None


def sweep_chunks(scene: object, s_values: Sequence[float] | np.ndarray, chunk: int = 4096):
    """Yield ``(start, BatchResult)`` for consecutive chunks of ``s_values``.

    For sweeps too long to keep: memory stays that of one chunk whatever the
    number of values. ``scene`` has ``analyze_batch(s_values)``.
    """
    s = np.asarray(s_values, dtype=float).ravel()
    for first in range(0, len(s), max(int(chunk), 1)):
        yield first, scene.analyze_batch(s[first : first + chunk])


def collect(s: np.ndarray, results: Sequence[JamResult], seconds: float) -> Sweep:
    """Arrange per-configuration results into a :class:`Sweep`."""
    assembly = Assembly(np.asarray(s, dtype=float))
    if len(results):
        assembly.add(0, part_of_results(results))
    return assembly.finish(Sweep, seconds)
