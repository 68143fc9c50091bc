"""Hidden temporary files (``.part``) named after the process that writes them.

Every temporary file jampin makes next to its outputs (an atomic write's
file, a sweep's waiting chunks, a boundary scan's signals) is
``.<prefix>.<host>-<pid>.<random>.part``: a run killed with ``kill -9`` leaves
them behind, and the tag tells which ones a later run may remove (those of a
dead process; see :mod:`jampin.cli.leftovers`), never those of a live one.
"""

from __future__ import annotations

import os
import re
import socket
import tempfile
from pathlib import Path

PART_SUFFIX = ".part"
"""How every temporary file's name ends."""
MAX_HOST_TAG = 40
"""Longest host name kept in a temporary file's tag [characters]."""


def host_tag(host: str) -> str:
    """``host`` as part of a tag: characters other than letters, digits and ``-`` become ``_``
    (no ``.``, so a tag is one dot-separated field), at most :data:`MAX_HOST_TAG` characters."""
    return re.sub(r"[^A-Za-z0-9-]", "_", host)[:MAX_HOST_TAG] or "_"


def part_tag(host: str | None = None, pid: int | None = None) -> str:
    """``<host>-<pid>`` of a process (default: this one)."""
    host = socket.gethostname() if host is None else host
    return f"{host_tag(host)}-{os.getpid() if pid is None else pid}"


def make_part(folder: str | Path | None, prefix: str) -> tuple[int, Path]:
    """A new hidden temporary file ``.<prefix>.<tag>.<random>.part`` in ``folder``
    (None: the system's temporary folder); its descriptor (open for writing) and path."""
    descriptor, name = tempfile.mkstemp(
        dir=folder, prefix=f".{prefix}.{part_tag()}.", suffix=PART_SUFFIX
    )
    return descriptor, Path(name)


def tag_of(name: str) -> str | None:
    """The tag of a temporary file's name made by :func:`make_part`, None for any other name."""
    if not (name.startswith(".") and name.endswith(PART_SUFFIX)):
        return None
    fields = name[: -len(PART_SUFFIX)].rsplit(".", 2)
    return fields[1] if len(fields) == 3 and fields[0] not in ("", ".") else None


def parts_of(folder: str | Path, tag: str) -> list[Path]:
    """The temporary files in ``folder`` (not below it) with this tag, sorted by name."""
    with os.scandir(folder) as entries:
        return sorted(
            Path(entry.path)
            for entry in entries
            if tag_of(entry.name) == tag and entry.is_file(follow_symlinks=False)
        )
