"""check_trajectory on executors: the block-in-palm push on a process pool and a thread pool
gives the report of the serial run, for samples and for a callable path."""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest
from test_trajectory import T_STAR, push, push_samples

import jampin
from jampin import InputError, Verdict, check_trajectory
from jampin.scenes import block_in_palm
from jampin.scenes.block_in_palm import block_in_palm_contacts
from jampin.trajectory.check import Phase

RECIPE = jampin.SceneRecipe(block_in_palm)
SLIPPERY = jampin.SceneRecipe(block_in_palm, {"mu": 0.2})
TIMES = np.concatenate([[0.0], np.sort(np.random.default_rng(7).uniform(0.0, 1.0, 60)), [1.0]])
PHASES = [Phase(0.0), Phase(0.8, analyzer=SLIPPERY)]
CHUNK = 8  # several chunks per phase, so that both workers get some


def assert_same(run: jampin.TrajectoryReport, reference: jampin.TrajectoryReport) -> None:
    assert run.verdicts == reference.verdicts
    assert run.intervals == reference.intervals
    assert run.first_unsafe == reference.first_unsafe
    for name in ("times", "configurations", "velocities", "phases", "margins", "failed_conditions"):
        np.testing.assert_array_equal(getattr(run, name), getattr(reference, name), err_msg=name)
    assert run.matrix_entries().keys() == reference.matrix_entries().keys()
    for key, values in reference.matrix_entries().items():
        np.testing.assert_array_equal(run.matrix_entries()[key], values, err_msg=key)
    for mine, theirs in zip(run.results, reference.results):  # JamResults rebuilt from the sent batches
        assert mine.verdict is theirs.verdict
        if mine.verdict is Verdict.IMPOSSIBLE:
            assert mine.verify()
            np.testing.assert_array_equal(mine.certificate, theirs.certificate)


@pytest.fixture(scope="module")
def serial_samples() -> jampin.TrajectoryReport:
    report = check_trajectory(block_in_palm().analyzer, push_samples(TIMES), times=TIMES,
                              phases=[Phase(0.0), Phase(0.8, analyzer=block_in_palm(mu=0.2).analyzer)], chunk=CHUNK)
    assert len(set(report.verdicts)) > 1 and len(set(report.phases.tolist())) == 2  # the comparison can fail
    return report


@pytest.fixture(scope="module")
def serial_path() -> jampin.TrajectoryReport:
    report = check_trajectory(block_in_palm().analyzer, push, t_range=(0.0, 1.0), chunk=CHUNK)
    assert abs(report.first_unsafe - T_STAR) < 1e-7
    return report


def assert_serial_on(executor, serial_samples, serial_path) -> None:
    """The samples with phases, and the callable path, on ``executor`` give the serial reports."""
    with executor:
        samples = check_trajectory(RECIPE, push_samples(TIMES), times=TIMES, phases=PHASES,
                                   chunk=CHUNK, executor=executor)
        path = check_trajectory(RECIPE, push, t_range=(0.0, 1.0), chunk=CHUNK, executor=executor)
    assert_same(samples, serial_samples)
    assert_same(path, serial_path)


def test_process_pool_equals_serial(serial_samples, serial_path):
    assert_serial_on(ProcessPoolExecutor(2), serial_samples, serial_path)


def test_thread_pool_equals_serial(serial_samples, serial_path):
    # each thread builds its own analyzer from the recipe (an analyzer owns its pin.Data)
    assert_serial_on(ThreadPoolExecutor(3), serial_samples, serial_path)


def test_recipe_without_executor_equals_the_analyzer(serial_samples):
    run = check_trajectory(RECIPE, push_samples(TIMES), times=TIMES, phases=PHASES, chunk=CHUNK)
    assert_same(run, serial_samples)


def test_an_analyzer_is_no_recipe_for_an_executor():
    analyzer = block_in_palm().analyzer
    with ThreadPoolExecutor(1) as executor:
        with pytest.raises(InputError, match=r"^analyzer: .*SceneRecipe"):
            check_trajectory(analyzer, push_samples(TIMES), times=TIMES, executor=executor)
        with pytest.raises(InputError, match=r"^phases\[1\]\.analyzer: .*SceneRecipe"):
            check_trajectory(RECIPE, push_samples(TIMES), times=TIMES, executor=executor,
                             phases=[Phase(0.0), Phase(0.5, analyzer=analyzer)])
    with pytest.raises(InputError, match="chunk"):
        check_trajectory(RECIPE, push_samples(TIMES), times=TIMES, chunk=0)
    contacts = jampin.SceneRecipe(block_in_palm_contacts, {"mu": 0.5, "alpha": 1.0, "beta": 2.0})
    with pytest.raises(InputError, match="^analyzer: the recipe builds a list"):
        check_trajectory(contacts, push_samples(TIMES), times=TIMES)


def test_a_worker_error_names_the_time():
    # the block lifted off the palm in the third chunk: the worker's error names that time
    q = push_samples(TIMES)
    q[20, 1] = 0.5
    with ThreadPoolExecutor(2) as executor:
        with pytest.raises(jampin.ContactError, match="left_palm.*apart") as raised:
            check_trajectory(RECIPE, q, times=TIMES, chunk=CHUNK, executor=executor)
    assert raised.value.__notes__ == [f"(at t = {float(TIMES[20])!r} s of the trajectory)"]
