"""What ``jampin`` writes into ``--out`` can be relied on; hostile input exits 2 at once.

Scene names that try to leave ``--out``, the manifest, and sizes or expressions
that used to exhaust memory or hang run through :func:`jampin.cli.main.main` in this
process; Ctrl-C and two sweeps into one folder run ``python -m jampin`` in
subprocesses, as a user runs it.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from jampin.files.scene_file import MAX_SAMPLES, bundled_files

BLOCK = bundled_files()["block_in_palm"]


def jampin(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "jampin", *args],
        capture_output=True,
        text=True,
        cwd=tempfile.gettempdir(),
        check=False,
        timeout=300,
    )


def run_main(capsys, *args: str) -> subprocess.CompletedProcess:
    """``jampin ARGS`` through :func:`jampin.cli.main.main` here; output captured."""
    from jampin.cli.main import main

    code = main(list(args))
    captured = capsys.readouterr()
    return subprocess.CompletedProcess(list(args), code, captured.out, captured.err)


def start(*args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "jampin", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tempfile.gettempdir(),
    )


def renamed(tmp_path: Path, name: str) -> Path:
    path = tmp_path / "scene.toml"
    path.write_text(BLOCK.read_text().replace('name = "block_in_palm"', f"name = {name!r}", 1))
    return path


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.mark.parametrize(
    "name, stem",
    [
        ("../x", "x"),
        ("/absolute/x", "absolute_x"),
        ("sub/dir/x", "sub_dir_x"),
        ("y" * 300, "y" * 100),
    ],
)
def test_scene_names_cannot_leave_out(tmp_path, capsys, name, stem):
    out = tmp_path / "a" / "out"
    (tmp_path / "files").mkdir()
    scene = renamed(tmp_path / "files", name)
    run = run_main(capsys, "sweep", str(scene), "--param", "x=0.3:0.4:3", "--out", str(out))
    assert run.returncode == 0, run.stderr
    written = sorted(p.name for p in out.iterdir())
    assert written == [f"{stem}_sweep.csv", f"{stem}_sweep.manifest.json", f"{stem}_sweep.png"]
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["out"]  # nothing beside out
    assert not Path("/absolute").exists()
    if name == "../x":
        run = run_main(capsys, "analyze", str(scene), "--out", str(out))
        assert run.returncode == 0, run.stderr
        assert (out / f"{stem}.png").is_file() and (out / f"{stem}.manifest.json").is_file()
        assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["out"]


def test_the_manifest_lists_version_scene_hash_parameters_and_files(tmp_path, capsys):
    run = run_main(
        capsys, "sweep", "block_in_palm", "--param", "x=0.2:0.9:8", "--out", str(tmp_path)
    )
    assert run.returncode == 5, run.stderr
    manifest = json.loads((tmp_path / "block_in_palm_sweep.manifest.json").read_text())
    assert manifest["jampin"] == "0.1.0" and manifest["status"] == "complete"
    assert manifest["command"] == [
        "sweep",
        "block_in_palm",
        "--param",
        "x=0.2:0.9:8",
        "--out",
        str(tmp_path),
    ]
    assert manifest["scene_files"]["block_in_palm"]["sha256"] == digest(BLOCK)
    assert manifest["parameters"] == {"mu": 0.5, "alpha": 1.0, "beta": 2.0}
    assert manifest["sweep"] == {"parameter": "x", "samples": 8, "from": 0.2, "to": 0.9}
    files = {f["name"]: f for f in manifest["files"]}
    assert set(files) == {"block_in_palm_sweep.csv", "block_in_palm_sweep.png"}
    for name, entry in files.items():
        assert entry["sha256"] == digest(tmp_path / name)
        assert entry["bytes"] == (tmp_path / name).stat().st_size


def test_ctrl_c_exits_130_with_one_line_and_no_partial_file(tmp_path):
    earlier = jampin("sweep", "block_in_palm", "--param", "x=0.2:0.9:4", "--out", str(tmp_path))
    assert earlier.returncode == 5, earlier.stderr
    table = tmp_path / "block_in_palm_sweep.csv"
    manifest = tmp_path / "block_in_palm_sweep.manifest.json"
    before = digest(table)
    started = json.loads(manifest.read_text())["started"]
    run = start("sweep", "block_in_palm", "--param", "x=0.05:1.5:1000000", "--out", str(tmp_path))
    deadline = time.monotonic() + 120
    while json.loads(manifest.read_text())["status"] != "running":  # the new run has begun
        assert run.poll() is None and time.monotonic() < deadline
        time.sleep(0.05)
    time.sleep(0.5)  # into the sweep (a million samples take many seconds)
    run.send_signal(signal.SIGINT)
    out, err = run.communicate(timeout=120)
    assert run.returncode == 130
    assert err == "jampin: interrupted\n" and out == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["block_in_palm_sweep.csv", "block_in_palm_sweep.png", manifest.name]
    )  # no temporary or partial file
    assert digest(table) == before  # the earlier table, whole
    record = json.loads(manifest.read_text())
    assert record["status"] == "interrupted" and record["started"] >= started
    assert record["files"] == []  # so the earlier files are marked as not this run's


def test_concurrent_sweeps_into_one_folder_never_interleave_rows(tmp_path):
    for trial in range(2):  # unprotected writes interleaved in 3 of 10 trials
        runs = [
            start("sweep", "block_in_palm", "--param", f"x=0.1:0.7:{n}", "--out", str(tmp_path))
            for n in (40, 41)
        ]
        for run in runs:
            run.communicate(timeout=300)
            assert run.returncode == 0
        rows = list(csv.DictReader((tmp_path / "block_in_palm_sweep.csv").open()))
        assert len(rows) in (40, 41)
        expected = np.linspace(0.1, 0.7, len(rows))
        assert [float(r["x"]) for r in rows] == expected.tolist()
        assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_sizes_and_expressions_that_exhausted_memory_or_hung_exit_2(tmp_path, capsys):
    run = run_main(capsys, "sweep", "block_in_palm", "--param", "x=0.1:0.5:1e12")
    assert run.returncode == 2
    assert f"1000000000000 samples are more than the {MAX_SAMPLES}" in run.stderr
    path = tmp_path / "big.toml"
    path.write_text(BLOCK.read_text().replace("samples = 30", "samples = 1000000000000"))
    for command in ("analyze", "describe"):  # the file is refused as it loads, without the values
        run = run_main(capsys, command, str(path))
        assert run.returncode == 2 and "sweep.samples: 1000000000000 samples" in run.stderr
    path.write_text(BLOCK.read_text().replace('mu = "mu"', 'mu = "9 ** 9 ** 9"', 1))
    run = run_main(capsys, "analyze", str(path))
    assert run.returncode == 2 and "contacts[0].mu: expression" in run.stderr, run.stderr
    assert run.stderr.count("\n") == 1 and "Traceback" not in run.stderr


def test_the_table_is_written_before_the_refinement(tmp_path, capsys, monkeypatch):
    """Ctrl-C during the boundary refinement: the sweep's CSV is already whole and listed."""
    import jampin.cli.sweep

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(jampin.cli.sweep, "find_boundaries", interrupted)
    run = run_main(
        capsys, "sweep", "block_in_palm", "--param", "x=0.2:0.9:8", "--out", str(tmp_path)
    )
    assert run.returncode == 130
    assert run.stderr.splitlines() == [
        f"wrote {tmp_path / 'block_in_palm_sweep.csv'}",
        "jampin: interrupted",
    ]
    rows = list(csv.DictReader((tmp_path / "block_in_palm_sweep.csv").open()))
    assert [float(r["x"]) for r in rows] == np.linspace(0.2, 0.9, 8).tolist()
    manifest = json.loads((tmp_path / "block_in_palm_sweep.manifest.json").read_text())
    assert manifest["status"] == "interrupted"
    assert [f["name"] for f in manifest["files"]] == ["block_in_palm_sweep.csv"]


def test_trajectory_files_stay_in_out_and_have_a_manifest(tmp_path, capsys):
    from jampin.files.trajectory_files import write_trajectory
    from jampin.scenes import block_in_palm

    t = np.linspace(0.0, 0.5, 6)
    x = 0.3 + 0.7 * t
    q = np.column_stack([x, 0 * x, 1 + 0 * x, 0 * x, np.arctan2(1.0, x)])
    trajectory = write_trajectory(tmp_path / "push.npz", block_in_palm().analyzer.model, t, q)
    scene = renamed(tmp_path, "../x")
    out = tmp_path / "a" / "out"
    run = run_main(capsys, "trajectory", str(scene), str(trajectory), "--out", str(out))
    assert run.returncode == 0, run.stderr
    assert sorted(p.name for p in out.iterdir()) == [
        "x_trajectory.csv",
        "x_trajectory.manifest.json",
        "x_trajectory.png",
    ]
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["out"]
    manifest = json.loads((out / "x_trajectory.manifest.json").read_text())
    assert manifest["status"] == "complete"
    assert manifest["trajectory"]["sha256"] == digest(trajectory)
    assert {f["name"] for f in manifest["files"]} == {"x_trajectory.csv", "x_trajectory.png"}


# Ctrl-C at a chosen moment, without racing the machine's load: the command runs in a subprocess
# that first wraps one function of a dependency so that it sends SIGINT to its own process when
# it is first called (before or after the real call). The interrupt then lands exactly there,
# however slow the machine is.
INTERRUPTED_RUN = """
import importlib, os, runpy, signal, sys
target, when, argv = sys.argv[1], sys.argv[2], sys.argv[3:]
fired = []
def interrupt():
    if not fired:
        fired.append(True)
        os.kill(os.getpid(), signal.SIGINT)
if target == "import:pinocchio":  # while the package still imports its dependencies
    class Finder:
        def find_spec(self, name, path=None, target=None):
            if name == "pinocchio":
                interrupt()
            return None
    sys.meta_path.insert(0, Finder())
else:
    module_name, attribute = target.split(":")
    owner_name, _, name = attribute.rpartition(".")
    owner = importlib.import_module(module_name)
    owner = getattr(owner, owner_name) if owner_name else owner
    original = owner.__dict__[name]
    function = original.__func__ if isinstance(original, classmethod) else original
    def wrapped(*args, **kwargs):
        if when == "before" or (when == "cached" and caching(*args)):
            interrupt()
        result = function(*args, **kwargs)
        if when == "after":
            interrupt()
        return result
    setattr(owner, name, classmethod(wrapped) if isinstance(original, classmethod) else wrapped)
def caching(cls, ll_module, buf):  # the object code of a kernel numba caches (not of its helpers)
    library = getattr(ll_module, "_CPUCodeLibrary__library", None)
    return bool(getattr(library, "_object_caching_enabled", False))
sys.argv = ["jampin", *argv]
runpy.run_module("jampin", run_name="__main__")
"""


def interrupted_run(target: str, when: str, args: list[str], env: dict | None = None) -> subprocess.CompletedProcess:
    """The command ``jampin ARGS`` interrupted when ``target`` (``module:attribute``) is first called."""
    return subprocess.run(
        [sys.executable, "-c", INTERRUPTED_RUN, target, when, *args],
        capture_output=True, text=True, timeout=600, cwd=tempfile.gettempdir(), env=env,
    )


def test_ctrl_c_while_still_importing_exits_130_with_one_line(tmp_path):
    # Importing Pinocchio, coal and numba takes seconds; a signal in that window used to print
    # a traceback from inside the imports. (A signal after them meets the command's own handler,
    # with the same line and code.)
    run = interrupted_run("import:pinocchio", "before",
                          ["sweep", "block_in_palm", "--param", "x=0.05:1.5:1000000", "--out", str(tmp_path)])
    assert (run.returncode, run.stderr, run.stdout) == (130, "jampin: interrupted\n", ""), run.stderr[-3000:]
    assert not list(tmp_path.iterdir())


def test_a_library_user_interrupted_while_importing_gets_the_exception():
    from jampin.cli.exit_codes import EXIT_INTERRUPTED
    from jampin.cli.interrupt import EXIT_INTERRUPTED as EARLY
    from jampin.cli.interrupt import running_as_command

    assert EARLY == EXIT_INTERRUPTED
    assert not running_as_command()  # pytest is not the jampin command: the exception propagates


@pytest.mark.parametrize("target, when", [
    # inside the callback LLVM makes into Python when object code is ready: Python reports the
    # KeyboardInterrupt as "Exception ignored" and drops it, leaving numba's library half-built
    # (its next use raises "no compiled object yet")
    ("numba.core.codegen:CPUCodeLibrary._object_compiled_hook", "cached"),
    # in numba's compiler itself (Python code: the interrupt propagates)
    ("numba.core.compiler:compile_extra", "before"),
    # while numba writes a compiled kernel to its cache: the data file is written, not its index
    ("jampin.compiled:CheckedFiles._save_data", "after"),
])
def test_ctrl_c_while_numba_compiles_exits_130_with_one_line(tmp_path, target, when):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))  # empty: numba compiles
    run = interrupted_run(target, when, ["sweep", "block_in_palm", "--param", "x=0.05:1.5:1000000",
                                         "--out", str(tmp_path / "out")], env)
    assert (run.returncode, run.stderr, run.stdout) == (130, "jampin: interrupted\n", ""), run.stderr[-3000:]
    assert not list((tmp_path / "out").glob("*.csv"))  # no table from an interrupted run
    if "caching" in target:  # what the interrupted save left in the cache does not break the next run
        again = subprocess.run(
            [sys.executable, "-m", "jampin", "analyze", "block_in_palm", "--set", "x=0.3"],
            capture_output=True, text=True, timeout=600, cwd=tempfile.gettempdir(), env=env,
        )
        assert again.returncode == 0 and "impossible" in again.stdout, again.stderr[-3000:]


def test_a_reader_that_closes_early_gets_exit_141_never_impossible():
    """``jampin sweep ... --json | head``: the JSON of 20,000 samples is far larger than the
    pipe's buffer, so the writer meets the closed pipe whatever the timing; exit 141 (128 +
    SIGPIPE), not 0, which would say "impossible everywhere" about verdicts nobody read."""
    run = start("sweep", "block_in_palm", "--param", "x=0.05:0.7:20000", "--json")
    assert run.stdout.read(100)  # the answer has started
    run.stdout.close()
    run.wait(timeout=300)
    err = run.stderr.read()
    assert run.returncode == 141, err[-2000:]
    assert "Traceback" not in err
