"""A scene file is read once: a sweep's workers get its text and SHA-256, never the path to read again.

Before, each worker reloaded the file by path and modification time for every chunk:
a file replaced during a sweep mixed two scenes (a spurious boundary) under a manifest
saying ``complete`` with the first file's hash. Here the file is replaced from inside
the run (after the first chunk arrived; when the CSV is written; between building the
recipe and running its chunks), on a real :class:`jampin.ProcessPool`.
"""

from __future__ import annotations

import hashlib
import json
import os
import pickle
from dataclasses import replace
from functools import partial
from pathlib import Path

import numpy as np
import pytest

import jampin
from jampin.cli.manifest import OutputRun
from jampin.cli.output import sweep_outputs
from jampin.cli.sweep import stream_sweep, sweep_function
from jampin.exceptions import SceneTextError
from jampin.files.scene_file import SceneSource, bundled_files, load, loads
from jampin.files.scene_file_sweep import SceneFileSweep
from jampin.files.trajectory_files import load_trajectory, write_trajectory
from jampin.plan.executor import map_chunks
from jampin.plan.sweep import chunked

BLOCK = bundled_files()["block_in_palm"].read_text()
FIRST = BLOCK  # mu = 0.5: impossible up to x = 3/4, not-stable after
SECOND = BLOCK.replace("mu = 0.5 ", "mu = 0.9 ")  # not-stable from x = 0.1 or so
S = np.linspace(0.05, 1.5, 2000)  # 100 chunks of 20: most are sent after the first returns


def digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def replace_file(path: Path, text: str) -> None:
    """Replace ``path`` as an editor does (a new file renamed over it), with a later mtime."""
    stat = path.stat()
    path.with_suffix(".new").write_text(text)
    os.utime(path.with_suffix(".new"), ns=(stat.st_atime_ns, stat.st_mtime_ns + 10**9))
    os.replace(path.with_suffix(".new"), path)


def verdicts(text: str, folder: Path) -> list[jampin.Verdict]:
    """The sweep over :data:`S` of ``text`` alone (no executor), from its own file."""
    path = folder / f"{digest(text)[:8]}.toml"
    path.write_text(text)
    return stream_sweep(load(path), "x", S, {}, False, assemble=True).swept.verdicts


@pytest.fixture(scope="module")
def references(tmp_path_factory) -> tuple[list[jampin.Verdict], list[jampin.Verdict]]:
    folder = tmp_path_factory.mktemp("references")
    first, second = verdicts(FIRST, folder), verdicts(SECOND, folder)
    assert sum(a != b for a, b in zip(first, second)) > 500  # a mix would show
    return first, second


class ReplaceAfterFirstBlock:
    """A consumer of the sweep's blocks that replaces the scene file when the first block arrives."""

    def __init__(self, path: Path, text: str) -> None:
        self.path, self.text, self.rows_before = path, text, None

    def start(self, layout) -> None:
        pass

    def add(self, block) -> None:
        if self.rows_before is None:
            self.rows_before = block.first + len(block.codes)
            replace_file(self.path, self.text)


def test_a_file_replaced_mid_sweep_leaves_every_row_from_the_first_text(tmp_path, references):
    path = tmp_path / "scene.toml"
    path.write_text(FIRST)
    file = load(path)
    swap = ReplaceAfterFirstBlock(path, SECOND)
    out = tmp_path / "out"
    manifest = OutputRun(out, file.name, "_sweep", ["sweep"], {file.name: file.source}, {})
    with manifest, jampin.ProcessPool(2) as pool:
        run = stream_sweep(file, "x", S, {}, False, pool, assemble=True, consumers=[swap])
    assert swap.rows_before is not None and swap.rows_before < len(S) // 2  # replaced mid-run
    assert path.read_text() == SECOND
    assert run.swept.verdicts == references[0]  # before: rows of both scenes
    manifest = json.loads((out / "block_in_palm_sweep.manifest.json").read_text())
    assert manifest["status"] == "complete"
    assert manifest["scene_files"]["block_in_palm"]["sha256"] == digest(FIRST) == file.source.sha256


def test_the_command_s_sweep_and_refinement_use_the_first_text_after_the_csv(tmp_path):
    # The file is replaced when the CSV is complete, before the boundaries are refined
    # (before: the refinement re-read the file and refined the second scene's boundary).
    path = tmp_path / "scene.toml"
    path.write_text(FIRST)
    file = load(path)
    s = np.linspace(0.2, 0.9, 8)
    done, search = sweep_outputs(
        file, "x", s, {}, False, tmp_path, workers=2, assemble=True,
        written=lambda csv: replace_file(path, SECOND),
    )
    assert path.read_text() == SECOND
    assert [b.s for b in search.boundaries] == pytest.approx([0.75], abs=1e-8)
    rows = (tmp_path / "block_in_palm_sweep.csv").read_text().splitlines()[1:]
    assert [r.split(",")[1] for r in rows] == [v.value for v in done.swept.verdicts]
    assert {v.value for v in done.swept.verdicts} == {"impossible", "not-stable"}


def test_the_recipe_carries_the_text_and_workers_never_read_the_file(tmp_path, references):
    path = tmp_path / "scene.toml"
    path.write_text(FIRST)
    recipe = sweep_function(load(path), "x", {})
    assert recipe.source.text == FIRST and recipe.source.sha256 == digest(FIRST)
    assert recipe.path == path.resolve() and pickle.loads(pickle.dumps(recipe)) == recipe
    path.unlink()  # and a different scene in its place for the second half
    codes = []
    with jampin.ProcessPool(2) as pool:
        for k, chunk in enumerate(map_chunks(pool, partial(SceneFileSweep.chunk, recipe), chunked(S, 20))):
            codes += chunk.part.codes.tolist()
            if k == 0:
                path.write_text(SECOND)
    reference = stream_sweep(loads(SceneSource.of_text(FIRST, path)), "x", S, {}, False, assemble=True)
    assert codes == reference.swept.verdict_codes.tolist()
    assert reference.swept.verdicts == references[0]


def test_an_altered_text_in_a_recipe_is_refused_in_the_worker(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(FIRST)
    recipe = sweep_function(load(path), "x", {})
    altered = SceneFileSweep(replace(recipe.source, text=SECOND), "x", {})  # the first text's hash
    refused = pytest.raises(SceneTextError, match="altered on its way, refused")
    with jampin.ProcessPool(1) as pool, refused as raised:
        list(map_chunks(pool, partial(SceneFileSweep.chunk, altered), chunked(S[:40], 20)))
    assert (raised.value.expected, raised.value.actual) == (digest(FIRST), digest(SECOND))
    assert raised.value.file == str(path.resolve())
    with pytest.raises(SceneTextError):  # the per-value path too, not re-worded as "at x = ..."
        altered(0.3)
    with pytest.raises(SceneTextError):
        loads(replace(SceneSource.of_text(FIRST, path), text=FIRST + "\n"))


def test_a_text_keeps_its_path_for_the_files_next_to_it(tmp_path):
    model = load(bundled_files()["block_in_palm"]).analyzer().model
    t = np.linspace(0.0, 0.5, 6)
    q = np.column_stack([0.3 + t, 0 * t, 1 + 0 * t, 0 * t, np.arctan2(1.0, 0.3 + t)])
    write_trajectory(tmp_path / "push.csv", model, t, q)
    text = FIRST.replace("[plan]\n", '[plan]\ntrajectory = "push.csv"\n')
    file = loads(SceneSource.of_text(text, tmp_path / "scene.toml"))  # no scene.toml on disk
    named, _, _ = file.trajectory_plan(file.build())
    assert named == tmp_path / "push.csv"


def test_a_trajectory_file_s_hash_is_of_the_bytes_its_samples_came_from(tmp_path):
    model = load(bundled_files()["block_in_palm"]).analyzer().model
    t = np.linspace(0.0, 0.5, 6)
    q = np.column_stack([0.3 + t, 0 * t, 1 + 0 * t, 0 * t, np.arctan2(1.0, 0.3 + t)])
    for name in ("push.csv", "push.npz"):
        path = write_trajectory(tmp_path / name, model, t, q)
        read = load_trajectory(path, model)
        assert read.sha256 == hashlib.sha256(path.read_bytes()).hexdigest()
        np.testing.assert_array_equal(read.q, q)
