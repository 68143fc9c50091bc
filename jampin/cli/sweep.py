"""``jampin sweep``: the swept parameter, the sweep, its boundaries and its report."""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import Executor
from contextlib import contextmanager
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path

import numpy as np

from jampin.analysis.result import JamResult
from jampin.analysis.stability import StabilityFailure
from jampin.cli.exit_codes import UsageError
from jampin.exceptions import InputError
from jampin.files.scene_file import CONFIGURATION, SceneFile
from jampin.files.scene_file_sweep import SceneFileSweep, SweepChunk
from jampin.files.scene_values import check_count
from jampin.plan.boundaries import BoundarySearch, find_boundaries
from jampin.plan.boundary_scan import SampleScan
from jampin.plan.executor import ProcessPool, map_chunks
from jampin.plan.sweep import Sweep, chunked
from jampin.plan.sweep_parts import Assembly
from jampin.plan.sweep_stream import BlockConsumer, SweepStream, SweepSummary
from jampin.tolerances import BISECTION

#: Sample steps equal within this (relative) are evenly spaced.
EVEN_STEPS = 1e-9

CHUNK = 4096
"""Most values analysed in one batch (and sent to a worker at once)."""

STAMPS = "JAMPIN_STAMPS"
"""Environment variable: when set (non-empty), a sweep analysed in this process prints two lines
on stderr, ``jampin: stamp start-up T`` when the first chunk is about to be analysed (modules
imported, scene file read and built) and ``jampin: stamp first-chunk T`` when it is done (numba's
kernels loaded), T the ``time.monotonic()`` clock [s], shared by the machine's processes: the
benchmarks (``benchmarks/run.py``) time a process's start-up with it. Nothing else changes."""


def stamp(label: str) -> None:
    """Print ``jampin: stamp LABEL T`` on stderr (:data:`STAMPS`)."""
    print(f"jampin: stamp {label} {time.monotonic():.6f}", file=sys.stderr, flush=True)


def stamped(recipe: SceneFileSweep, keep: bool) -> Callable[[np.ndarray], SweepChunk]:
    """``recipe.chunk(s, keep=keep)``, the first call between the stamps of :data:`STAMPS`
    (the scene built before the first, as that chunk would build it)."""
    first = [True]

    def chunk(s: np.ndarray) -> SweepChunk:
        if not first[0]:
            return recipe.chunk(s, keep=keep)
        first[0] = False
        recipe.batch()
        stamp("start-up")
        done = recipe.chunk(s, keep=keep)
        stamp("first-chunk")
        return done

    return chunk


def parse_param(text: str, file: SceneFile) -> tuple[str, np.ndarray]:
    """``--param`` as (name, values): ``NAME=LO:HI[:N]``, ``NAME=V1,V2,...`` or ``NAME``."""
    name, sep, spec = text.partition("=")
    name = name.strip()
    choices = sorted(file.parameters) + (
        [CONFIGURATION] if file.sweep and file.sweep.parameter == CONFIGURATION else []
    )
    if name not in choices:
        raise UsageError(
            f"--param {text!r}: {name!r} is not a parameter of {file.path}; valid: {', '.join(choices) or '(none: add [parameters])'}"
        )
    if not sep:
        if file.sweep is not None and file.sweep.parameter == name:
            return name, file.sweep.values
        raise UsageError(
            f"--param {text!r}: give values, e.g. --param {name}=0.1:1.0:50 or --param {name}=0.1,0.2,0.3"
        )
    try:
        parts = [float(p) for p in spec.split(":" if ":" in spec else ",")]
        if not all(math.isfinite(p) for p in parts):
            raise ValueError
        if ":" in spec:
            if len(parts) not in (2, 3) or not parts[0] < parts[1]:
                raise ValueError
            samples = int(parts[2]) if len(parts) == 3 else 50
            if samples < 2 or (len(parts) == 3 and parts[2] != samples):
                raise ValueError
        else:
            samples = len(parts)
    except ValueError:
        raise UsageError(
            f"--param {text!r}: expected {name}=LO:HI (50 samples), {name}=LO:HI:N (N >= 2 an "
            f"integer, LO < HI, all finite) or {name}=V1,V2,..."
        ) from None
    refused = check_count(samples, "samples")
    if refused:
        raise UsageError(f"--param {text!r}: {refused}")
    if ":" in spec:
        return name, np.linspace(parts[0], parts[1], samples)
    return name, np.array(parts)


def sweep_function(
    file: SceneFile, parameter: str, fixed: Mapping[str, float]
) -> SceneFileSweep:
    """``file.sweep_function`` (picklable), its errors saying at which value of ``parameter`` they arose.

    The recipe carries the text ``file`` was parsed from (its path made absolute, for
    workers elsewhere), never a path to read again: what the workers analyse is what
    the command read and what its manifest hashes.
    """
    if file.source is None:
        raise InputError("file", "a SceneFile without its text (made by load or loads) cannot be swept")
    return SceneFileSweep(replace(file.source, path=file.source.path.resolve()), parameter, dict(fixed))


TABLE_SAMPLES = 60
"""Most samples whose table the report prints without ``--all``."""


@dataclass
class SweepRun:
    """A sweep as the command keeps it.

    Attributes:
        summary: the runs of equal verdicts (always).
        swept: the sweep's arrays, when assembled.
        failures: per value, the failed condition and where (with ``swept``).
        results: every :class:`JamResult`, when kept.
        position_labels: labels of the position coordinates.
    """

    summary: SweepSummary
    swept: Sweep | None
    failures: SweepFailures | None
    results: list[JamResult] | None
    position_labels: tuple[str, ...]


def stream_sweep(
    file: SceneFile,
    parameter: str,
    s_values: np.ndarray,
    fixed: Mapping[str, float],
    progress: bool | None,
    executor: Executor | None = None,
    *,
    keep: bool = False,
    assemble: bool = False,
    consumers: Sequence[BlockConsumer] = (),
    folder: Path | None = None,
) -> SweepRun:
    """Analyse the scene at every value of ``parameter``, in batches of :data:`CHUNK` values.

    Each chunk goes, as it arrives, to the report's counts, to ``consumers``
    (:class:`jampin.plan.sweep_stream.SweepStream`; its temporary file in ``folder``)
    and, if ``assemble``, into the sweep's arrays. With an ``executor`` the
    chunks go to its workers (the scene file is loaded and built once per
    worker) and come back in order. Without ``assemble`` or ``keep``, memory
    holds one chunk, whatever the number of values.
    """
    start = time.perf_counter()
    recipe = sweep_function(file, parameter, fixed)
    s = np.asarray(s_values, dtype=float).ravel()
    pieces = chunked(s, min(CHUNK, max(1, math.ceil(len(s) / 100))))
    assembly = Assembly(s) if assemble else None
    failures = SweepFailures() if assemble else None
    summary, stream = SweepSummary(), SweepStream(s, consumers, folder)
    results: list[JamResult] | None = [] if keep else None
    first = 0
    work = partial(SceneFileSweep.chunk, recipe, keep=keep)
    if os.environ.get(STAMPS) and executor is None:
        work = stamped(recipe, keep)
    try:
        for chunk in map_chunks(executor, work, pieces, progress=progress):
            summary.add(s[first : first + len(chunk.part)], chunk.part.codes, chunk.failures)
            stream.add(first, chunk.part)
            if assembly is not None:
                assembly.add(first, chunk.part)
                failures.extend(chunk.failures)
            first += len(chunk.part)
            if results is not None:
                results += chunk.results
        stream.finish()
    finally:
        stream.close()
    summary.seconds = time.perf_counter() - start
    swept = None if assembly is None else assembly.finish(Sweep, summary.seconds)
    return SweepRun(summary, swept, failures, results, file.analyzer(fixed).position_labels)


class SweepFailures(list):
    """Per sweep value, the failed first-order stability condition and where, or None.

    Equal failures are one shared object, so a long sweep costs a reference per value.
    """

    def __init__(self) -> None:
        super().__init__()
        self._shared: dict[tuple[int, tuple[str, ...]], StabilityFailure] = {}

    def extend(self, failures: Iterable[StabilityFailure | None]) -> None:
        shared = self._shared
        super().extend(
            None if f is None else shared.setdefault((f.condition, f.where), f) for f in failures
        )


@contextmanager
def sweep_executor(workers: int | None, scheduler: str | None) -> Iterator[Executor | None]:
    """The executor of ``--workers N`` (a renewable process pool) or ``--scheduler ADDRESS``
    (Dask), shut down (and the Dask client closed) on exit; None for neither."""
    if workers is not None:
        if workers < 1:
            raise UsageError(f"--workers {workers}: must be at least 1")
        with ProcessPool(workers) as pool:
            yield pool
        return
    if scheduler is None:
        yield None
        return
    try:
        import distributed
    except ImportError:
        raise UsageError(
            "--scheduler needs Dask's distributed scheduler: pip install 'jampin[distributed]'"
        ) from None
    try:
        client = distributed.Client(scheduler, timeout=10)
    except (OSError, ValueError, TypeError) as error:
        raise UsageError(f"--scheduler {scheduler}: cannot connect ({error})") from None
    with client, client.get_executor() as executor:
        yield executor


def refinable(parameter: str, s_values: np.ndarray) -> bool:
    """Whether the boundaries of a sweep over ``s_values`` are refined: a parameter
    swept over an interval (equal steps), not a list of configurations."""
    if parameter == CONFIGURATION or len(s_values) < 2:
        return False
    return bool(np.allclose(np.diff(s_values), s_values[1] - s_values[0], rtol=EVEN_STEPS, atol=0.0))


def sample_scan(parameter: str, s_values: np.ndarray, folder: Path | None) -> SampleScan | None:
    """The boundary scan to feed with the sweep's blocks when its samples are those
    :func:`boundary_search` starts from, else None (its file in ``folder``)."""
    if not refinable(parameter, s_values):
        return None
    if not np.array_equal(s_values, np.linspace(float(s_values[0]), float(s_values[-1]), len(s_values))):
        return None
    return SampleScan(refine=True, folder=folder)


def boundary_search(
    file: SceneFile,
    parameter: str,
    s_values: np.ndarray,
    fixed: Mapping[str, float],
    swept: Sweep | SampleScan | None = None,
) -> BoundarySearch | None:
    """Where the verdict or the failed stability condition changes, each to within 1e-9.

    Only for a parameter swept over an interval (not a list of values or of
    configurations); ``jampin.find_boundaries`` starts from the same samples,
    reusing ``swept`` (their sweep, or the :func:`sample_scan` fed with it) when
    it is of them. Its budget follows the number of brackets; should it still
    run out, a line on stderr says so and None is returned.
    """
    if not refinable(parameter, s_values):
        return None
    analyze = sweep_function(file, parameter, fixed)
    lo, hi, samples = float(s_values[0]), float(s_values[-1]), len(s_values)
    if isinstance(swept, Sweep) and not np.array_equal(swept.s, np.linspace(lo, hi, samples)):
        swept = None
    try:
        return find_boundaries(
            analyze, lo, hi, tol=BISECTION, samples=samples, initial=swept,
            analyze_many=lambda values: analyze.chunk(np.array(values), keep=True).results,
        )
    except RuntimeError as error:  # the evaluation budget: report, keep the sweep
        print(f"jampin: boundaries not refined: {error}", file=sys.stderr)
        return None
