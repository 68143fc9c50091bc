"""Chunks of work on any :class:`concurrent.futures.Executor`: in order, retried, with progress.

:func:`map_chunks` is the one way jampin hands work to workers (sweeps, the
role search, trajectory checks): it submits ``work(chunk)`` for each chunk,
keeps a bounded number in flight, and yields the results in chunk order as
soon as each is ready, so callers can stream them to disk. The work and the
chunks must pickle (a scene is rebuilt in the worker from a
:class:`jampin.plan.recipes.SceneRecipe`; a ``pin.Model`` pickles, a
:class:`jampin.JamAnalyzer` does not).

When a worker dies:

* a Dask executor (``distributed.Client(...).get_executor()``) reschedules the
  chunk on another worker by itself;
* a :class:`ProcessPool` (what ``workers=N`` makes) is renewed and the chunks
  not yet done are sent again, at most ``retries`` times;
* any other executor that breaks (e.g. a plain
  :class:`concurrent.futures.ProcessPoolExecutor`, which cannot be renewed)
  raises :class:`jampin.exceptions.WorkerError`; nothing is silently dropped.

Errors raised by the work itself (bad input, a :class:`jampin.JampinError`)
reach the caller unchanged and are never retried.
"""

from __future__ import annotations

import os
import pickle
import sys
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, BrokenExecutor, Executor, Future, wait
from typing import TYPE_CHECKING, TypeVar

from jampin.exceptions import InputError, WorkerError
from jampin.plan.interrupt_flag import raise_if_interrupted

if TYPE_CHECKING:
    from tqdm import tqdm

Chunk = TypeVar("Chunk")
Part = TypeVar("Part")

IN_FLIGHT = 32  # chunks submitted ahead of the one to yield next


class ProcessPool(Executor):
    """A pool of ``workers`` processes that :func:`map_chunks` renews if one dies.

    A :class:`concurrent.futures.ProcessPoolExecutor` whose worker process is
    killed is broken for good (every pending future raises
    ``BrokenProcessPool``); this wrapper replaces it with a fresh pool.

    Args:
        workers: number of worker processes.
    """

    def __init__(self, workers: int) -> None:
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise InputError("workers", f"must be a positive integer, got {workers!r}")
        from concurrent.futures import ProcessPoolExecutor  # multiprocessing: only for a pool

        self.workers = workers
        self._pool = ProcessPoolExecutor(workers)

    def submit(self, fn: Callable, /, *args, **kwargs) -> Future:
        return self._pool.submit(fn, *args, **kwargs)

    def renew(self) -> None:
        """Drop the (broken) pool and start a fresh one of the same size."""
        from concurrent.futures import ProcessPoolExecutor

        self._pool.shutdown(wait=False, cancel_futures=True)
        self._pool = ProcessPoolExecutor(self.workers)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self._pool.shutdown(wait=wait, cancel_futures=cancel_futures)


def progress_bar(total: int, enabled: bool | None = None, label: str = "sweep") -> tqdm | NoBar:
    """A tqdm bar on stderr counting configurations, with rate and time left
    (a :class:`NoBar` when not shown: tqdm is then not even imported).

    Args:
        total: number of configurations.
        enabled: show it (default: when stderr is a terminal).
        label: text before the bar.
    """
    shown = sys.stderr.isatty() if enabled is None else bool(enabled)
    if not shown:
        return NoBar()
    from tqdm import tqdm

    return tqdm(
        total=total, desc=label, unit="config", unit_scale=total >= 10_000,
        file=sys.stderr, mininterval=0.2, **_screen(),
    )


class NoBar:
    """The progress bar that is not shown: a context manager whose ``update`` does nothing."""

    def __enter__(self) -> NoBar:
        return self

    def __exit__(self, *exception: object) -> None:
        return None

    def update(self, count: int = 1) -> None:
        """Count ``count`` more configurations (nothing to show)."""


def _screen() -> dict[str, int]:
    """Size of the terminal on stderr; 80 × 24 where unknown or reported as 0 (a bare pty),
    which would make tqdm print nothing."""
    try:
        size = os.get_terminal_size(sys.stderr.fileno())
        return {"ncols": size.columns or 80, "nrows": size.lines or 24}
    except (OSError, ValueError):
        return {"ncols": 80, "nrows": 24}


def map_chunks(
    executor: Executor | None,
    work: Callable[[Chunk], Part],
    chunks: Sequence[Chunk],
    sizes: Sequence[int] | None = None,
    progress: bool | None = None,
    label: str = "sweep",
    retries: int = 2,
) -> Iterator[Part]:
    """Yield ``work(chunk)`` for every chunk, in the order of ``chunks``.

    Args:
        executor: where to run the work; None runs it here, one chunk after the other.
            A ``distributed.Client`` stands for its ``get_executor()``.
        work: a picklable callable (a module-level function or a
            :func:`functools.partial` of one) taking one chunk.
        chunks: picklable pieces of work.
        sizes: configurations per chunk, for the progress bar (default ``len(chunk)``).
        progress: show a progress bar (default: when stderr is a terminal).
        label: text before the bar.
        retries: how many times a broken :class:`ProcessPool` is renewed.

    Raises:
        InputError: the work or a chunk does not pickle and ``executor`` is a process pool.
        WorkerError: a worker died and its executor could not retry the chunk.
    """
    chunks = list(chunks)
    sizes = [len(chunk) for chunk in chunks] if sizes is None else list(sizes)
    with progress_bar(sum(sizes), progress, label) as bar:
        if executor is None:
            for chunk, size in zip(chunks, sizes):
                part = work(chunk)
                raise_if_interrupted()  # an interrupt lost inside a C callback (numba compiling)
                bar.update(size)
                yield part
            return
        if not isinstance(executor, Executor) and callable(getattr(executor, "get_executor", None)):
            executor = executor.get_executor()  # a distributed.Client
        if _is_process_pool(executor) and chunks:
            _check_pickles(work, chunks[0])
        yield from _in_order(executor, work, chunks, sizes, bar, retries)


def _in_order(
    executor: Executor,
    work: Callable,
    chunks: list,
    sizes: list[int],
    bar: tqdm | NoBar,
    retries: int,
) -> Iterator:
    """The results of ``work`` over ``chunks`` from ``executor``, yielded in order."""
    futures: dict[int, Future] = {}
    done: dict[int, object] = {}
    following, renewals = 0, 0  # next chunk to submit, pools renewed so far
    try:
        for index in range(len(chunks)):
            while following < len(chunks) and following < index + IN_FLIGHT:
                futures[following] = _submit(executor, work, chunks[following])
                following += 1
            while index not in done:
                finished, _ = wait(list(futures.values()), return_when=FIRST_COMPLETED)
                lost = None
                for position in sorted(i for i, f in futures.items() if f in finished):
                    future = futures.pop(position)
                    error = future.exception()
                    if error is None:
                        done[position] = future.result()
                        bar.update(sizes[position])
                    elif _worker_lost(error):
                        lost = position if lost is None else lost
                        futures[position] = future  # resubmitted below, or reported
                    else:
                        raise error
                if lost is not None:
                    if not callable(getattr(executor, "renew", None)) or renewals >= retries:
                        cause = futures[lost].exception()
                        raise WorkerError(
                            lost, len(done) + index, len(chunks),
                            f"{type(cause).__name__}: {cause} (a worker process died; "
                            "jampin.ProcessPool and Dask executors retry lost chunks)",
                        ) from cause
                    renewals += 1
                    executor.renew()
                    for position in list(futures):
                        futures[position] = _submit(executor, work, chunks[position])
            futures.pop(index, None)
            raise_if_interrupted()
            yield done.pop(index)
    finally:
        for future in futures.values():
            future.cancel()


def _submit(executor: Executor, work: Callable, chunk: object) -> Future:
    """``executor.submit(work, chunk)``; a pool found broken gives a failed future instead,
    so that a break noticed at submission is handled like one noticed in a result."""
    try:
        return executor.submit(work, chunk)
    except BrokenExecutor as error:
        failed: Future = Future()
        failed.set_exception(error)
        return failed


def _worker_lost(error: BaseException) -> bool:
    """Whether ``error`` means the worker died rather than the work failing.

    ``BrokenExecutor`` covers ``BrokenProcessPool``; Dask raises ``KilledWorker``
    once it has given up rescheduling a task whose workers kept dying.
    """
    return isinstance(error, BrokenExecutor) or type(error).__name__ == "KilledWorker"


def _is_process_pool(executor: Executor) -> bool:
    """A :class:`ProcessPool` or a :class:`concurrent.futures.ProcessPoolExecutor` (whose module,
    if not loaded, made no executor: it is not imported here for the check)."""
    process = sys.modules.get("concurrent.futures.process")
    return isinstance(executor, ProcessPool) or (
        process is not None and isinstance(executor, process.ProcessPoolExecutor)
    )


def _check_pickles(work: Callable, chunk: object) -> None:
    try:
        pickle.dumps(work)
        pickle.dumps(chunk)
    except (pickle.PicklingError, AttributeError, TypeError) as error:
        raise InputError(
            "executor",
            f"the work cannot be sent to worker processes ({error}); rebuild the scene in "
            "each worker from a picklable jampin.SceneRecipe (builder + arguments) instead",
        ) from None
