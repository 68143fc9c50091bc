"""A trajectory's points analysed in chunks, here or on an executor's workers.

:func:`jampin.check_trajectory` cuts its points into :class:`Chunk` s (points
of one phase with the same jammed joints) and hands them to
:func:`analyze_chunks`. Without an executor each chunk goes through its
phase's :meth:`jampin.JamAnalyzer.analyze_batch` here. With one, the chunks go
through :func:`jampin.plan.executor.map_chunks`: a :class:`jampin.JamAnalyzer` does
not pickle (some contacts are closures), so every phase's analyzer must come as
a :class:`jampin.SceneRecipe`, which each worker builds once; a
:class:`jampin.analysis.batch.BatchResult` (which holds no analyzer) travels back as it
is. The chunks are the same with or without an executor, so the results are too.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, replace
from functools import partial

import numpy as np

from jampin.analysis.analyzer import JamAnalyzer
from jampin.analysis.batch import BatchResult
from jampin.exceptions import InputError, JampinError
from jampin.plan.executor import map_chunks
from jampin.plan.recipes import SceneRecipe

AnalyzerSource = JamAnalyzer | SceneRecipe
Efforts = Mapping[str, float | Sequence[float]] | Sequence[float] | np.ndarray


@dataclass(frozen=True)
class Chunk:
    """Points of one phase analysed in one batch (picklable).

    Attributes:
        phase: index of the phase.
        t: times [s], shape (B,).
        q: configurations, shape (B, nq).
        v_two: planned velocities of the position-controlled coordinates, shape (B, n_II).
        tau: the phase's efforts, as for :meth:`JamAnalyzer.analyze_batch`.
        jammed: the jammed joints: names, a policy name, or None (the moving ones).
        moving: ``Tolerances.moving`` for this chunk's analysis (None: the analyzer's own).
    """

    phase: int
    t: np.ndarray
    q: np.ndarray
    v_two: np.ndarray
    tau: Efforts | None
    jammed: tuple[str, ...] | str | None
    moving: float | None = None

    def __len__(self) -> int:
        return len(self.t)


def analyzer_of(source: object, what: str) -> JamAnalyzer:
    """The analyzer of ``source``: a :class:`JamAnalyzer`, or a :class:`SceneRecipe` that builds
    one or a scene holding one as ``.analyzer`` (built once in this thread)."""
    if isinstance(source, JamAnalyzer):
        return source
    if isinstance(source, SceneRecipe):
        built = source.scene()
        analyzer = built if isinstance(built, JamAnalyzer) else getattr(built, "analyzer", None)
        if isinstance(analyzer, JamAnalyzer):
            return analyzer
        raise InputError(what, f"the recipe builds a {type(built).__name__}, which is no JamAnalyzer and has none")
    raise InputError(what, f"expected a jampin.JamAnalyzer or a jampin.SceneRecipe, got {type(source).__name__}")


def analyze_chunks(
    sources: Sequence[AnalyzerSource],
    keys: Sequence[str],
    chunks: Sequence[Chunk],
    executor: Executor | None = None,
) -> list[BatchResult]:
    """The batch of each chunk, in order, from its phase's analyzer.

    Args:
        sources: the analyzer (or recipe) of each phase.
        keys: where each source was given (``"analyzer"``, ``"phases[k].analyzer"``), for errors.
        chunks: the points to analyse.
        executor: None analyses here; otherwise any :class:`concurrent.futures.Executor`
            or ``distributed.Client``, and every source must be a :class:`SceneRecipe`.

    Raises:
        InputError: an executor with a phase analyzer that is not a recipe.
        The analyzers' errors, with a note naming the time.
    """
    analyzers = [analyzer_of(source, key) for source, key in zip(sources, keys)]
    if executor is None:
        return [analyze_chunk(analyzers[chunk.phase], chunk) for chunk in chunks]
    for source, key in zip(sources, keys):
        if not isinstance(source, SceneRecipe):
            raise InputError(
                key,
                "a JamAnalyzer cannot be sent to an executor's workers (it does not pickle and owns "
                "its pin.Data); give a jampin.SceneRecipe(build, arguments) that builds it",
            )
    work = partial(analyze_remote, tuple(sources))
    parts = map_chunks(executor, work, chunks, progress=False, label="trajectory")
    return list(parts)


def analyze_chunk(analyzer: JamAnalyzer, chunk: Chunk) -> BatchResult:
    """``analyzer.analyze_batch`` of the chunk; an error names the time it is about."""
    try:
        if chunk.moving is not None:
            analyzer = analyzer.with_tolerances(replace(analyzer.tolerances, moving=chunk.moving))
        return analyzer.analyze_batch(chunk.q, chunk.v_two, chunk.tau, chunk.jammed)
    except JampinError as error:
        raise _at_time(error, chunk.t) from None


def analyze_remote(recipes: tuple[SceneRecipe, ...], chunk: Chunk) -> BatchResult:
    """The chunk's batch, analysed by its phase's recipe (runs in a worker)."""
    return analyze_chunk(analyzer_of(recipes[chunk.phase], "analyzer"), chunk)


def _at_time(error: JampinError, t: np.ndarray) -> JampinError:
    """``error`` with its batch-configuration note replaced by the time it is about."""
    notes = getattr(error, "__notes__", [])
    for k, note in enumerate(notes):
        found = re.search(r"configuration (\d+) of the batch", note)
        if found and int(found.group(1)) < len(t):
            notes[k] = f"(at t = {float(t[int(found.group(1))])!r} s of the trajectory)"
    return error
