"""The numbers of a trajectory CSV file, parsed block by block without a Python object per cell.

A file is read as bytes (at most :data:`MAX_CSV_BYTES`) and its body (the lines
after the header) is cut into blocks of about :data:`BLOCK_BYTES` that end at a
line end. A block whose lines all have the header's number of fields is parsed at
once by ``numpy.fromstring``; a block that does not parse that way (a comment, a
bad cell, a short row, a value only Python's ``float`` reads such as ``1_0``) is
read line by line, which either names the bad line and column or gives the
block's values. Both read the same numbers: ``fromstring`` only sees fields that
are not blank and contain no ``(``, and on those it reads what ``float`` reads or
fails. A file with a quote or a line break other than ``\\n`` / ``\\r\\n`` is read
line by line as a whole (:func:`csv_rows`), as the csv module does.
"""

from __future__ import annotations

import csv
import warnings
from pathlib import Path

import numpy as np

from jampin.exceptions import TrajectoryFileError

MAX_CSV_BYTES = 256 * 2**20
"""Largest CSV trajectory file [bytes] (256 MiB: 10⁶ samples of 10 coordinates written by ``repr``)."""
MAX_SAMPLES = 1_000_000
"""Most samples (rows) a trajectory file may hold, CSV or NPZ (10⁶: 1 kHz for 16 minutes)."""
MAX_VALUES = 20_000_000
"""Most numbers (samples × columns, ``t`` included) a trajectory file may hold (160 MB as float64)."""
BLOCK_BYTES = 2**20
"""Size of a block parsed at once [bytes]; a bad line is searched line by line in its block only."""

_OTHER_BREAKS = (b"\r", b"\x0b", b"\x0c", b"\x1c", b"\x1d", b"\x1e")  # str.splitlines breaks there too
_OTHER_BREAKS_UTF8 = (b"\xc2\x85", b"\xe2\x80\xa8", b"\xe2\x80\xa9")  # U+0085, U+2028, U+2029


def check_size(path: Path, size: int, limit: int) -> None:
    """Refuse a file larger than ``limit`` bytes, from its size alone."""
    if size > limit:
        raise TrajectoryFileError(path, f"is {size} bytes, more than the limit of {limit} bytes for a trajectory file")


def read_limited(path: Path, limit: int) -> bytes:
    """The bytes of a file, refused by its size (over ``limit`` bytes) before any is read."""
    try:
        check_size(path, path.stat().st_size, limit)
        return path.read_bytes()
    except OSError as error:
        raise TrajectoryFileError(path, f"cannot be read ({error})") from None


def unix_lines(data: bytes) -> bytes:
    """``data`` with ``\\r\\n`` line ends made ``\\n``."""
    return data.replace(b"\r\n", b"\n") if b"\r" in data else data


def simple(data: bytes) -> bool:
    """Whether lines end only at ``\\n`` and no field is quoted: then a line is ``line.split(',')``."""
    marks = _OTHER_BREAKS if data.isascii() else _OTHER_BREAKS + _OTHER_BREAKS_UTF8
    return b'"' not in data and not any(mark in data for mark in marks)


def decode(path: Path, data: bytes, first_line: int = 1) -> str:
    """``data`` as UTF-8 text, else an error naming the line of the first bad byte."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = first_line + data.count(b"\n", 0, error.start)
        raise TrajectoryFileError(path, f"cannot be read as UTF-8 text ({error})", line=line) from None


def skipped(row: list[str]) -> bool:
    """Whether a CSV row is blank or a comment (its first field starts with ``#``)."""
    return not row or not any(cell.strip() for cell in row) or row[0].lstrip().startswith("#")


def csv_rows(path: Path, text: str) -> list[tuple[int, list[str]]]:
    """Every row that is not blank or a comment, with its 1-based line (the csv module's reading)."""
    return [(n, row) for n, row in enumerate(csv.reader(text.splitlines()), start=1) if not skipped(row)]


def find_header(path: Path, data: bytes) -> tuple[int, list[str], int] | None:
    """The header's line, its stripped fields and the offset of the body, for a :func:`simple` file.

    None if the file has no row that is not blank or a comment.
    """
    start, line = 0, 1
    while start < len(data):
        end = data.find(b"\n", start)
        end = len(data) if end < 0 else end
        row = next(csv.reader([decode(path, data[start:end], line)]), [])
        if not skipped(row):
            return line, [cell.strip() for cell in row], end + 1
        start, line = end + 1, line + 1
    return None


def parse_rows(path: Path, header: list[str], rows: list[tuple[int, list[str]]]) -> np.ndarray:
    """The values of rows read line by line, shape (len(rows), len(header)); the first bad cell is named."""
    values = np.empty((len(rows), len(header)))
    for k, (n, row) in enumerate(rows):
        if len(row) != len(header):
            raise TrajectoryFileError(path, f"has {len(row)} fields, the header has {len(header)}", line=n)
        for c, cell in enumerate(row):
            try:
                values[k, c] = float(cell)
            except ValueError:
                raise TrajectoryFileError(path, f"not a number: {cell.strip()!r}", line=n, column=header[c]) from None
    return values


def check_count(path: Path, samples: int, columns: int, line: int | None = None) -> None:
    """Refuse more samples than :data:`MAX_SAMPLES` or more numbers than :data:`MAX_VALUES`."""
    if samples > MAX_SAMPLES:
        raise TrajectoryFileError(path, f"has more than {MAX_SAMPLES} samples, the limit of a trajectory file", line=line)
    if samples * columns > MAX_VALUES:
        raise TrajectoryFileError(
            path, f"has {samples} samples of {columns} columns, more than the limit of {MAX_VALUES} numbers",
            line=line,
        )


def parse_body(path: Path, header: list[str], data: bytes, start: int, line: int) -> tuple[np.ndarray, np.ndarray]:
    """Values, shape (T, len(header)), and their 1-based lines, shape (T,), of the rows after the header.

    ``data[start:]`` begins at ``line``; ``data`` is :func:`simple`.
    """
    columns = len(header)
    rows_at_most = min(data.count(b"\n", start) + 1, MAX_SAMPLES, MAX_VALUES // columns)
    values = np.empty((rows_at_most, columns))  # check_count refuses more rows before they are stored
    lines = np.empty(len(values), dtype=np.int64)
    rows = 0
    while start < len(data):
        stop = data.find(b"\n", min(start + BLOCK_BYTES, len(data)))
        stop = len(data) if stop < 0 else stop + 1
        block = data[start:stop]
        numbers, numbered = _parse_block(block, columns, line)
        if numbers is None:  # line by line: names the bad line, or reads what fromstring would not
            text = decode(path, block, line)
            found = [(line + k, row) for k, row in enumerate(csv.reader(text.split("\n"))) if not skipped(row)]
            numbers, numbered = parse_rows(path, header, found), np.array([n for n, _ in found], dtype=np.int64)
        check_count(path, rows + len(numbers), columns, int(numbered[-1]) if len(numbered) else None)
        values[rows : rows + len(numbers)], lines[rows : rows + len(numbers)] = numbers, numbered
        rows += len(numbers)
        line += block.count(b"\n")
        start = stop
    return values[:rows], lines[:rows]


def _parse_block(block: bytes, columns: int, line: int) -> tuple[np.ndarray | None, np.ndarray | None]:
    """A block's values and lines parsed at once, or (None, None) if it must be read line by line."""
    if not block.endswith(b"\n"):
        block += b"\n"
    buf = np.frombuffer(block, dtype=np.uint8)
    ends = np.flatnonzero(buf == 10)
    commas = np.diff(np.searchsorted(np.flatnonzero(buf == 44), ends), prepend=0)
    other = np.flatnonzero(commas != columns - 1)  # blank lines, else a bad line
    if other.size:
        pieces = block.split(b"\n")
        if any(pieces[k].strip(b" \t,") for k in other):
            return None, None
        kept = np.setdiff1d(np.arange(ends.size), other)
        joined = b",".join(pieces[k] for k in kept)
    else:
        kept = np.arange(ends.size)
        joined = block[:-1].replace(b"\n", b",")
    if not kept.size:
        return np.empty((0, columns)), np.empty(0, dtype=np.int64)
    if b"(" in block:
        return None, None
    bare = joined.translate(None, b" \t")
    if b",," in bare or bare.startswith(b",") or bare.endswith(b","):  # a blank field: fromstring would give -1
        return None, None
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            numbers = np.fromstring(joined, sep=",")
        except (ValueError, DeprecationWarning):
            return None, None
    if numbers.size != kept.size * columns:
        return None, None
    return numbers.reshape(kept.size, columns), line + kept
