"""The sweep's CSV table: one row per sample, formatted a block of samples at a time.

The text is what Python's :mod:`csv` writer makes of the rows (numbers as
``repr``, rows ended by ``\r\n``): the header through the csv module (its
labels quoted where needed), the rows by a compiled loop over a block
(:func:`format_rows`, numbers by :func:`jampin.float_text.write_repr`), or
for a short sweep by the csv writer itself.
:func:`write_sweep_table` streams the blocks into an atomically written file
(:mod:`jampin.output_files`).
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np
from numba import njit

from .float_text import write_int, write_repr
from .output_files import write_blocks
from .sweep import Sweep
from .sweep_parts import VERDICTS

BLOCK = 8192
"""Samples formatted at once."""
COMPILED_FROM = 100_000
"""Samples from which the rows are formatted by the compiled loop: below, the csv
writer is as fast as loading the compiled code (about 0.4 s of CPU, once per process)."""
TERMINATOR = "\r\n"
"""The csv module's default line terminator."""
REPR_BYTES = 24
"""Longest ``repr`` of a float64 (``-2.2250738585072014e-308``) [characters]."""
FLOAT, VERDICT, INTEGER = 0, 1, 2
"""How a column is written: ``repr`` of a float, a verdict's name by its code, an integer."""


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


def sweep_blocks(
    swept: Sweep, parameter: str, labels: Sequence[str], block: int = BLOCK, compiled: bool | None = None
) -> Iterator[str]:
    """The CSV text of ``swept``: the header, then the rows of ``block`` samples at a time.

    ``compiled``: rows by :func:`format_rows` (default from :data:`COMPILED_FROM`
    samples on) or by the csv writer; the same text.
    """
    yield csv_line(sweep_header(swept, parameter, labels))
    names = [csv_line([verdict.value]).removesuffix(TERMINATOR) for verdict in VERDICTS]
    verdicts = np.zeros((len(names), max(map(len, names))), dtype=np.uint8)
    for k, name in enumerate(names):
        verdicts[k, : len(name)] = np.frombuffer(name.encode(), dtype=np.uint8)
    lengths = np.array([len(name) for name in names], dtype=np.int64)
    n = len(swept.s)
    compiled = n >= COMPILED_FROM if compiled is None else compiled
    codes = swept.verdict_codes
    matrices = swept.jamming_matrices.reshape(n, -1)
    width = 5 + swept.intensities.shape[1] + swept.position_efforts.shape[1] + matrices.shape[1]
    kinds = np.zeros(width, dtype=np.int8)
    kinds[1], kinds[3] = VERDICT, INTEGER
    for first in range(0, n, block):
        part = slice(first, first + block)
        rows = len(swept.s[part])
        values = np.empty((rows, width))
        values[:, 0], values[:, 2] = swept.s[part], swept.margins[part]
        values[:, 1], values[:, 3] = codes[part], swept.failed_condition[part]
        values[:, 4] = swept.statics_condition[part]
        values[:, 5:] = np.concatenate(
            [swept.intensities[part], swept.position_efforts[part], matrices[part]], axis=1
        )
        if not compiled:
            text = io.StringIO()
            csv.writer(text).writerows(
                [row[0], VERDICTS[int(row[1])].value, row[2], int(row[3])] + row[4:]
                for row in values.tolist()
            )
            yield text.getvalue()
            continue
        out = np.empty(rows * (width * (REPR_BYTES + 1) + verdicts.shape[1] + 2), dtype=np.uint8)
        end = format_rows(values, kinds, verdicts, lengths, out)
        yield out[:end].tobytes().decode("ascii")


def write_sweep_table(path: Path, swept: Sweep, parameter: str, labels: Sequence[str]) -> Path:
    """Write the CSV of ``swept`` to ``path`` atomically, a block at a time."""
    return write_blocks(path, sweep_blocks(swept, parameter, labels), newline="")


@njit(cache=True)
def format_rows(values, kinds, verdicts, lengths, out):
    """Rows of ``values`` (B, columns) as CSV lines into ``out``; returns the bytes written.

    A column of kind :data:`FLOAT` is written as ``repr``, :data:`INTEGER` as
    an integer, :data:`VERDICT` as the row of ``verdicts`` (names, padded;
    ``lengths`` long) of its code.
    """
    at = 0
    for i in range(values.shape[0]):
        for k in range(values.shape[1]):
            if k:
                out[at] = 44  # ,
                at += 1
            if kinds[k] == FLOAT:
                at = write_repr(out, at, values[i, k])
            elif kinds[k] == INTEGER:
                at = write_int(out, at, np.int64(values[i, k]))
            else:
                code = np.int64(values[i, k])
                for c in range(lengths[code]):
                    out[at + c] = verdicts[code, c]
                at += lengths[code]
        out[at], out[at + 1] = 13, 10  # \r\n
        at += 2
    return at
