"""Picklable recipes that rebuild a scene inside each worker process.

A :class:`jampin.JamAnalyzer` holds bound contacts (closures) and coal
geometry, so it does not pickle; a recipe holds only how to build the scene —
a module-level builder and its arguments, or a scene file's path and parameter
values — and builds it once per process (per thread), on first use.
"""

from __future__ import annotations

import os
import pickle
import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .batch import BatchResult
from .result import JamResult
from .stability import StabilityFailure
from .sweep_parts import SweepPart, part_of_batch, part_of_results

if TYPE_CHECKING:
    from .scene_batch import SceneFileBatch

CACHED = 8  # scenes kept per thread
_LOCAL = threading.local()  # an analyzer owns its pin.Data: one scene per thread, never shared


def built(key: object, build: Callable[[], Any]) -> Any:
    """``build()``, made once per thread of each process for each ``key`` (a picklable value)."""
    cache: dict[bytes, Any] = _LOCAL.__dict__.setdefault("scenes", {})
    name = pickle.dumps(key)
    if name not in cache:
        if len(cache) >= CACHED:
            cache.pop(next(iter(cache)))
        cache[name] = build()
    return cache[name]


@dataclass(frozen=True)
class SceneRecipe:
    """A scene (e.g. :class:`jampin.plan_point.PlanScene`) as ``build(**arguments)``.

    It analyses like the scene it builds (``analyze``, ``analyze_batch``), so
    :func:`jampin.sweep` takes it in place of the scene, and sends it to workers.

    Attributes:
        build: a module-level function returning the scene, e.g.
            ``jampin.scenes.peg_in_hole``.
        arguments: its keyword arguments (picklable values).
    """

    build: Callable[..., Any]
    arguments: Mapping[str, Any] = field(default_factory=dict)

    def scene(self) -> Any:
        """The scene, built on first use in this process."""
        key = (self.build, sorted(self.arguments.items()))
        return built(key, lambda: self.build(**self.arguments))

    def analyze(self, s: float) -> JamResult:
        return self.scene().analyze(s)

    def analyze_batch(self, s_values: Sequence[float] | np.ndarray) -> BatchResult:
        return self.scene().analyze_batch(s_values)


@dataclass(frozen=True)
class SweepChunk:
    """A chunk of a scene file's sweep: its arrays, its failures and, if kept, its results.

    Attributes:
        part: the arrays of the chunk's values.
        failures: per value, the failed first-order stability condition and where
            (``detail`` left empty), or None.
        results: every :class:`JamResult`, or None when not kept.
    """

    part: SweepPart
    failures: list[StabilityFailure | None]
    results: list[JamResult] | None = None


def _brief(failure: StabilityFailure | None) -> StabilityFailure | None:
    """``failure`` without its sentence (a sweep keeps only condition and contacts)."""
    return None if failure is None else StabilityFailure(failure.condition, failure.where, "")


@dataclass(frozen=True)
class SceneFileSweep:
    """``analyze(s)`` of a scene file with ``parameter`` set to s, rebuilt in each process.

    The same function as :meth:`jampin.scene_file.SceneFile.sweep_function`;
    its errors say at which value of ``parameter`` they arose.

    Attributes:
        path: the scene file.
        parameter: the swept parameter (or ``"configuration"``).
        fixed: values of the other parameters.
    """

    path: Path
    parameter: str
    fixed: Mapping[str, float]

    def function(self) -> Callable[[float], JamResult]:
        """The file's sweep function, built on first use in this process."""
        from .scene_file import load

        stat = os.stat(self.path)  # a rewritten file is built again
        key = (str(self.path), stat.st_mtime_ns, stat.st_size, self.parameter, sorted(self.fixed.items()))
        return built(key, lambda: load(self.path).sweep_function(self.parameter, self.fixed))

    def batch(self) -> SceneFileBatch:
        """The file's batched sweep, built on first use in this process."""
        from .scene_batch import SceneFileBatch
        from .scene_file import load

        self.function()  # the per-value function's checks of the parameter come first
        stat = os.stat(self.path)
        key = ("batch", str(self.path), stat.st_mtime_ns, stat.st_size, self.parameter,
               sorted(self.fixed.items()))
        return built(key, lambda: SceneFileBatch(load(self.path), self.parameter, self.fixed))

    def chunk(self, s: np.ndarray, keep: bool = False) -> SweepChunk:
        """The values ``s`` analysed in one batch (value by value where they cannot be stacked).

        Args:
            s: parameter values, shape (B,).
            keep: also return every :class:`JamResult` (for ``--json``).
        """
        batch = self.batch().analyze(s)
        if batch is None:
            results = [self(float(value)) for value in s]
            return SweepChunk(
                part_of_results(results), [_brief(r.failure) for r in results],
                results if keep else None,
            )
        results = [batch.result(i) for i in range(len(batch))] if keep else None
        return SweepChunk(part_of_batch(batch), brief_failures(batch), results)

    def __call__(self, s: float) -> JamResult:
        from .scene_file import SceneFileError

        try:
            return self.function()(s)
        except SceneFileError as error:
            message = f"at {self.parameter} = {s:.9g}: {error.message}"
            raise SceneFileError(error.file, error.key, message) from None


def brief_failures(batch: BatchResult) -> list[StabilityFailure | None]:
    """Per configuration of ``batch``, its failed condition and where (:func:`_brief`), or None.

    A condition-3 failure names the contacts that pull or leave their cone, so
    the configurations with the same such contacts share one failure, made once.
    """
    failures: list[StabilityFailure | None] = [None] * len(batch)
    cone = batch.failed == 3
    for i in np.flatnonzero((batch.failed != 0) & ~cone).tolist():
        failures[i] = _brief(batch.failure(i))
    if cone.any():
        members = np.flatnonzero(cone)
        patterns, first, group = np.unique(
            (batch.pulls | batch.outside)[members], axis=0, return_index=True, return_inverse=True
        )
        shared = [_brief(batch.failure(int(members[k]))) for k in first.tolist()]
        for i, g in zip(members.tolist(), group.ravel().tolist()):
            failures[i] = shared[g]
    return failures
