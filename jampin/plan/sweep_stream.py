"""A sweep's chunks handed on as they arrive: to the CSV table, the boundary scan, the report.

:class:`SweepStream` puts each chunk (:class:`jampin.plan.sweep_parts.SweepPart`)
in the sweep's columns (:class:`jampin.plan.sweep_parts.Layout`) and gives the
block to its consumers, so nothing holds the whole sweep. The columns are
fixed only by the first value with a jamming matrix; chunks before it wait in
a temporary file and follow when the columns are known (or at the end).
:class:`SweepSummary` counts what the report says of the verdicts.
"""

from __future__ import annotations

import os
import pickle
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np

from jampin.analysis.stability import StabilityFailure
from jampin.part_files import make_part
from jampin.plan.sweep_parts import Layout, SweepBlock, SweepPart
from jampin.verdict import VERDICT_CODES, Verdict


class BlockConsumer(Protocol):
    """Takes a sweep's blocks in order, after its columns."""

    def start(self, layout: Layout) -> None: ...

    def add(self, block: SweepBlock) -> None: ...


class SweepStream:
    """Hands the chunks of a sweep over ``s`` (in order) to ``consumers`` as blocks.

    Chunks that arrive before the columns are fixed go to a temporary file in
    ``folder`` (removed by :meth:`close`, also on error).
    """

    def __init__(self, s: np.ndarray, consumers: Sequence[BlockConsumer], folder: str | Path | None = None) -> None:
        self.s, self.consumers, self.folder = s, list(consumers), folder
        self.layout = Layout()
        self._waiting: tuple[Path, object] | None = None
        self._started = False

    def add(self, first: int, part: SweepPart) -> None:
        """The chunk of values ``s[first:first + len(part)]``."""
        self.layout.update(part)
        if not self.layout.complete:
            self._wait(first, part)
            return
        self._flush()
        self._send(first, part)

    def finish(self) -> Layout:
        """Hand on what waits (in the columns as they are); the sweep's columns."""
        self._flush()
        self._begin()
        return self.layout

    def close(self) -> None:
        """Remove the temporary file, if any."""
        if self._waiting is not None:
            path, handle = self._waiting
            self._waiting = None
            handle.close()
            path.unlink(missing_ok=True)

    def _wait(self, first: int, part: SweepPart) -> None:
        if self._waiting is None:
            descriptor, path = make_part(self.folder, "jampin-sweep")
            self._waiting = (path, os.fdopen(descriptor, "w+b"))
        pickle.dump((first, part), self._waiting[1], protocol=pickle.HIGHEST_PROTOCOL)

    def _flush(self) -> None:
        if self._waiting is None:
            return
        handle = self._waiting[1]
        end = handle.tell()
        handle.seek(0)
        while handle.tell() < end:
            self._send(*pickle.load(handle))
        self.close()

    def _begin(self) -> None:
        if not self._started:
            self._started = True
            for consumer in self.consumers:
                consumer.start(self.layout)

    def _send(self, first: int, part: SweepPart) -> None:
        self._begin()
        block = self.layout.block(self.s, first, part)
        for consumer in self.consumers:
            consumer.add(block)


@dataclass
class Run:
    """Consecutive samples with one verdict: from ``lo`` to ``hi``, ``count`` samples,
    the failed conditions and where they fail."""

    lo: float
    hi: float
    code: int
    count: int = 0
    conditions: set[int] = field(default_factory=set)
    where: set[str] = field(default_factory=set)

    @property
    def verdict(self) -> Verdict:
        return VERDICT_CODES[self.code]


class SweepSummary:
    """The runs of equal verdicts along a sweep, counted chunk by chunk.

    Attributes:
        runs: the runs, in order.
        n: samples counted.
        seconds: wall-clock time of the sweep [s] (set by who ran it).
    """

    def __init__(self) -> None:
        self.runs: list[Run] = []
        self.n = 0
        self.seconds = 0.0

    def add(self, s: np.ndarray, codes: np.ndarray, failures: Sequence[StabilityFailure | None]) -> None:
        """The next samples: values ``s``, verdict codes, failures (None where stable)."""
        codes = np.asarray(codes)
        cuts = np.flatnonzero(codes[1:] != codes[:-1]) + 1
        for a, b in zip([0] + cuts.tolist(), cuts.tolist() + [len(codes)]):
            if a == b:
                continue
            code = int(codes[a])
            if not self.runs or self.runs[-1].code != code:
                self.runs.append(Run(float(s[a]), float(s[a]), code))
            run = self.runs[-1]
            run.hi, run.count = float(s[b - 1]), run.count + b - a
            here = failures[a:b]
            distinct = dict(zip(map(id, here), here))  # by identity (shared failures: a few)
            distinct.pop(id(None), None)
            for failure in distinct.values():
                run.conditions.add(failure.condition)
                run.where.update(failure.where)
        self.n += len(codes)

    @property
    def verdicts(self) -> set[Verdict]:
        """The verdicts that occur."""
        return {run.verdict for run in self.runs}

    def changes(self) -> list[tuple[float, float, Verdict, Verdict]]:
        """Consecutive sample pairs ``(s_i, s_{i+1}, verdict_i, verdict_{i+1})`` where the verdict changes."""
        return [(a.hi, b.lo, a.verdict, b.verdict) for a, b in zip(self.runs[:-1], self.runs[1:])]
