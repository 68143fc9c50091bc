"""Sweeps on executors: process pools and a local Dask cluster, with a worker killed mid-run."""

from __future__ import annotations

import json
import os
import signal
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from test_compliance import wiping  # noqa: F401  (the UR5 wiping scene, a fixture)

import jampin
from jampin.cli.main import main
from jampin.files.scene_file import resolve
from jampin.files.scene_file_sweep import SceneFileSweep
from jampin.scenes import peg_in_hole

RECIPE = jampin.SceneRecipe(peg_in_hole, {"mu": 0.3, "compliance_height": 0.25})
CHUNK = 250


@pytest.fixture(scope="module")
def tilts() -> np.ndarray:
    return np.linspace(*peg_in_hole().default_range, 3000)


@pytest.fixture(scope="module")
def serial(tilts: np.ndarray) -> jampin.Sweep:
    return jampin.sweep(RECIPE, tilts, chunk=CHUNK, progress=False)


@dataclass(frozen=True)
class StallOnce:
    """The recipe's scene, except that the chunk starting at ``trigger`` stalls the first time.

    Its worker writes its process id to ``marker`` and waits to be killed; when
    the chunk is retried the marker exists and the chunk runs normally.
    """

    recipe: jampin.SceneRecipe
    trigger: float
    marker: str

    def analyze_batch(self, s: np.ndarray) -> jampin.BatchResult:
        if s[0] == self.trigger and not os.path.exists(self.marker):
            Path(self.marker + ".tmp").write_text(str(os.getpid()))
            os.replace(self.marker + ".tmp", self.marker)
            time.sleep(120)
        return self.recipe.analyze_batch(s)


def kill_when_stalled(marker: Path) -> threading.Thread:
    """A thread that SIGKILLs the process whose id appears in ``marker``."""

    def watch() -> None:
        deadline = time.monotonic() + 60
        while not marker.exists() and time.monotonic() < deadline:
            time.sleep(0.02)
        if marker.exists():
            os.kill(int(marker.read_text()), signal.SIGKILL)

    thread = threading.Thread(target=watch, daemon=True)
    thread.start()
    return thread


def assert_same(run: jampin.Sweep, reference: jampin.Sweep) -> None:
    assert run.verdicts == reference.verdicts
    assert (run.matrix_rows, run.matrix_columns) == (reference.matrix_rows, reference.matrix_columns)
    assert run.intensity_labels == reference.intensity_labels
    for name in ("s", "margins", "intensities", "position_efforts", "jamming_matrices",
                 "failed_condition", "statics_condition"):
        np.testing.assert_array_equal(getattr(run, name), getattr(reference, name), err_msg=name)


def test_serial_sweep_has_both_verdicts(serial):
    # The comparison below would be weak on a constant sweep.
    assert {jampin.Verdict.IMPOSSIBLE, jampin.Verdict.POSSIBLE} <= set(serial.verdicts)


def test_process_pool_sweep_equals_serial_and_streams_to_disk(tilts, serial, tmp_path):
    with ProcessPoolExecutor(2) as executor:
        run = jampin.sweep(RECIPE, tilts, chunk=CHUNK, progress=False, executor=executor, out=tmp_path)
    assert_same(run, serial)
    assert_same(jampin.Sweep.load(tmp_path), serial)


def test_thread_pool_sweep_equals_serial(tilts, serial):
    # Each thread builds its own scene (an analyzer owns its pin.Data).
    with ThreadPoolExecutor(3) as executor:
        run = jampin.sweep(RECIPE, tilts, chunk=CHUNK, progress=False, executor=executor)
    assert_same(run, serial)


def test_scene_file_sweep_on_a_process_pool_equals_serial():
    # A per-value callable: the scene file is loaded and built once in each worker.
    analyze = SceneFileSweep(resolve("peg_in_hole"), "mu_wall", {})
    values = np.linspace(0.0, 1.0, 24)
    serial = jampin.sweep(analyze, values, progress=False)
    with ProcessPoolExecutor(2) as executor:
        run = jampin.sweep(analyze, values, progress=False, executor=executor)
    assert len(set(serial.verdicts)) > 1
    assert_same(run, serial)


def test_renewed_pool_retries_the_chunk_of_a_killed_worker(tilts, serial, tmp_path):
    marker = tmp_path / "pid"
    work = StallOnce(RECIPE, float(tilts[4 * CHUNK]), str(marker))
    killer = kill_when_stalled(marker)
    pool = jampin.ProcessPool(2)
    try:
        run = jampin.sweep(work, tilts, chunk=CHUNK, progress=False, executor=pool)
    finally:
        pool.shutdown()
    killer.join(1)
    assert marker.exists()  # the worker really was killed mid-chunk
    assert_same(run, serial)


def test_plain_process_pool_with_a_killed_worker_raises_worker_error(tilts, tmp_path):
    marker = tmp_path / "pid"
    work = StallOnce(RECIPE, float(tilts[2 * CHUNK]), str(marker))
    kill_when_stalled(marker)
    out = tmp_path / "out"
    with ProcessPoolExecutor(2) as executor:
        with pytest.raises(jampin.exceptions.WorkerError, match="worker process died") as raised:
            jampin.sweep(work, tilts, chunk=CHUNK, progress=False, executor=executor, out=out)
    assert raised.value.total == len(tilts) // CHUNK
    assert not any(out.iterdir())  # no partial arrays left behind


def test_unpicklable_work_on_a_process_pool_is_an_input_error(tilts):
    with ProcessPoolExecutor(1) as executor:
        with pytest.raises(jampin.InputError, match="SceneRecipe"):
            jampin.sweep(peg_in_hole(), tilts, executor=executor, progress=False)


def test_input_error_in_a_worker_reaches_the_caller_with_its_fields(tilts):
    bad = jampin.SceneRecipe(peg_in_hole, {"d": 1.5, "D": 1.0})
    with ProcessPoolExecutor(1) as executor:
        with pytest.raises(jampin.InputError, match="smaller than hole width") as raised:
            jampin.sweep(bad, tilts[:10], executor=executor, progress=False)
    assert raised.value.what == "d"


@pytest.fixture(scope="module")
def dask_client():
    import cloudpickle
    import distributed  # the test extra installs it: a missing Dask must fail, not skip

    # Dask's workers are spawned: they unpickle this module's StallOnce by value.
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    with distributed.LocalCluster(
        processes=True, n_workers=2, threads_per_worker=1, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        yield client
    cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


def test_dask_sweep_equals_serial(dask_client, tilts, serial):
    run = jampin.sweep(RECIPE, tilts, chunk=CHUNK, progress=False, executor=dask_client.get_executor())
    assert_same(run, serial)
    assert_same(jampin.sweep(RECIPE, tilts, chunk=CHUNK, progress=False, executor=dask_client), serial)


def test_dask_retries_the_chunk_of_a_killed_worker(dask_client, tilts, serial, tmp_path):
    marker = tmp_path / "pid"
    work = StallOnce(RECIPE, float(tilts[5 * CHUNK]), str(marker))
    workers = set(dask_client.run(os.getpid).values())
    killer = kill_when_stalled(marker)
    run = jampin.sweep(work, tilts, chunk=CHUNK, progress=False, executor=dask_client.get_executor())
    killer.join(1)
    assert int(marker.read_text()) in workers  # a worker process of the cluster was killed
    assert_same(run, serial)


def test_role_search_on_a_process_pool_equals_serial(wiping):
    model, contacts, q, v, tau = wiping
    serial = jampin.search_roles(model, contacts, q, v, tau=tau)
    with ProcessPoolExecutor(2) as executor:
        run = jampin.search_roles(model, contacts, q, v, tau=tau, executor=executor)
    assert [a.effort for a in run.tried] == [a.effort for a in serial.tried]
    assert [a.verdict for a in run.tried] == [a.verdict for a in serial.tried]
    np.testing.assert_array_equal(
        [a.impossibility_margin for a in run.tried], [a.impossibility_margin for a in serial.tried]
    )
    assert [a.effort for a in run.impossible] == [a.effort for a in serial.impossible]
    assert run.counts == serial.counts and serial.counts["impossible"] > 0


def sweep_json(capsys, *options: str) -> tuple[int, dict]:
    code = main(["sweep", "peg_in_hole", "--param", "phi=0.02:0.3:40", "--json", "--no-progress", *options])
    document = json.loads(capsys.readouterr().out)
    document.pop("seconds")
    for result in document["results"]:
        result.pop("seconds", None)
    return code, document


def test_command_with_workers_and_with_a_scheduler_prints_the_serial_sweep(capsys, dask_client):
    reference = sweep_json(capsys)
    assert {"impossible", "possible"} <= set(reference[1]["verdicts"])
    assert sweep_json(capsys, "--workers", "2") == reference
    assert sweep_json(capsys, "--scheduler", dask_client.scheduler.address) == reference


def test_command_refuses_zero_workers(capsys):
    assert main(["sweep", "peg_in_hole", "--workers", "0"]) == 2
    assert "--workers 0: must be at least 1" in capsys.readouterr().err
