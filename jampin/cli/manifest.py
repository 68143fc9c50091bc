"""The manifest of one run of a ``jampin`` command that writes into ``--out``.

``<name>.manifest.json`` records the jampin version, the command, the scene
file and the SHA-256 of the text the run analysed (read once, see
:class:`jampin.files.scene_source.SceneSource`: never the file hashed again), the parameters, when the run started and finished, its
status and every file it wrote with size and SHA-256. It is written when the
run starts (status ``running``, no files) and again when it ends (``complete``,
``interrupted`` on Ctrl-C, ``failed`` on an error), so a file in the folder is
from this run exactly when the manifest lists it with its hash; files of an
earlier or concurrent run are recognisable as such. It also records the host
and the process (``pid``, ``pid_start``): a run killed before it could say so
is recognised by the next run into the folder, which removes what it left
(:mod:`jampin.cli.leftovers`).

A folder that cannot take the files (a file, unwritable, full) is an
:class:`jampin.exceptions.OutputError` naming it: checked before any work by
:func:`check_out_folder`, and for what only writing shows (a full disk) when
the run ends.
"""

from __future__ import annotations

import errno
import os
import socket
import sys
from collections.abc import Mapping
from datetime import datetime, timezone
from pathlib import Path
from types import TracebackType

from jampin import __version__
from jampin.cli.leftovers import clean_dead_runs, process_start
from jampin.exceptions import OutputError
from jampin.files.output_files import output_path, sha256, write_json
from jampin.files.scene_source import SceneSource

FULL = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS})
"""Errors of a write that can only be about the disk written to (full, over quota, read-only)."""


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


class OutputRun:
    """The files one command writes into a folder, and their manifest (a context manager).

    Entering it checks and makes the folder, cleans up after dead runs in it
    (one line on stderr if there were any) and writes the manifest ``running``;
    an error writing into the folder becomes an :class:`OutputError`.

    Args:
        folder: the ``--out`` folder.
        name: the scene's (or the run's) name, made a safe file stem.
        suffix: after the stem, e.g. ``"_sweep"`` (``<name>_sweep.manifest.json``).
        command: the command line's words after ``jampin``.
        scene_files: the scene files' texts the run analyses, by scene name.
        details: what else identifies the run (parameters, the swept values).
    """

    def __init__(
        self,
        folder: str | Path,
        name: str,
        suffix: str,
        command: list[str],
        scene_files: Mapping[str, SceneSource],
        details: Mapping[str, object],
    ) -> None:
        self.folder = Path(folder)
        self.path = output_path(self.folder, name, f"{suffix}.manifest.json")
        self.files: list[Path] = []
        self.record = {
            "jampin": __version__,
            "python": sys.version.split()[0],
            "host": socket.gethostname(),
            "pid": os.getpid(),
            "pid_start": process_start(os.getpid()),
            "command": command,
            "scene_files": {
                scene: {"path": str(source.path.resolve()), "sha256": source.sha256}
                for scene, source in scene_files.items()
            },
            **details,
            "started": _now(),
        }

    def add(self, path: Path | None) -> Path | None:
        """Record a file the run wrote (None: nothing written); returns it."""
        if path is not None:
            self.files.append(Path(path))
        return path

    def write(self, status: str) -> Path:
        """Write the manifest with ``status`` and the files recorded so far."""
        files = [
            {"name": path.name, "bytes": path.stat().st_size, "sha256": sha256(path)}
            for path in self.files
            if path.is_file()
        ]
        finished = {} if status == "running" else {"finished": _now()}
        return write_json(self.path, {**self.record, "status": status, **finished, "files": files})

    def __enter__(self) -> OutputRun:
        check_out_folder(self.folder)
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            cleaned = clean_dead_runs(self.folder, self.path)
            if cleaned is not None:
                print(cleaned, file=sys.stderr)
            self.write("running")
        except OSError as error:
            raise output_error(self.folder, error) from None
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        if kind is None:
            status = "complete"
        else:
            status = "interrupted" if issubclass(kind, KeyboardInterrupt) else "failed"
        try:
            self.write(status)
        except OSError as failure:
            if error is None:
                raise output_error(self.folder, failure) from None
            # else the run's own error is the one to report; the manifest still says running
            # and its pid will be dead: the next run into the folder recognises it
        if isinstance(error, OSError) and about_folder(error, self.folder):
            raise output_error(self.folder, error) from error


def about_folder(error: OSError, folder: Path) -> bool:
    """Whether ``error`` is about writing into ``folder``: a file in it, or a full or
    read-only disk."""
    name = error.filename
    inside = isinstance(name, (str, Path)) and Path(os.path.abspath(name)).is_relative_to(
        os.path.abspath(folder)
    )
    return inside or error.errno in FULL


def output_error(folder: Path, error: OSError) -> OutputError:
    """``error`` while writing into ``folder``, as the one-line :class:`OutputError` naming it."""
    return OutputError(folder, f"cannot write the run's files: {error.strerror or error}")


def check_out_folder(folder: str | Path) -> None:
    """Raise :class:`OutputError` unless ``folder`` is a folder jampin can write into, or can be
    made (its nearest existing ancestor is a writable folder). Creates nothing."""
    folder = Path(folder)
    existing = folder
    while not os.path.lexists(existing) and existing.parent != existing:
        existing = existing.parent
    made = "" if existing == folder else f"cannot be made: {existing} "
    if not existing.is_dir():
        what = "is a file, not a folder" if existing.is_file() else "is not a folder"
        raise OutputError(folder, f"{made}{what}")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise OutputError(folder, f"{made}is not writable")
