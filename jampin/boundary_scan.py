"""The samples of a sweep scanned for what :func:`jampin.find_boundaries` refines.

A long sweep is read a block of samples at a time, straight from its arrays:
the neighbouring samples whose state or signal signs differ (the brackets,
and the pairs a boundary or a sign change is reported for) and the near-zero
dips and condition-number peaks at a sample. Only those samples become
:class:`jampin.boundary_results.Probe` objects, so the memory of the search
follows the brackets found, not the number of samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .boundary_results import Probe, State, sign_differs
from .sweep import Sweep

BLOCK = 16384
"""Samples read at once."""
PEAK = -1
"""The ``signal`` of a :class:`Dip` that is a peak of cond(Φ_I)."""


@dataclass(frozen=True)
class Dip:
    """A near-zero dip of signal ``signal`` (or a cond(Φ_I) peak: :data:`PEAK`) at sample ``centre``."""

    centre: int
    signal: int


class SampleScan:
    """The samples of ``initial`` (a sweep over an increasing grid), read from its arrays.

    Attributes:
        initial: the sweep.
        pairs: indices i of the neighbouring samples (i, i + 1) whose state or
            signal signs differ, increasing.
        dips: the dips and peaks, by increasing centre (dips before the peak at a centre).
    """

    def __init__(self, initial: Sweep, refine: bool) -> None:
        self.initial = initial
        self.codes = initial.verdict_codes
        self.n = len(initial.s)
        self.n_matrix = int(np.prod(initial.jamming_matrices.shape[1:]))
        self._states: dict[tuple, State] = {}
        pairs, dips = [], []
        for first in range(0, max(self.n - 1, 0), BLOCK):
            last = min(first + BLOCK + 1, self.n)  # pairs first .. last - 2
            start = max(first - 1, 0)  # dips centred at start + 1 .. last - 2
            signals = self.signals(start, last)
            differ = self._state_differs(first, last)
            differ |= sign_differs(signals[first - start : -1], signals[first - start + 1 :]).any(axis=1)
            pairs.append(np.flatnonzero(differ) + first)
            if refine:
                dips += self._dips(start, last, signals)
        self.pairs = np.concatenate(pairs) if pairs else np.zeros(0, dtype=int)
        self.dips = dips

    def signals(self, first: int, last: int) -> np.ndarray:
        """The signals of samples ``first .. last - 1``: jamming-matrix entries, then intensities."""
        initial, count = self.initial, last - first
        return np.concatenate(
            [initial.jamming_matrices[first:last].reshape(count, -1),
             initial.intensities[first:last].reshape(count, -1)],
            axis=1,
        )

    def column(self, k: int) -> np.ndarray:
        """Signal ``k`` at every sample, shape (N,)."""
        if k < self.n_matrix:
            return self.initial.jamming_matrices.reshape(self.n, -1)[:, k]
        return self.initial.intensities[:, k - self.n_matrix]

    def _state_differs(self, first: int, last: int) -> np.ndarray:
        codes, failed = self.codes[first:last], self.initial.failed_condition[first:last]
        return (codes[:-1] != codes[1:]) | (failed[:-1] != failed[1:])

    def _dips(self, first: int, last: int, signals: np.ndarray) -> list[Dip]:
        """Dips and peaks centred at samples ``first + 1 .. last - 2``, where the three samples share a state."""
        if last - first < 3:
            return []
        before, here, after = signals[:-2], signals[1:-1], signals[2:]
        with np.errstate(invalid="ignore"):
            dipping = (before * here > 0.0) & (here * after > 0.0)
            dipping &= (np.abs(here) < np.abs(before)) & (np.abs(here) < np.abs(after))
        condition = self.initial.statics_condition[first:last]
        c0, c1, c2 = condition[:-2], condition[1:-1], condition[2:]
        peaks = np.isfinite(c0) & np.isfinite(c1) & np.isfinite(c2) & (c1 > c0) & (c1 > c2)
        differ = self._state_differs(first, last)
        steady = ~differ[:-1] & ~differ[1:]
        found = []
        for i in np.flatnonzero((dipping.any(axis=1) | peaks) & steady).tolist():
            found += [Dip(first + 1 + i, int(k)) for k in np.flatnonzero(dipping[i])]
            if peaks[i]:
                found.append(Dip(first + 1 + i, PEAK))
        return found

    def probe(self, k: int) -> Probe:
        """The probe of sample ``k`` (equal states are one object)."""
        initial = self.initial
        verdict, condition = initial.verdicts[k], int(initial.failed_condition[k])
        state = self._states.setdefault((verdict, condition), State(verdict, condition))
        return Probe(
            float(initial.s[k]), state, self.signals(k, k + 1)[0], float(initial.statics_condition[k])
        )
