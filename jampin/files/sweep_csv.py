"""The sweep's CSV table: one row per sample, formatted a block of samples at a time.

The text is what Python's :mod:`csv` writer makes of the rows (numbers as
``repr``, rows ended by ``\r\n``): the header through the csv module (its
labels quoted where needed), the rows by a compiled loop over a block
(:func:`format_rows`, numbers by :func:`jampin.files.float_text.write_repr`), or
for a short sweep by the csv writer itself.
:class:`SweepTable` writes a sweep's blocks as they stream; :func:`write_sweep_table`
streams an assembled sweep into an atomically written file (:mod:`jampin.files.output_files`).

numba caches :func:`format_rows` with :func:`jampin.files.float_text.write_repr` compiled in,
keyed by this file alone: a change of ``float_text.py`` reaches the cached kernel only
once this file changes too (or the cache is emptied).
"""

from __future__ import annotations

import csv
import hashlib
import io
import os
import queue
import threading
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import IO

import numpy as np

from jampin.compiled import kernel
from jampin.files.float_text import write_int, write_repr
from jampin.files.output_files import write_blocks
from jampin.plan.sweep import Sweep
from jampin.plan.sweep_parts import Layout, SweepBlock
from jampin.verdict import VERDICT_CODES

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
IN_FLIGHT = 32
"""Blocks a background writer holds at most before :meth:`SweepTable.add` waits for it."""
SYNC_EVERY = 1 << 26
"""Bytes after which a background writer hands the file's data to the disk (``fdatasync``),
so that the final ``fsync`` of the atomic write has little left to wait for [bytes]."""


def csv_line(fields: Sequence[object]) -> str:
    """One CSV row as the :mod:`csv` writer writes it (quoting where needed)."""
    text = io.StringIO()
    csv.writer(text).writerow(fields)
    return text.getvalue()


def sweep_header(swept: Sweep, parameter: str, labels: Sequence[str]) -> list[str]:
    """The column names: parameter, verdict, margin, conditions, c, τ, X E_J M entries."""
    return layout_header(swept.layout(), parameter, labels)


def layout_header(layout: Layout, parameter: str, labels: Sequence[str]) -> list[str]:
    """The column names of a sweep with columns ``layout`` (:func:`sweep_header`)."""
    return (
        [parameter, "verdict", "margin", "failed_condition", "statics_condition"]
        + [f"c:{label}" for label in layout.intensity_labels or ()]
        + [f"tau:{label}" for label in labels]
        + [f"XEJM:{row}:{column}" for row in layout.rows or () for column in layout.columns]
    )


class SweepTable:
    """The CSV text of a sweep, written to ``handle`` as its blocks arrive (a block consumer,
    :class:`jampin.plan.sweep_stream.SweepStream`).

    Args:
        handle: a text file opened with ``newline=""``, or a binary file (the text in
            UTF-8, its SHA-256 kept as :attr:`sha256`).
        parameter, labels: the first column's name, the position labels (τ columns;
            or a function giving them, called once the first block arrives).
        samples: the sweep's number of samples (chooses ``compiled`` by default).
        compiled: rows by :func:`format_rows` (default from :data:`COMPILED_FROM`
            samples on) or by the csv writer; the same text.
        background: format and write the rows in a thread of their own, in order, while
            the caller analyses the next chunks (:func:`format_rows` releases the GIL);
            :meth:`close` waits for it and raises what it raised.
    """

    def __init__(self, handle: IO[str] | IO[bytes], parameter: str,
                 labels: Sequence[str] | Callable[[], Sequence[str]], samples: int,
                 compiled: bool | None = None, block: int = BLOCK, background: bool = False) -> None:
        self.handle, self.parameter, self.labels, self.size = handle, parameter, labels, block
        self.compiled = samples >= COMPILED_FROM if compiled is None else compiled
        self.binary = not isinstance(handle, io.TextIOBase)
        self._digest = hashlib.sha256() if self.binary else None
        self.written = 0  # characters or bytes so far
        self._writer = _Writer(self) if background else None
        names = [csv_line([verdict.value]).removesuffix(TERMINATOR) for verdict in VERDICT_CODES]
        self.verdicts = np.zeros((len(names), max(map(len, names))), dtype=np.uint8)
        for k, name in enumerate(names):
            self.verdicts[k, : len(name)] = np.frombuffer(name.encode(), dtype=np.uint8)
        self.lengths = np.array([len(name) for name in names], dtype=np.int64)

    @property
    def sha256(self) -> str | None:
        """The SHA-256 (hex) of the bytes written so far to a binary ``handle``, else None."""
        return None if self._digest is None else self._digest.hexdigest()

    def start(self, layout: Layout) -> None:
        labels = self.labels() if callable(self.labels) else self.labels
        header = csv_line(layout_header(layout, self.parameter, labels))
        self._send(header.encode("utf-8") if self.binary else header)

    def add(self, block: SweepBlock) -> None:
        self._send(block)

    def close(self) -> None:
        """Wait until every row is written (a background writer's error is raised here)."""
        if self._writer is not None:
            self._writer.finish()

    def stop(self) -> None:
        """End a background writer without writing what waits (after an error; raises nothing)."""
        if self._writer is not None:
            self._writer.finish(drop=True)

    def _send(self, item: SweepBlock | str | bytes) -> None:
        if self._writer is not None:
            self._writer.put(item)
        else:
            self._write(item)

    def _write(self, item: SweepBlock | str | bytes) -> None:
        """Write a header (text or bytes) or every row of a block."""
        if not isinstance(item, SweepBlock):
            self._output(item)
            return
        for first in range(0, len(item), self.size):
            part = slice(first, first + self.size)
            self._output(self._row_bytes(item, part) if self.binary else self.rows(item, part))

    def _output(self, data: str | bytes) -> None:
        self.handle.write(data)
        self.written += len(data)
        if self._digest is not None:
            self._digest.update(data)

    def rows(self, block: SweepBlock, part: slice) -> str:
        """The CSV lines of the samples ``part`` of ``block``."""
        text = self._row_bytes(block, part)
        return text if isinstance(text, str) else text.decode("ascii")

    def _row_bytes(self, block: SweepBlock, part: slice) -> bytes | str:
        """The CSV lines of the samples ``part`` of ``block``: ASCII bytes when compiled, else text."""
        rows = len(block.s[part])
        matrices = block.matrices[part].reshape(rows, -1)
        width = 5 + block.intensities.shape[1] + block.efforts.shape[1] + matrices.shape[1]
        values = np.empty((rows, width))
        values[:, 0], values[:, 2] = block.s[part], block.margins[part]
        values[:, 1], values[:, 3] = block.codes[part], block.failed[part]
        values[:, 4] = block.statics[part]
        values[:, 5:] = np.concatenate([block.intensities[part], block.efforts[part], matrices], axis=1)
        if not self.compiled:
            text = io.StringIO()
            csv.writer(text).writerows(
                [row[0], VERDICT_CODES[int(row[1])].value, row[2], int(row[3])] + row[4:]
                for row in values.tolist()
            )
            text = text.getvalue()
            return text.encode("ascii") if self.binary else text
        kinds = np.zeros(width, dtype=np.int8)
        kinds[1], kinds[3] = VERDICT, INTEGER
        out = np.empty(rows * (width * (REPR_BYTES + 1) + self.verdicts.shape[1] + 2), dtype=np.uint8)
        end = format_rows(values, kinds, self.verdicts, self.lengths, out)
        return out[:end].tobytes()


_sync_data = getattr(os, "fdatasync", os.fsync)  # fdatasync is POSIX but not macOS's


class _Writer:
    """The thread that writes a :class:`SweepTable`'s items in order (at most :data:`IN_FLIGHT`
    waiting), handing the data to the disk every :data:`SYNC_EVERY` bytes of a binary file."""

    def __init__(self, table: SweepTable) -> None:
        self.table, self.items = table, queue.Queue(maxsize=IN_FLIGHT)
        self.error: BaseException | None = None
        self.drop = False
        self.thread = threading.Thread(target=self._run, name="jampin-sweep-csv", daemon=True)
        self.thread.start()

    def put(self, item: SweepBlock | str | bytes) -> None:
        if self.error is not None:
            self._raise()
        self.items.put(item)

    def finish(self, drop: bool = False) -> None:
        """Wait for the thread to end (``drop``: without writing what waits); raise its error."""
        if self.thread.is_alive():
            self.drop = self.drop or drop
            self.items.put(None)
            self.thread.join()
        if self.error is not None and not drop:
            self._raise()

    def _raise(self) -> None:
        error, self.error = self.error, None
        raise error

    def _run(self) -> None:
        table, synced = self.table, 0
        while (item := self.items.get()) is not None:
            if self.drop or self.error is not None:
                continue
            try:
                table._write(item)
                if table.binary and table.written - synced >= SYNC_EVERY:
                    table.handle.flush()
                    _sync_data(table.handle.fileno())
                    synced = table.written
            except BaseException as error:  # raised in the caller's thread, by put or finish
                self.error = error


def sweep_blocks(
    swept: Sweep, parameter: str, labels: Sequence[str], block: int = BLOCK, compiled: bool | None = None
) -> Iterator[str]:
    """The CSV text of ``swept``: the header, then the rows of ``block`` samples at a time
    (``compiled``: as for :class:`SweepTable`)."""
    text = io.StringIO()
    table = SweepTable(text, parameter, labels, len(swept.s), compiled, block)
    table.start(swept.layout())
    yield text.getvalue()
    for part in swept.blocks(block):
        yield table.rows(part, slice(None))


def write_sweep_table(path: Path, swept: Sweep, parameter: str, labels: Sequence[str]) -> Path:
    """Write the CSV of ``swept`` to ``path`` atomically, a block at a time."""
    return write_blocks(path, sweep_blocks(swept, parameter, labels), newline="")


@kernel(nogil=True)
def format_rows(values, kinds, verdicts, lengths, out):
    """Rows of ``values`` (B, columns) as CSV lines into ``out``; returns the bytes written
    (without holding the GIL: a background :class:`SweepTable` formats beside the analysis).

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
