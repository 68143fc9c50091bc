"""The arrays of one chunk of a sweep, and their assembly in order (in memory or on disk).

A :class:`SweepPart` is what a worker sends back: plain arrays and labels, no
analyzer, so it pickles. :class:`Assembly` writes the parts at their place in
the sweep's arrays — preallocated in memory, or ``.npy`` files in a folder
flushed after every part — and makes the :class:`jampin.Sweep`.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, TypeVar

import numpy as np

from jampin.analysis.batch import BatchResult
from jampin.analysis.result import JamResult
from jampin.verdict import NOT_STABLE, VERDICT_CODES

Swept = TypeVar("Swept")
"""The sweep type an :class:`Assembly` makes (:class:`jampin.Sweep`), passed as ``cls``."""

FILES = ("s", "verdicts", "margins", "failed_condition", "statics_condition",
         "intensities", "position_efforts", "jamming_matrices")
LABELS = "labels.json"


@dataclass(frozen=True)
class SweepPart:
    """The arrays of B consecutive sweep values.

    Attributes:
        codes: verdicts, index into ``tuple(Verdict)``, shape (B,).
        margins, failed, statics: jam margin, failed condition (0–3), cond(Φ_I), (B,).
        intensities: c_A [N], (B, m); intensity_labels: its column labels.
        efforts: τ_II [N or N·m], (B, n_II).
        row_sets: the distinct row labels of the jamming matrices in the part.
        row_set: index into ``row_sets`` per value, -1 where there is no matrix, (B,).
        matrices: ``X E_J M`` padded with NaN to the longest row set, (B, rows, columns).
        columns: the jamming matrix's column labels.
    """

    codes: np.ndarray
    margins: np.ndarray
    failed: np.ndarray
    statics: np.ndarray
    intensities: np.ndarray
    intensity_labels: tuple[str, ...]
    efforts: np.ndarray
    row_sets: tuple[tuple[str, ...], ...]
    row_set: np.ndarray
    matrices: np.ndarray
    columns: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.codes)


def part_of_batch(batch: BatchResult) -> SweepPart:
    """The arrays of a :class:`BatchResult`, without per-configuration objects."""
    context = batch.context
    has_matrix = (batch.failed != 1) & (batch.failed != 2)
    row_set = np.full(len(batch), -1, dtype=int)
    patterns = unique_rows(batch.jammed[has_matrix]) if has_matrix.any() else []
    width = max((int(p.sum()) for p in patterns), default=0)
    matrices = np.full((len(batch), width, batch.values.shape[2]), np.nan)
    row_sets = []
    for k, pattern in enumerate(patterns):
        members = has_matrix & np.all(batch.jammed == pattern, axis=1)
        row_set[members] = k
        matrices[members, : int(pattern.sum())] = batch.values[members][:, pattern]
        row_sets.append(context.row_labels(pattern))
    return SweepPart(
        batch.verdict.copy(), batch.margin.copy(), batch.failed.copy(),
        batch.conditioning[:, 1].copy(), batch.intensities.copy(), context.intensity_labels,
        batch.efforts.copy(), tuple(row_sets), row_set, matrices, context.column_labels,
    )


def unique_rows(rows: np.ndarray) -> np.ndarray:
    """``np.unique(rows, axis=0)`` of a (B, k) array, B > 0; at once when every row is the
    first (a chunk of a sweep mostly has one jammed pattern), which sorting would not notice."""
    if (rows == rows[0]).all():
        return rows[:1].copy()
    return np.unique(rows, axis=0)


def part_of_results(results: Sequence[JamResult]) -> SweepPart:
    """The arrays of per-configuration results."""
    n = len(results)
    labels = results[0].intensity_labels if results else ()
    n_two = max((len(r.position_efforts) for r in results if r.position_efforts is not None), default=0)
    intensities, efforts = np.full((n, len(labels)), np.nan), np.full((n, n_two), np.nan)
    row_sets: dict[tuple[str, ...], int] = {}
    row_set = np.full(n, -1, dtype=int)
    with_matrix = [r.jamming_matrix for r in results if r.jamming_matrix is not None]
    width = max((m.shape[0] for m in with_matrix), default=0)
    columns = with_matrix[0].columns if with_matrix else ()
    matrices = np.full((n, width, len(columns)), np.nan)
    for i, result in enumerate(results):
        if result.intensities is not None:
            intensities[i] = result.intensities
            efforts[i, : len(result.position_efforts)] = result.position_efforts
        matrix = result.jamming_matrix
        if matrix is not None and matrix.shape[1] == len(columns):
            row_set[i] = row_sets.setdefault(matrix.rows, len(row_sets))
            matrices[i, : matrix.shape[0]] = matrix.values
    return SweepPart(
        np.array([VERDICT_CODES.index(r.verdict) for r in results], dtype=int),
        np.array([r.margin for r in results], dtype=float),
        np.array([r.failure.condition if r.failure else 0 for r in results], dtype=int),
        np.array([r.conditioning.statics for r in results], dtype=float),
        intensities, labels, efforts, tuple(row_sets), row_set, matrices, columns,
    )


@dataclass(frozen=True)
class SweepBlock:
    """Consecutive samples of a sweep in the sweep's layout (:class:`Layout`).

    Attributes:
        first: index of the first sample in the sweep.
        s, codes, margins, failed, statics: parameter, verdict code, margin,
            failed condition, cond(Φ_I), shape (B,).
        intensities: c_A [N], (B, m); efforts: τ_II, (B, n_II);
        matrices: ``X E_J M``, (B, rows, columns); NaN where not in the layout.
    """

    first: int
    s: np.ndarray
    codes: np.ndarray
    margins: np.ndarray
    failed: np.ndarray
    statics: np.ndarray
    intensities: np.ndarray
    efforts: np.ndarray
    matrices: np.ndarray

    def __len__(self) -> int:
        return len(self.s)

    def signals(self) -> np.ndarray:
        """The monitored signals: jamming-matrix entries, then intensities, (B, signals)."""
        count = len(self.s)
        return np.concatenate([self.matrices.reshape(count, -1), self.intensities], axis=1)


class Layout:
    """The columns of a sweep's arrays, fixed by the parts as they arrive in order.

    The intensities follow the first part that has any, the jamming matrices
    the first value that has one: later values with the same number of rows
    are kept, others (and all values before) stay NaN, as with the serial sweep.
    """

    def __init__(self) -> None:
        self.intensity_labels: tuple[str, ...] | None = None
        self.n_efforts = 0
        self.rows: tuple[str, ...] | None = None
        self.columns: tuple[str, ...] = ()

    @property
    def complete(self) -> bool:
        """Whether no later part can change the columns."""
        return self.intensity_labels is not None and self.rows is not None

    def update(self, part: SweepPart) -> None:
        """Fix the columns ``part`` is the first to have."""
        if self.intensity_labels is None and part.intensities.shape[1]:
            self.intensity_labels, self.n_efforts = tuple(part.intensity_labels), part.efforts.shape[1]
        has = np.flatnonzero(part.row_set >= 0)
        if self.rows is None and len(has):
            self.rows, self.columns = tuple(part.row_sets[part.row_set[has[0]]]), tuple(part.columns)

    def block(self, s: np.ndarray, first: int, part: SweepPart) -> SweepBlock:
        """``part`` (values ``s[first:first + len(part)]``) in these columns (unfixed ones: none)."""
        n, m = len(part), len(self.intensity_labels or ())
        intensities, efforts = np.full((n, m), np.nan), np.full((n, self.n_efforts), np.nan)
        if m and part.intensities.shape[1] == m:
            intensities[:] = part.intensities
            width = min(part.efforts.shape[1], self.n_efforts)
            efforts[:, :width] = part.efforts[:, :width]
        count = len(self.rows or ())
        matrices = np.full((n, count, len(self.columns)), np.nan)
        has = np.flatnonzero(part.row_set >= 0)
        if count and len(has):
            sizes = np.array([len(rows) for rows in part.row_sets])[part.row_set[has]]
            same = has[sizes == count]
            matrices[same] = part.matrices[same, :count]
        return SweepBlock(
            first, s[first : first + n], part.codes, part.margins, part.failed, part.statics,
            intensities, efforts, matrices,
        )


class Assembly:
    """The arrays of a whole sweep, filled part by part in order (columns: :class:`Layout`).

    With a ``folder`` the arrays are ``.npy`` files in it, flushed after every
    part; on :meth:`discard` the files are removed.
    """

    def __init__(self, s: np.ndarray, folder: Path | None = None) -> None:
        self.s, self.folder, self.n = s, folder, len(s)
        self.arrays: dict[str, np.ndarray] = {}
        self.layout = Layout()
        self._created: list[Path] = []
        if folder is not None:
            folder.mkdir(parents=True, exist_ok=True)
        self._new("s", (self.n,), float)[:] = s
        self._new("verdicts", (self.n,), np.int8, NOT_STABLE)
        self._new("margins", (self.n,), float)
        self._new("failed_condition", (self.n,), np.int8, 0)
        self._new("statics_condition", (self.n,), float, np.inf)

    @property
    def labels(self) -> dict[str, list[str]]:
        layout = self.layout
        return {"intensity": list(layout.intensity_labels or ()), "rows": list(layout.rows or ()),
                "columns": list(layout.columns)}

    def _new(self, name: str, shape: tuple[int, ...], dtype: type, fill: float = np.nan) -> np.ndarray:
        if self.folder is None:
            array = np.full(shape, fill, dtype=dtype)
        else:
            path = self.folder / f"{name}.npy"
            self._created.append(path)
            array = np.lib.format.open_memmap(path, mode="w+", dtype=dtype, shape=shape)
            array[...] = fill
        self.arrays[name] = array
        return array

    def add(self, first: int, part: SweepPart) -> None:
        """Write ``part`` at positions ``first, first + 1, ...``."""
        arrays, where, layout = self.arrays, slice(first, first + len(part)), self.layout
        arrays["verdicts"][where], arrays["margins"][where] = part.codes, part.margins
        arrays["failed_condition"][where], arrays["statics_condition"][where] = part.failed, part.statics
        layout.update(part)
        if "intensities" not in arrays and layout.intensity_labels is not None:
            self._new("intensities", (self.n, len(layout.intensity_labels)), float)
            self._new("position_efforts", (self.n, layout.n_efforts), float)
        if "jamming_matrices" not in arrays and layout.rows is not None:
            self._new("jamming_matrices", (self.n, len(layout.rows), len(layout.columns)), float)
        block = layout.block(self.s, first, part)
        if "intensities" in arrays:
            arrays["intensities"][where], arrays["position_efforts"][where] = block.intensities, block.efforts
        if "jamming_matrices" in arrays:
            arrays["jamming_matrices"][where] = block.matrices
        if self.folder is not None:
            for array in arrays.values():
                array.flush()

    def discard(self) -> None:
        """Remove the files written so far (after an error: no partial results on disk)."""
        self.arrays.clear()
        for path in self._created + ([self.folder / LABELS] if self.folder else []):
            path.unlink(missing_ok=True)

    def finish(self, cls: Callable[..., Swept], seconds: float) -> Swept:
        """The :class:`jampin.Sweep` of the assembled arrays (written to the folder if any)."""
        if "intensities" not in self.arrays:
            self._new("intensities", (self.n, 0), float)
            self._new("position_efforts", (self.n, 0), float)
        if "jamming_matrices" not in self.arrays:
            self._new("jamming_matrices", (self.n, 0, 0), float)
        if self.folder is not None:
            for array in self.arrays.values():
                array.flush()
            text = json.dumps({**self.labels, "seconds": seconds}, indent=1)
            (self.folder / LABELS).write_text(text + "\n")
        return from_arrays(cls, self.arrays, self.labels, seconds)

    @staticmethod
    def load(folder: Path, cls: Callable[..., Swept]) -> Swept:
        """The sweep stored in ``folder`` by :meth:`finish`, arrays memory-mapped."""
        meta = json.loads((folder / LABELS).read_text())
        arrays = {name: np.load(folder / f"{name}.npy", mmap_mode="r") for name in FILES}
        return from_arrays(cls, arrays, meta, float(meta["seconds"]))


def from_arrays(cls: Callable[..., Swept], arrays: dict[str, np.ndarray], labels: dict, seconds: float) -> Swept:
    """A :class:`jampin.Sweep` of named arrays (those of :data:`FILES`)."""
    return cls(
        arrays["s"],
        tuple(VERDICT_CODES[c] for c in arrays["verdicts"].tolist()),
        arrays["margins"],
        arrays["intensities"],
        tuple(labels["intensity"]),
        arrays["position_efforts"],
        arrays["jamming_matrices"],
        tuple(labels["rows"]),
        tuple(labels["columns"]),
        np.asarray(arrays["failed_condition"], dtype=int),
        arrays["statics_condition"],
        seconds,
    )

