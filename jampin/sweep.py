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
) -> Sweep:
    """Analyse ``analyze(s)`` for every ``s`` in ``s_values`` and collect arrays.

    Args:
        analyze: returns a :class:`JamResult` for a parameter value, e.g.
            ``scene.analyze``.
        s_values: parameter values, shape (N,).
        progress: show a progress bar (default: when stderr is a terminal).
    """
    start = time.perf_counter()
    s = np.asarray(s_values, dtype=float).ravel()
    bar = Progress(len(s), progress)
    results = []
    for i, value in enumerate(s):
        results.append(analyze(float(value)))
        bar.update(i + 1)
    return collect(s, results, time.perf_counter() - start)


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
