"""The manifest of one run of a ``jampin`` command that writes into ``--out``.

``<name>.manifest.json`` records the jampin version, the command, the scene
file and the SHA-256 of the text the run analysed (read once, see
:class:`jampin.files.scene_source.SceneSource`: never the file hashed again), the parameters, when the run started and finished, its
status and every file it wrote with size and SHA-256. It is written when the
run starts (status ``running``, no files) and again when it ends (``complete``,
``interrupted`` on Ctrl-C, ``failed`` on an error), so a file in the folder is
from this run exactly when the manifest lists it with its hash; files of an
earlier or concurrent run are recognisable as such.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from datetime import datetime, timezone
from pathlib import Path
from types import TracebackType

from jampin import __version__
from jampin.files.output_files import output_path, sha256, write_json
from jampin.files.scene_source import SceneSource


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


class OutputRun:
    """The files one command writes into a folder, and their manifest (a context manager).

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
        self.write("running")
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        if kind is None:
            self.write("complete")
        else:
            self.write("interrupted" if issubclass(kind, KeyboardInterrupt) else "failed")
