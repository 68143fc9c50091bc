"""The samples of a sweep scanned for what :func:`jampin.find_boundaries` refines.

The samples arrive a block at a time (:class:`jampin.plan.sweep_parts.SweepBlock`),
as a sweep streams them or read from a sweep's arrays: the neighbouring
samples whose state or signal signs differ (the brackets, and the pairs a
boundary or a sign change is reported for) and the near-zero dips and
condition-number peaks at a sample. Only the samples next to those become
:class:`jampin.plan.boundary_results.Probe` objects, kept as they pass; the
signals go to a temporary file (:class:`jampin.plan.signal_spill.SignalSpill`) for
the median sizes of the signals. The memory of the scan follows the brackets
found, not the number of samples.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jampin.plan.boundary_results import Probe, State, sign_differs
from jampin.plan.signal_spill import SignalSpill, median_magnitude
from jampin.plan.sweep import Sweep
from jampin.plan.sweep_parts import Layout, SweepBlock
from jampin.verdict import VERDICT_CODES

BLOCK = 16384
"""Samples read at once from a sweep's arrays."""
PEAK = -1
"""The ``signal`` of a :class:`Dip` that is a peak of cond(Φ_I)."""


@dataclass(frozen=True)
class Dip:
    """A near-zero dip of signal ``signal`` (or a cond(Φ_I) peak: :data:`PEAK`) at sample ``centre``."""

    centre: int
    signal: int


class SampleScan:
    """The samples of a sweep over an increasing grid, given in order by :meth:`add`.

    Start it with :meth:`start` (the sweep's columns), feed every block, then
    :meth:`close` it (removes its file). :meth:`of_sweep` does all this for a
    :class:`jampin.Sweep`, whose arrays then also give :meth:`probe` of any sample.

    Attributes:
        pairs: indices i of the neighbouring samples (i, i + 1) whose state or
            signal signs differ, increasing.
        dips: the dips and peaks, by increasing centre (dips before the peak at a centre).
        n: samples seen.
        labels: the signals' labels: jamming-matrix entries ``row/column``, then the intensities.
        first_state: the state of the first sample.
    """

    def __init__(self, refine: bool, folder: str | Path | None = None) -> None:
        self.refine = refine
        self.n = 0
        self.labels: tuple[str, ...] = ()
        self.first_state: State | None = None
        self.dips: list[Dip] = []
        self._pairs: list[np.ndarray] = []
        self._kept: dict[int, Probe] = {}
        self._states: dict[tuple, State] = {}
        self._carry: SweepBlock | None = None  # the last two samples seen
        self._spill = SignalSpill(folder)
        self._sweep: Sweep | None = None

    @classmethod
    def of_sweep(cls, initial: Sweep, refine: bool) -> SampleScan:
        """The scan of every sample of ``initial``, read from its arrays a block at a time."""
        scan = cls(refine)
        try:
            scan.start(initial.layout())
            for block in initial.blocks(BLOCK):
                scan.add(block)
        except BaseException:
            scan.close()
            raise
        scan._sweep = initial
        return scan

    def start(self, layout: Layout) -> None:
        """Take the signal labels from the sweep's columns."""
        self.labels = tuple(f"{r}/{c}" for r in layout.rows or () for c in layout.columns)
        self.labels += tuple(layout.intensity_labels or ())

    @property
    def pairs(self) -> np.ndarray:
        return np.concatenate(self._pairs) if self._pairs else np.zeros(0, dtype=int)

    def add(self, block: SweepBlock) -> None:
        """Scan the samples of ``block`` (the next ones of the sweep) with the two before them."""
        self._spill.append(block.signals())
        if self.first_state is None and len(block):
            self.first_state = self._state(int(block.codes[0]), int(block.failed[0]))
        here = block if self._carry is None else _joined(self._carry, block)
        start = here.first  # here holds samples start .. last - 1
        last = start + len(here)
        self.n = last
        self._carry = _tail(here, 2)
        signals = here.signals()
        differ = _state_differs(here)
        lead = block.first - start  # pairs block.first - 1 .. last - 2 (those not seen before)
        at = max(lead - 1, 0)
        differ_new = differ[at:] | sign_differs(signals[at:-1], signals[at + 1 :]).any(axis=1)
        pairs = np.flatnonzero(differ_new) + start + at
        self._pairs.append(pairs)
        for i in pairs.tolist():
            self._keep(here, signals, i - start, i - start + 1)
        if self.refine:  # dips centred at block.first - 1 .. last - 2 (those not seen before)
            for dip in self._dips(here, signals, differ, max(lead - 1, 1)):
                self.dips.append(dip)
                self._keep(here, signals, dip.centre - 1 - start, dip.centre + 1 - start)

    def _state(self, code: int, condition: int) -> State:
        return self._states.setdefault((code, condition), State(VERDICT_CODES[code], condition))

    def _keep(self, here: SweepBlock, signals: np.ndarray, lo: int, hi: int) -> None:
        """Keep the probes of the samples ``lo .. hi`` of ``here`` (local indices)."""
        for j in range(lo, hi + 1):
            k = here.first + j
            if k not in self._kept:
                state = self._state(int(here.codes[j]), int(here.failed[j]))
                self._kept[k] = Probe(float(here.s[j]), state, signals[j].copy(), float(here.statics[j]))

    def _dips(self, here: SweepBlock, signals: np.ndarray, differ: np.ndarray, lo: int) -> list[Dip]:
        """Dips and peaks centred at local samples ``lo .. len - 2``, where the three samples share a state."""
        if len(here) < 3 or lo > len(here) - 2:
            return []
        before, middle, after = signals[lo - 1 : -2], signals[lo:-1], signals[lo + 1 :]
        with np.errstate(invalid="ignore"):
            dipping = (before * middle > 0.0) & (middle * after > 0.0)
            dipping &= (np.abs(middle) < np.abs(before)) & (np.abs(middle) < np.abs(after))
        condition = here.statics
        c0, c1, c2 = condition[lo - 1 : -2], condition[lo:-1], condition[lo + 1 :]
        peaks = np.isfinite(c0) & np.isfinite(c1) & np.isfinite(c2) & (c1 > c0) & (c1 > c2)
        steady = ~differ[lo - 1 : -1] & ~differ[lo:]
        found = []
        for i in np.flatnonzero((dipping.any(axis=1) | peaks) & steady).tolist():
            centre = here.first + lo + i
            found += [Dip(centre, int(k)) for k in np.flatnonzero(dipping[i])]
            if peaks[i]:
                found.append(Dip(centre, PEAK))
        return found

    def kept(self) -> list[int]:
        """The samples whose probes are kept, increasing."""
        return sorted(self._kept)

    def probe(self, k: int) -> Probe:
        """The probe of sample ``k``: a kept one, else (for a scan of a sweep's arrays) read."""
        if k in self._kept or self._sweep is None:
            return self._kept[k]
        swept = self._sweep
        state = self._state(int(swept.verdict_codes[k]), int(swept.failed_condition[k]))
        signals = np.concatenate([swept.jamming_matrices[k].ravel(), swept.intensities[k]])
        return Probe(float(swept.s[k]), state, signals, float(swept.statics_condition[k]))

    def typical(self, k: int, besides: Sequence[float]) -> float:
        """Median magnitude of signal ``k`` over the samples and the values ``besides``."""
        extra = np.array(besides, dtype=float)
        return median_magnitude(lambda: _chain(self._spill.column(k), [extra]))

    def close(self) -> None:
        """Remove the scan's file of signals."""
        self._spill.close()


def _chain(*groups: Iterable[np.ndarray]) -> Iterator[np.ndarray]:
    for group in groups:
        yield from group


def _state_differs(block: SweepBlock) -> np.ndarray:
    codes, failed = block.codes, block.failed
    return (codes[:-1] != codes[1:]) | (failed[:-1] != failed[1:])


def _joined(a: SweepBlock, b: SweepBlock) -> SweepBlock:
    """The samples of ``a`` followed by those of ``b``."""
    return SweepBlock(a.first, *(np.concatenate([x, y]) for x, y in zip(_arrays(a), _arrays(b))))


def _tail(block: SweepBlock, count: int) -> SweepBlock:
    """The last ``count`` samples of ``block`` (copies)."""
    start = max(len(block) - count, 0)
    return SweepBlock(block.first + start, *(x[start:].copy() for x in _arrays(block)))


def _arrays(block: SweepBlock) -> tuple[np.ndarray, ...]:
    return (block.s, block.codes, block.margins, block.failed, block.statics,
            block.intensities, block.efforts, block.matrices)
