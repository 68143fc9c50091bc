"""A scene file's sweep rebuilt in each worker process: :class:`SceneFileSweep`.

The recipe holds the file's text as read once (:class:`SceneSource`: path, text,
SHA-256), the swept parameter and the other parameters' values; each process
checks the text's SHA-256 and builds the sweep function and batch from the text
once (:func:`jampin.plan.recipes.built`), never reading the file, so a file edited
during a sweep cannot mix two scenes. A chunk of values comes back as a
:class:`SweepChunk` of plain arrays.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from jampin.analysis.batch import BatchResult
from jampin.analysis.result import JamResult
from jampin.analysis.stability import StabilityFailure
from jampin.files.scene_source import SceneSource
from jampin.plan.recipes import built
from jampin.plan.sweep_parts import SweepPart, part_of_batch, part_of_results

if TYPE_CHECKING:
    from jampin.files.scene_batch import SceneFileBatch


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

    The same function as :meth:`jampin.files.scene_file.SceneFile.sweep_function`;
    its errors say at which value of ``parameter`` they arose.

    Attributes:
        source: the scene file's text as read (a path given here is read now, once).
        parameter: the swept parameter (or ``"configuration"``).
        fixed: values of the other parameters.
    """

    source: SceneSource
    parameter: str
    fixed: Mapping[str, float]

    def __post_init__(self) -> None:
        if not isinstance(self.source, SceneSource):
            object.__setattr__(self, "source", SceneSource.read(Path(self.source)))

    @property
    def path(self) -> Path:
        """The scene file the text was read from."""
        return self.source.path

    def _key(self, kind: str) -> tuple:
        # The text itself, not the path, names the scene: an altered text is a new key,
        # checked against its SHA-256 when built (loads).
        source = self.source
        return (kind, source.text, source.sha256, str(source.path), self.parameter,
                sorted(self.fixed.items()))

    def function(self) -> Callable[[float], JamResult]:
        """The text's sweep function, built on first use in this process.

        Raises:
            SceneTextError: the text's SHA-256 is not the one it was read with.
        """
        from jampin.files.scene_file import loads

        return built(self._key("function"),
                     lambda: loads(self.source).sweep_function(self.parameter, self.fixed))

    def batch(self) -> SceneFileBatch:
        """The text's batched sweep, built on first use in this process."""
        from jampin.files.scene_batch import SceneFileBatch
        from jampin.files.scene_file import loads

        self.function()  # the text's check and the parameter's come first
        return built(self._key("batch"),
                     lambda: SceneFileBatch(loads(self.source), self.parameter, self.fixed))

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
        from jampin.files.scene_file import SceneFileError, SceneTextError

        try:
            return self.function()(s)
        except SceneTextError:  # about the text, not about s
            raise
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
        contacts = (batch.pulls | batch.outside)[members]
        if (contacts == contacts[0]).all():  # one pattern (the common case): no sort
            shared = _brief(batch.failure(int(members[0])))
            first, last = int(members[0]), int(members[-1])
            if last - first + 1 == len(members):  # consecutive configurations
                failures[first : last + 1] = [shared] * len(members)
            else:
                for i in members.tolist():
                    failures[i] = shared
            return failures
        patterns, first, group = np.unique(contacts, axis=0, return_index=True, return_inverse=True)
        shared = [_brief(batch.failure(int(members[k]))) for k in first.tolist()]
        for i, g in zip(members.tolist(), group.ravel().tolist()):
            failures[i] = shared[g]
    return failures
