"""Per-sample signals of a long sweep kept on disk, and their median magnitude in bounded memory.

A :class:`SignalSpill` appends blocks of samples (rows) to a temporary file,
each block stored column by column, so that one signal can be read back a
block at a time. :func:`median_magnitude` is ``numpy.median`` of the finite
magnitudes of values given as blocks: up to :data:`IN_MEMORY` values it selects
the middle ones in memory (one pass); beyond, it computes them exactly by
narrowing the order statistic on the bits of the magnitudes (a few passes over
the blocks), never holding more than one block and a bounded candidate set.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path

import numpy as np

from jampin.part_files import make_part

RADIX_BITS = 16
"""Bits of the magnitude decided per pass."""
GATHER = 1 << 16
"""Candidates few enough to be sorted in memory [values]."""
IN_MEMORY = 1 << 22
"""Most finite values whose median is selected in memory at once (32 MiB of bits) [values]."""


class SignalSpill:
    """Blocks of signals, shape (B, signals), appended to a temporary file in ``folder``.

    The file is made with the first block and removed by :meth:`close` (also
    when used as a context manager).
    """

    def __init__(self, folder: str | Path | None = None) -> None:
        self.folder = folder
        self.path: Path | None = None
        self._file = None  # made by the first block
        self._blocks: list[tuple[int, int]] = []  # (byte offset, rows)
        self._offset = 0
        self.width: int | None = None

    def append(self, signals: np.ndarray) -> None:
        """Add the rows of ``signals`` (B, signals); every block has the same number of signals."""
        signals = np.asarray(signals, dtype=float)
        if self.width is None:
            self.width = signals.shape[1]
        data = np.ascontiguousarray(signals.T).tobytes()
        if self._file is None:
            descriptor, self.path = make_part(self.folder, "jampin-signals")
            self._file = os.fdopen(descriptor, "w+b")
        self._file.write(data)
        self._blocks.append((self._offset, signals.shape[0]))
        self._offset += len(data)

    def column(self, k: int) -> Iterator[np.ndarray]:
        """Signal ``k`` of every row, a block at a time, in order."""
        if self._file is None:
            return
        self._file.flush()
        for offset, rows in self._blocks:
            self._file.seek(offset + 8 * k * rows)
            yield np.frombuffer(self._file.read(8 * rows), dtype=float)

    def close(self) -> None:
        """Remove the file."""
        if self._file is not None:
            self._file.close()
            self.path.unlink(missing_ok=True)
            self._file = None

    def __enter__(self) -> SignalSpill:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def median_magnitude(blocks: Callable[[], Iterable[np.ndarray]]) -> float:
    """``float(np.median(|v|))`` over the finite values ``v`` of ``blocks()``, 0.0 if none.

    ``blocks`` is called once per pass and yields the same values each time. Up to
    :data:`IN_MEMORY` values, the middle ones are selected from all of them at once
    (the same values as the passes of :func:`_kth` find).
    """
    gathered: list[np.ndarray] | None = []
    count = 0
    for block in blocks():
        bits = _bits(block)
        count += len(bits)
        if gathered is not None and count <= IN_MEMORY:
            gathered.append(bits)
        else:
            gathered = None  # too many: the passes of _kth, never all at once
    if count == 0:
        return 0.0
    half = count // 2
    ranks = [half] if count % 2 else [half - 1, half]
    if gathered is not None:
        every = np.concatenate(gathered)
        middle = [value for value in np.partition(every, ranks)[ranks].view(float)]
    else:
        middle = [_kth(blocks, rank) for rank in ranks]
    if count % 2:
        return float(middle[0])
    return float(np.mean(np.array(middle)))


def _bits(block: np.ndarray) -> np.ndarray:
    """The finite magnitudes of ``block`` as their IEEE bits (ordered as the magnitudes)."""
    magnitude = np.abs(np.asarray(block, dtype=float))
    return magnitude[np.isfinite(magnitude)].view(np.uint64)


def _kth(blocks: Callable[[], Iterable[np.ndarray]], rank: int) -> np.float64:
    """The ``rank``-th smallest (from 0) finite magnitude of ``blocks()``."""
    prefix, shift = np.uint64(0), 64  # candidates: bits >> shift == prefix (all when shift is 64)
    size = None
    while size is None or size > GATHER:
        shift -= RADIX_BITS
        counts = np.zeros(1 << RADIX_BITS, dtype=np.int64)
        for bits in _candidates(blocks, prefix, shift + RADIX_BITS):
            counts += np.bincount(((bits >> np.uint64(shift)) & np.uint64((1 << RADIX_BITS) - 1)).astype(np.int64), minlength=1 << RADIX_BITS)
        below = np.cumsum(counts)
        digit = int(np.searchsorted(below, rank, side="right"))
        rank -= int(below[digit - 1]) if digit else 0
        prefix = (prefix << np.uint64(RADIX_BITS)) | np.uint64(digit)
        size = int(counts[digit])
        if shift == 0:
            return (np.array([prefix], dtype=np.uint64).view(float))[0]
    gathered = np.concatenate([np.zeros(0, dtype=np.uint64)] + list(_candidates(blocks, prefix, shift)))
    return np.partition(gathered, rank)[rank:rank + 1].view(float)[0]


def _candidates(blocks: Callable[[], Iterable[np.ndarray]], prefix: np.uint64, shift: int) -> Iterator[np.ndarray]:
    """The bits of the finite magnitudes whose bits above ``shift`` are ``prefix``."""
    for block in blocks():
        bits = _bits(block)
        yield bits if shift >= 64 else bits[(bits >> np.uint64(shift)) == prefix]
