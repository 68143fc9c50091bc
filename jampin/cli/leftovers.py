"""What a dead run left in ``--out``: recognised by its manifest, removed by the next run.

A run killed with ``kill -9`` (or by a crash or a power cut) cannot clean up:
its manifest still says ``running`` and its hidden temporary files
(:mod:`jampin.part_files`) stay. A manifest is a dead run's when it says
``running``, was written on this host, and its process (``pid``, with the
process's start time ``pid_start`` where the system tells it, so that a reused
pid does not pass for the run) is not alive. :func:`clean_dead_runs` removes
the temporary files tagged with that process and marks its manifest ``died``
(unless the new run writes the same manifest); a live run's files, and runs on
other hosts (whose processes cannot be checked from here), are never touched:
concurrent runs into one folder are allowed (their files never mix).
"""

from __future__ import annotations

import json
import os
import socket
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from jampin.files.output_files import write_json
from jampin.part_files import part_tag, parts_of

MANIFEST_SUFFIX = ".manifest.json"
"""How the name of a run's manifest ends."""
MAX_MANIFEST_BYTES = 1 << 20
"""Largest manifest read when looking for dead runs [bytes] (jampin's are a few kB)."""
MAX_PID = 1 << 22
"""Largest process id a manifest may record (Linux's ``PID_MAX_LIMIT``)."""
DIED = "died"
"""The status a dead run's manifest is given when its leftovers are removed."""


def process_start(pid: int) -> int | None:
    """When process ``pid`` started [clock ticks since boot], from ``/proc``; None if not known
    (no ``/proc``, or no such process). A zombie (ended, not yet reaped) counts as no process."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rfind(")") + 2 :].split()  # after "pid (comm) ": state, ppid, ...
    if len(fields) < 20 or fields[0] in ("Z", "X"):
        return None
    return int(fields[19])  # field 22 of proc(5): starttime


def process_alive(pid: int, start: int | None) -> bool:
    """Whether process ``pid`` (started at ``start``, if recorded) is running on this host."""
    denied = False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        denied = True
    if not Path("/proc/self/stat").exists():
        return True  # no way to check the start: the safe side
    now = process_start(pid)
    if now is None:  # a zombie of ours, or another user's process hidden by /proc
        return denied
    return start is None or now == start


@dataclass(frozen=True)
class DeadRun:
    """A manifest that says ``running`` whose process is gone.

    Attributes:
        manifest: the manifest's path.
        record: its content.
        pid: the process it records.
    """

    manifest: Path
    record: dict
    pid: int


def dead_runs(folder: Path) -> list[DeadRun]:
    """The manifests in ``folder`` of runs on this host that say ``running`` and are dead."""
    host, found = socket.gethostname(), []
    with os.scandir(folder) as entries:
        manifests = [
            Path(entry.path)
            for entry in entries
            if entry.name.endswith(MANIFEST_SUFFIX) and entry.is_file(follow_symlinks=False)
        ]
    for path in sorted(manifests):
        record = _read(path)
        pid, start = record.get("pid"), record.get("pid_start")
        if (
            record.get("status") != "running"
            or record.get("host") != host
            or type(pid) is not int
            or not 0 < pid <= MAX_PID
            or not (start is None or type(start) is int)
        ):
            continue  # not running, another host's, or not a manifest jampin wrote: left alone
        if not process_alive(pid, start):
            found.append(DeadRun(path, record, pid))
    return found


def _read(path: Path) -> dict:
    """A manifest's content, or {} if it is too large, unreadable or not a JSON object."""
    try:
        if path.stat().st_size > MAX_MANIFEST_BYTES:
            return {}
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError):
        return {}
    return record if isinstance(record, dict) else {}


def clean_dead_runs(folder: Path, replaced: Path | None = None) -> str | None:
    """Remove the temporary files of the dead runs in ``folder`` and mark their manifests
    ``died`` (except ``replaced``, the manifest the caller is about to write over); one line
    saying so, or None if there was no dead run."""
    runs = dead_runs(folder)
    if not runs:
        return None
    removed = freed = 0
    for run in runs:
        for part in parts_of(folder, part_tag(run.record["host"], run.pid)):
            try:
                size = part.stat().st_size
                part.unlink()
            except FileNotFoundError:  # another run cleaned it first
                continue
            removed, freed = removed + 1, freed + size
        if run.manifest != replaced:
            cleaned = datetime.now(timezone.utc).isoformat(timespec="seconds")
            write_json(run.manifest, {**run.record, "status": DIED, "cleaned": cleaned})
    runs_text = "a dead run" if len(runs) == 1 else f"{len(runs)} dead runs"
    whose = "; ".join(f"pid {run.pid}, {run.manifest.name}" for run in runs)
    return (
        f"jampin: {folder}: removed {removed} temporary file{'s' * (removed != 1)} "
        f"({_size(freed)}) left by {runs_text} ({whose})"
    )


def _size(count: int) -> str:
    """A number of bytes for people: ``512 bytes``, ``3.2 kB``, ``114.0 MB``."""
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if count >= scale:
            return f"{count / scale:.1f} {unit}"
    return f"{count} bytes"
