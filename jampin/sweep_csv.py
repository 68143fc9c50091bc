"""The sweep's CSV table: one row per sample, formatted a block of samples at a time.

The text is what Python's :mod:`csv` writer makes of the rows (numbers as
``repr``, rows ended by ``\\r\\n``), made column by column: each distinct
number of a column (bit for bit, so ``-0.0`` stays ``-0.0``) is formatted
once, a column equal to an earlier one is not formatted again, and the rows
are joined in one step per block. :func:`write_sweep_table` streams the blocks
into an atomically written file (:mod:`jampin.output_files`).
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

from .output_files import write_blocks
from .sweep import Sweep
from .sweep_parts import VERDICTS

BLOCK = 8192
"""Samples formatted at once."""
TERMINATOR = "\r\n"
"""The csv module's default line terminator."""


def csv_line(fields: Sequence[object]) -> str:
    """One CSV row as the :mod:`csv` writer writes it (quoting where needed)."""
    text = io.StringIO()
    csv.writer(text).writerow(fields)
    return text.getvalue()


def sweep_header(swept: Sweep, parameter: str, labels: Sequence[str]) -> list[str]:
    """The column names: parameter, verdict, margin, conditions, c, τ, X E_J M entries."""
    return (
        [parameter, "verdict", "margin", "failed_condition", "statics_condition"]
        + [f"c:{label}" for label in swept.intensity_labels]
        + [f"tau:{label}" for label in labels]
        + [f"XEJM:{row}:{column}" for row in swept.matrix_rows for column in swept.matrix_columns]
    )


def sweep_blocks(swept: Sweep, parameter: str, labels: Sequence[str], block: int = BLOCK) -> Iterator[str]:
    """The CSV text of ``swept``: the header, then the rows of ``block`` samples at a time."""
    yield csv_line(sweep_header(swept, parameter, labels))
    verdicts = [csv_line([verdict.value]).removesuffix(TERMINATOR) for verdict in VERDICTS]
    codes = swept.verdict_codes
    n = len(swept.s)
    matrices = swept.jamming_matrices.reshape(n, -1)
    for first in range(0, n, block):
        part = slice(first, first + block)
        columns = [
            swept.s[part],
            np.asarray(verdicts, dtype=object)[codes[part]],
            swept.margins[part],
            np.asarray(swept.failed_condition[part], dtype=np.int64),
            swept.statics_condition[part],
            *swept.intensities[part].T,
            *swept.position_efforts[part].T,
            *matrices[part].T,
        ]
        texts: list[list[str]] = []
        done: list[tuple[np.ndarray, list[str]]] = []
        for column in columns:
            same = next((text for earlier, text in done if _identical(earlier, column)), None)
            if same is None:
                same = _formatted(column)
                done.append((column, same))
            texts.append(same)
        yield TERMINATOR.join(map(",".join, zip(*texts))) + TERMINATOR


def _identical(a: np.ndarray, b: np.ndarray) -> bool:
    """Same dtype and the same bits."""
    return a.dtype == b.dtype and a.dtype != object and a.tobytes() == b.tobytes()


def _formatted(column: np.ndarray) -> list[str]:
    """Each element as the csv writer writes it: ``repr`` of a float, ``str`` of an int."""
    if column.dtype == object:
        return column.tolist()
    text = float.__repr__ if column.dtype.kind == "f" else int.__repr__
    bits = np.ascontiguousarray(column).view(np.int64)
    distinct, first, inverse = np.unique(bits, return_index=True, return_inverse=True)
    if 4 * len(distinct) > len(column):  # mostly distinct: format each
        return list(map(text, column.tolist()))
    formatted = np.array(list(map(text, column[first].tolist())), dtype=object)
    return formatted[inverse.ravel()].tolist()


def write_sweep_table(path: Path, swept: Sweep, parameter: str, labels: Sequence[str]) -> Path:
    """Write the CSV of ``swept`` to ``path`` atomically, a block at a time."""
    return write_blocks(path, sweep_blocks(swept, parameter, labels), newline="")
