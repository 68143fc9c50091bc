"""Files jampin writes: whole or not at all, and inside the folder they are meant for.

Every file is written to a temporary file in its own folder and then renamed
over the target (``os.replace``, atomic on one file system). A reader sees
the previous file or the complete new one, never a part of one; two writers
of the same file never interleave (the last rename wins, whole); an
interruption (Ctrl-C) or an error while writing leaves no partial file and no
temporary file behind. CSV, JSON and PNG files all go through :func:`atomic_file`;
the temporary files are named after their process (:mod:`jampin.part_files`).
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import re
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import IO

from jampin.part_files import make_part

MAX_STEM = 100
"""Longest file stem made from a name [characters]."""


def safe_stem(name: str, fallback: str = "scene") -> str:
    """``name`` as a file stem that cannot leave its folder.

    Characters other than letters, digits, ``.``, ``_`` and ``-`` become ``_``;
    leading and trailing ``.``, ``_``, ``-`` are dropped (no ``..``, no hidden
    file, no option-like name); at most :data:`MAX_STEM` characters; ``fallback``
    if nothing is left. ``"../x"`` gives ``"x"``, ``"sub/dir/x"`` gives ``"sub_dir_x"``.
    """
    stem = re.sub(r"[^A-Za-z0-9._-]+", "_", name)[:MAX_STEM].strip("._-")
    return stem or fallback


def output_path(folder: str | Path, stem: str, suffix: str) -> Path:
    """``folder / (safe_stem(stem) + suffix)``, checked to lie directly inside ``folder``.

    Raises:
        ValueError: the path would leave ``folder`` (impossible for a safe stem; a guard).
    """
    folder = Path(folder)
    path = folder / f"{safe_stem(stem)}{suffix}"
    if path.parent != folder or path.name in ("", ".", ".."):
        raise ValueError(f"output file {path} is not inside {folder}")
    return path


def _file_mode() -> int:
    """The permissions of a new ordinary file under the current umask."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


@contextmanager
def atomic_file(path: str | Path, mode: str = "w", newline: str | None = None) -> Iterator[IO]:
    """Open a temporary file next to ``path``; on success rename it to ``path``.

    Args:
        path: the file to (re)place; its folder is created if needed.
        mode: ``"w"`` (text, UTF-8) or ``"wb"`` (bytes).
        newline: as for :func:`open` (``""`` for the csv module).

    On any exception, KeyboardInterrupt included, the temporary file is
    removed and ``path`` is left as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    descriptor, temporary = make_part(path.parent, path.name)
    try:
        encoding = None if "b" in mode else "utf-8"
        with os.fdopen(descriptor, mode, newline=newline, encoding=encoding) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(temporary, _file_mode())
        os.replace(temporary, path)
    except BaseException:
        with suppress(FileNotFoundError):
            os.unlink(temporary)
        raise


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically."""
    with atomic_file(path) as handle:
        handle.write(text)
    return Path(path)


def write_json(path: str | Path, data: object) -> Path:
    """Write ``data`` as indented JSON to ``path`` atomically."""
    return write_text(path, json.dumps(data, indent=1) + "\n")


def write_blocks(path: str | Path, blocks: Iterable[str], newline: str | None = None) -> Path:
    """Write the text ``blocks`` one after the other to ``path`` atomically (streamed:
    a block is written before the next is made)."""
    with atomic_file(path, newline=newline) as handle:
        for block in blocks:
            handle.write(block)
    return Path(path)


def write_csv(path: str | Path, header: Sequence[str], rows: Iterable[Sequence[object]]) -> Path:
    """Write a CSV file (``header`` then ``rows``) to ``path`` atomically."""
    with atomic_file(path, newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        writer.writerows(rows)
    return Path(path)


_KNOWN_SHA256: dict[tuple, str] = {}
"""SHA-256 of files this process wrote, by path and the file's identity when it was noted."""


def _identity(path: str | Path) -> tuple:
    status = os.stat(path)
    return (os.path.abspath(path), status.st_dev, status.st_ino, status.st_size, status.st_mtime_ns)


def note_sha256(path: str | Path, digest: str) -> None:
    """Remember ``digest``, the SHA-256 of the bytes just written to ``path`` (e.g. as they were
    written): :func:`sha256` returns it while the file is that file, unchanged."""
    _KNOWN_SHA256[_identity(path)] = digest


def sha256(path: str | Path) -> str:
    """The SHA-256 of a file's bytes, as hex (noted by :func:`note_sha256`, or read)."""
    known = _KNOWN_SHA256.get(_identity(path))
    if known is not None:
        return known
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()
