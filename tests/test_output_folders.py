"""``--out`` folders that cannot take a run's files, and what a killed run leaves in one.

An ``--out`` that is a file, or a full disk (a 64 kB tmpfs), exits 2 with one line naming
the folder and leaves no partial file. A run killed with ``kill -9`` leaves its manifest
``running`` and its hidden ``.part`` files; the next run into the folder removes them (and
says so in one line), but never the files of a live run or of a run on another host. Dead
runs are made as ``kill -9`` makes them: a real one killed once its temporary file exists,
and simulated ones (the manifest and ``.part`` files a killed run leaves, with the pid of a
process that has ended).
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from jampin.cli.leftovers import process_alive, process_start
from jampin.part_files import make_part, part_tag, tag_of

SHORT = ("sweep", "block_in_palm", "--param", "x=0.2:0.9:4")
"""A sweep of a few seconds (exit 5: not stable at some sample)."""
LONG = ("sweep", "block_in_palm", "--param", "x=0.05:1.5:1000000", "--no-progress")
"""A sweep of many seconds, killed before it ends."""
WAIT = 120.0
"""Longest wait for a subprocess to reach a state it signals by a file [s]."""


def jampin(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "jampin", *args], capture_output=True, text=True,
        cwd=tempfile.gettempdir(), check=False, timeout=300,
    )


def listing(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def hidden(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


@pytest.mark.parametrize(
    "command",
    [
        ("analyze", "block_in_palm"),
        ("sweep", "block_in_palm", "--param", "x=0.2:0.9:4"),
        ("trajectory", "block_in_palm", "no-such-trajectory.csv"),
        ("demo",),
    ],
)
@pytest.mark.parametrize("below", [False, True])
def test_out_naming_a_file_exits_2_with_one_line_and_creates_nothing(
    tmp_path, capsys, command, below
):
    from jampin.cli.main import main

    existing = tmp_path / "results"
    existing.write_text("not a folder\n")
    out = existing / "sub" if below else existing
    before = listing(tmp_path)
    started = time.perf_counter()
    code = main([*command, "--out", str(out)])
    elapsed = time.perf_counter() - started
    captured = capsys.readouterr()
    assert code == 2 and captured.out == ""
    assert captured.err.count("\n") == 1
    reason = f"cannot be made: {existing} is a file" if below else "is a file, not a folder"
    assert captured.err.startswith(f"jampin: error: --out {out}: {reason}")
    assert elapsed < 0.5  # before the scene is read: no analysis, no numba
    assert listing(tmp_path) == before


def test_out_naming_a_file_from_the_command_line(tmp_path):
    existing = tmp_path / "results.csv"
    existing.write_text("a,b\n")
    run = jampin(*SHORT, "--out", str(existing))
    assert run.returncode == 2, run.stderr
    assert run.stderr == f"jampin: error: --out {existing}: is a file, not a folder\n"
    assert run.stdout == "" and listing(tmp_path) == {"results.csv": b"a,b\n"}


@pytest.fixture
def full_disk(tmp_path):
    """A 64 kB tmpfs mounted at ``tmp_path / "disk"`` (skipped where mounting is not allowed)."""
    disk = tmp_path / "disk"
    disk.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a 64 kB tmpfs needs root; a full disk cannot be faked without one")
    mounted = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(disk)],
        capture_output=True, text=True, check=False,
    )
    if mounted.returncode != 0:
        pytest.skip(
            "mount -t tmpfs is not permitted here (a container without CAP_SYS_ADMIN?): "
            f"{mounted.stderr.strip()}; a full disk cannot be faked without it"
        )
    try:
        yield disk
    finally:
        subprocess.run(["umount", str(disk)], check=True)


def test_a_full_disk_exits_2_naming_the_folder_and_leaves_no_partial_file(full_disk):
    out = full_disk / "out"
    run = jampin(
        "sweep", "block_in_palm", "--param", "x=0.1:0.7:5000", "--no-progress", "--out", str(out)
    )
    assert run.returncode == 2, run.stderr
    assert run.stderr == (
        f"jampin: error: --out {out}: cannot write the run's files: No space left on device\n"
    )
    assert sorted(p.name for p in out.iterdir()) == ["block_in_palm_sweep.manifest.json"]
    record = json.loads((out / "block_in_palm_sweep.manifest.json").read_text())
    assert record["status"] == "failed" and record["files"] == []


def test_a_run_killed_with_kill_9_is_cleaned_up_by_the_next_run(tmp_path):
    out = tmp_path / "out"
    run = subprocess.Popen(
        [sys.executable, "-m", "jampin", *LONG, "--out", str(out)],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=tempfile.gettempdir(),
    )
    table = f".block_in_palm_sweep.csv.{part_tag(pid=run.pid)}."  # made after the manifest
    deadline = time.monotonic() + WAIT
    while not (out.is_dir() and any(name.startswith(table) for name in hidden(out))):
        assert run.poll() is None and time.monotonic() < deadline, "the sweep never wrote its table"
        time.sleep(0.05)  # waiting for a file the run writes, not racing it
    run.send_signal(signal.SIGKILL)  # it has a temporary file, which kill -9 leaves
    run.wait(timeout=WAIT)
    left = hidden(out)
    manifest = out / "block_in_palm_sweep.manifest.json"
    assert left and json.loads(manifest.read_text())["status"] == "running"

    after = jampin(*SHORT, "--out", str(out))
    assert after.returncode == 5, after.stderr
    first, *rest = after.stderr.splitlines()
    count = f"{len(left)} temporary file{'s' * (len(left) != 1)}"
    assert first.startswith(f"jampin: {out}: removed {count} (")
    assert first.endswith(f"left by a dead run (pid {run.pid}, {manifest.name})")
    assert rest == [f"wrote {out / f'block_in_palm_sweep.{kind}'}" for kind in ("csv", "png")]
    assert hidden(out) == []
    record = json.loads(manifest.read_text())
    assert record["status"] == "complete" and record["host"] == socket.gethostname()
    assert record["pid"] != run.pid and record["pid_start"] is not None


def ended_pid() -> int:
    """The pid of a process that has ended (and been reaped)."""
    child = subprocess.Popen([sys.executable, "-c", ""])
    child.wait()
    return child.pid


def killed_run(
    folder: Path, name: str, pid: int, host: str | None = None, start: int | None = None
) -> list[Path]:
    """What ``kill -9`` leaves of run ``pid`` writing ``name``: its manifest saying
    ``running`` and its hidden temporary files (the table, the waiting signals)."""
    host = socket.gethostname() if host is None else host
    record = {"jampin": "0.1.0", "host": host, "pid": pid, "pid_start": start,
              "command": ["sweep", name], "started": "2026-12-22T10:00:00+00:00",
              "status": "running", "files": []}
    (folder / f"{name}_sweep.manifest.json").write_text(json.dumps(record))
    tag = part_tag(host, pid)
    parts = [
        folder / f".{name}_sweep.csv.{tag}.a1b2c3d4.part",
        folder / f".jampin-signals.{tag}.e5f6g7h8.part",
    ]
    for k, part in enumerate(parts):
        part.write_bytes(b"x" * 1000 * (k + 1))
    return parts


def test_a_dead_runs_leftovers_are_removed_a_live_runs_and_another_hosts_are_not(tmp_path):
    dead = killed_run(tmp_path, "dead", ended_pid())
    live = killed_run(tmp_path, "live", os.getpid(), start=process_start(os.getpid()))  # this test
    remote = killed_run(tmp_path, "remote", ended_pid(), host="another-host")
    gone = {p.name for p in dead} | {"dead_sweep.manifest.json"}
    untouched = {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.name not in gone}
    run = jampin(*SHORT, "--out", str(tmp_path))
    assert run.returncode == 5, run.stderr
    assert run.stderr.splitlines()[0] == (
        f"jampin: {tmp_path}: removed 2 temporary files (3.0 kB) left by a dead run "
        f"(pid {json.loads((tmp_path / 'dead_sweep.manifest.json').read_text())['pid']}, "
        "dead_sweep.manifest.json)"
    )
    assert not any(p.exists() for p in dead)
    assert all(p.exists() for p in live + remote)
    assert {name: (tmp_path / name).read_bytes() for name in untouched} == untouched
    marked = json.loads((tmp_path / "dead_sweep.manifest.json").read_text())
    assert marked["status"] == "died" and "cleaned" in marked
    again = jampin(*SHORT, "--out", str(tmp_path))  # nothing dead is left: nothing said
    assert again.returncode == 5 and "removed" not in again.stderr


def test_a_reused_pid_or_a_zombie_is_not_the_run(tmp_path):
    me, start = os.getpid(), process_start(os.getpid())
    assert start is not None and process_alive(me, start) and process_alive(me, None)
    assert not process_alive(me, start + 1)  # the pid now names another process: the run is dead
    assert not process_alive(ended_pid(), None)
    child = subprocess.Popen([sys.executable, "-c", ""])
    os.waitid(os.P_PID, child.pid, os.WEXITED | os.WNOWAIT)  # ended, not reaped: a zombie
    try:
        assert not process_alive(child.pid, None)
    finally:
        child.wait()


def test_temporary_files_carry_their_process(tmp_path):
    descriptor, path = make_part(tmp_path, "table.csv")
    os.close(descriptor)
    assert path.name.startswith(f".table.csv.{part_tag()}.") and tag_of(path.name) == part_tag()
    assert tag_of("table.csv") is None and tag_of(".x.part") is None
    assert part_tag("a.b.example", 12) == "a_b_example-12"  # one dot-separated field
