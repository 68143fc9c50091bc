"""Sweeps: analyse a plan at many values of its parameter, into plain arrays."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .result import JamResult
from .verdict import Verdict

VERDICTS = tuple(Verdict)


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

    @property
    def verdict_codes(self) -> np.ndarray:
        """Verdicts as integers, index into ``tuple(Verdict)``, shape (N,)."""
        return np.array([VERDICTS.index(v) for v in self.verdicts], dtype=int)

    def changes(self) -> list[tuple[float, float, Verdict, Verdict]]:
        """Consecutive sample pairs ``(s_i, s_{i+1}, verdict_i, verdict_{i+1})`` where the verdict changes."""
        return [
            (float(self.s[i]), float(self.s[i + 1]), self.verdicts[i], self.verdicts[i + 1])
            for i in range(len(self.s) - 1)
            if self.verdicts[i] is not self.verdicts[i + 1]
        ]


class Progress:
    """A one-line progress bar on stderr, shown only when stderr is a terminal."""

    def __init__(self, total: int, enabled: bool | None = None, label: str = "sweep") -> None:
        self.total = total
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self.label = label
        self._last = 0.0

    def update(self, done: int) -> None:
        now = time.monotonic()
        if not self.enabled or (now - self._last < 0.1 and done < self.total):
            return
        self._last = now
        filled = int(30 * done / max(self.total, 1))
        sys.stderr.write(f"\r{self.label} [{'#' * filled}{'.' * (30 - filled)}] {done}/{self.total}")
        if done >= self.total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def sweep(
    analyze: Callable[[float], JamResult],
    s_values: Sequence[float] | np.ndarray,
    progress: bool | None = None,
    chunk: int = 4096,
) -> Sweep:
    """Analyse ``analyze(s)`` for every ``s`` in ``s_values`` and collect arrays.

    When ``analyze`` is a scene (anything with ``analyze_batch(s_values)``, such
    as :class:`jampin.scenes.PlanScene`) or such a scene's bound ``analyze``
    method, the sweep runs batched: ``chunk`` values at a time through
    :meth:`jampin.JamAnalyzer.analyze_batch` (Pinocchio per configuration, the
    linear algebra stacked), straight into preallocated arrays, so the memory
    beyond the result arrays stays that of one chunk. Any other callable is
    called once per value. Both give the same arrays.

    Args:
        analyze: returns a :class:`JamResult` for a parameter value, e.g.
            ``scene.analyze``; or a scene.
        s_values: parameter values, shape (N,).
        progress: show a progress bar (default: when stderr is a terminal),
            updated per value (loop) or per chunk (batched).
        chunk: configurations per batch [-] (batched path only).
    """
    start = time.perf_counter()
    s = np.asarray(s_values, dtype=float).ravel()
    bar = Progress(len(s), progress)
    scene = batched_scene(analyze)
    if scene is not None:
        return _batched_sweep(scene, s, bar, int(chunk), start)
    results = []
    for i, value in enumerate(s):
        results.append(analyze(float(value)))
        bar.update(i + 1)
    return collect(s, results, time.perf_counter() - start)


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


def _batched_sweep(scene: object, s: np.ndarray, bar: Progress, chunk: int, start: float) -> Sweep:
    n = len(s)
    margins = np.full(n, np.nan)
    failed = np.zeros(n, dtype=int)
    statics = np.full(n, np.inf)
    codes = np.zeros(n, dtype=int)
    intensities = efforts = matrices = None
    labels: tuple[str, ...] = ()
    rows: tuple[str, ...] = ()
    columns: tuple[str, ...] = ()
    template = None
    for first, batch in sweep_chunks(scene, s, chunk):
        part = slice(first, first + len(batch))
        if intensities is None:
            analyzer = batch.analyzer
            labels, columns = analyzer.intensity_labels, analyzer.column_labels
            intensities = np.full((n, batch.intensities.shape[1]), np.nan)
            efforts = np.full((n, batch.efforts.shape[1]), np.nan)
        codes[part], margins[part], failed[part] = batch.verdict, batch.margin, batch.failed
        statics[part] = batch.conditioning[:, 1]
        intensities[part], efforts[part] = batch.intensities, batch.efforts
        has_matrix = (batch.failed != 1) & (batch.failed != 2)
        if template is None and has_matrix.any():
            i = int(np.argmax(has_matrix))
            template = batch.jammed[i].copy()
            matrix = batch.jamming_matrix(i)
            rows = matrix.rows
            matrices = np.full((n, len(rows), len(columns)), np.nan)
        if template is not None:
            same = has_matrix & (batch.jammed.sum(axis=1) == template.sum())
            for pattern in np.unique(batch.jammed[same], axis=0):
                members = same & np.all(batch.jammed == pattern, axis=1)
                matrices[first + np.flatnonzero(members)] = batch.values[members][:, pattern]
        bar.update(part.stop)
    if matrices is None:
        matrices = np.full((n, 0, 0), np.nan)
    if intensities is None:
        intensities, efforts = np.full((n, 0), np.nan), np.full((n, 0), np.nan)
    return Sweep(
        s,
        tuple(VERDICTS[c] for c in codes.tolist()),
        margins,
        intensities,
        labels,
        efforts,
        matrices,
        rows,
        columns,
        failed,
        statics,
        time.perf_counter() - start,
    )


def collect(s: np.ndarray, results: Sequence[JamResult], seconds: float) -> Sweep:
    """Arrange per-configuration results into a :class:`Sweep`."""
    template = next((r for r in results if r.jamming_matrix is not None), None)
    rows = template.jamming_matrix.rows if template else ()
    columns = template.jamming_matrix.columns if template else ()
    labels = results[0].intensity_labels if results else ()
    n = len(results)
    intensities = np.full((n, len(labels)), np.nan)
    n_two = max((len(r.position_efforts) for r in results if r.position_efforts is not None), default=0)
    efforts = np.full((n, n_two), np.nan)
    matrices = np.full((n, len(rows), len(columns)), np.nan)
    for i, result in enumerate(results):
        if result.intensities is not None:
            intensities[i] = result.intensities
            efforts[i] = result.position_efforts
        matrix = result.jamming_matrix
        if matrix is not None and matrix.shape == matrices.shape[1:]:
            matrices[i] = matrix.values
    return Sweep(
        s,
        tuple(r.verdict for r in results),
        np.array([r.margin for r in results]),
        intensities,
        labels,
        efforts,
        matrices,
        rows,
        columns,
        np.array([r.failure.condition if r.failure else 0 for r in results], dtype=int),
        np.array([r.conditioning.statics for r in results]),
        seconds,
    )
