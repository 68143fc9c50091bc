"""Verdict boundaries along a plan: where the verdict or first-order stability changes.

The **state** of a configuration is its verdict together with the first-order
stability condition that failed (0 if none), so a change from "not stable
because Φ_I is singular" to "not stable because a contact pulls" is a boundary
too. :func:`find_boundaries` samples the plan, then bisects every pair of
neighbouring evaluated points whose states differ until they are at most
``tol`` apart.

Between samples, a boundary can hide only if the state changes and changes
back. Three signals point at such places and are refined as well:

* a **sign change** of any jamming-matrix element or contact intensity between
  neighbouring points with the same state (an element or intensity crossing
  zero, or going through infinity where Φ_I is singular) is bisected to ``tol``
  and the state checked on both sides;
* a **near-zero dip** of an element or intensity (a local minimum of its
  magnitude at a sample without a sign change) and a **peak of the condition
  number of Φ_I** at a sample are refined by golden-section search over the two
  neighbouring sample intervals.

What is guaranteed and what is not (``analyze`` assumed deterministic):

1. Every reported :class:`Boundary` is a bracket ``[lo, hi]`` with
   ``hi − lo ≤ tol`` at whose ends ``analyze`` was evaluated and returned
   different states (so at least one change lies inside). When a sample lands
   exactly on a singular point (the block at x = 3/4 on a grid through it), the
   state there differs from both sides; the two brackets around it are joined
   into one of width ``≤ 2 tol`` whose midpoint ``s`` is within ``tol`` of it.
2. When the search ends, every two neighbouring evaluated points with
   different states are reported; so every interval of constant state longer
   than the sample spacing ``(hi − lo)/(samples − 1)`` contains a sample and
   both of its ends are found.
3. Every sign change of a jamming-matrix element or an intensity between
   neighbouring evaluated points is bracketed to ``tol`` (listed in
   :attr:`BoundarySearch.sign_changes`), and the state is evaluated on both
   sides of it. A boundary caused by a single zero crossing or a single pole of
   such a signal is therefore found even if it is closer than the spacing to
   another boundary.
4. **Not guaranteed**: a state interval shorter than the spacing in which no
   monitored signal changes sign an odd number of times between two
   neighbouring samples, e.g. an element that touches zero and turns back, or
   two poles in one sample interval. The dip and peak refinements catch such
   windows when the signal is unimodal over the two intervals around the
   sample; they are heuristics. Changes that no monitored signal reflects (a
   rolling contact's tangential force reaching its cone, a margin dropping to
   zero in a 3D LP) are found only through guarantee 2.
"""

from __future__ import annotations

import math
import time
from bisect import insort
from collections.abc import Callable, Iterator, Sequence

import numpy as np

from .boundary_results import (
    Boundary,
    BoundarySearch,
    Probe,
    SignChange,
    State,
    attribute_bands,
    boundary_between,
    merge,
    probe_from_result,
    probes_from_sweep,
    sign_differs,
    signal_labels,
)
from .result import JamResult
from .sweep import Sweep, sweep

__all__ = ["Boundary", "BoundarySearch", "Probe", "SignChange", "State", "find_boundaries"]

GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
GOLDEN_STEPS = 60
"""Most narrowing steps of one golden-section search of a dip or peak."""


def find_boundaries(
    analyze: Callable[[float], JamResult],
    lo: float,
    hi: float,
    tol: float = 1e-9,
    samples: int = 201,
    refine: bool = True,
    max_evaluations: int | None = None,
    points: Sequence[float] = (),
    initial: Sweep | None = None,
    analyze_many: Callable[[list[float]], Sequence[JamResult]] | None = None,
) -> BoundarySearch:
    """Every s in ``[lo, hi]`` where the verdict or first-order stability changes.

    Args:
        analyze: ``analyze(s)`` returns a :class:`JamResult`, e.g. ``scene.analyze``.
        lo, hi: the interval of the parameter, ``lo < hi``.
        tol: bracket width of every reported boundary [units of s].
        samples: number of equally spaced initial samples (≥ 2), endpoints included.
        refine: also run the dip and peak refinements (module docstring).
        max_evaluations: upper bound on ``analyze`` calls (samples included);
            exceeding it raises. Default: a budget that follows the work found
            after sampling, :func:`refinement_budget` analyses beyond the samples
            and ``points``, so any number of samples can be refined.
        points: extra parameter values to evaluate besides the grid (e.g. where
            a boundary is expected); those outside ``[lo, hi]`` are ignored.
        initial: the sweep of ``analyze`` over ``np.linspace(lo, hi, samples)``
            if already done; it is used instead of analysing the samples again.
        analyze_many: ``[analyze(s) for s in values]`` computed at once (e.g. in a
            batch); each bisection round then evaluates all its midpoints in one
            call. Same result as without it.

    Returns:
        A :class:`BoundarySearch` (a sequence of :class:`Boundary`).

    Raises:
        ValueError: bad interval, tolerance or sample count.
        RuntimeError: more than ``max_evaluations`` analyses were needed.
    """
    lo, hi, tol = float(lo), float(hi), float(tol)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"find_boundaries: need finite lo < hi, got lo={lo!r}, hi={hi!r}")
    if not tol > 0.0:
        raise ValueError(f"find_boundaries: tol must be positive, got {tol!r}")
    if samples < 2:
        raise ValueError(f"find_boundaries: samples must be >= 2, got {samples!r}")
    start = time.perf_counter()
    analyze = _noting(analyze)
    search = _Search(analyze, tol, math.inf if max_evaluations is None else max_evaluations)
    search.analyze_many = analyze_many
    grid = np.linspace(lo, hi, samples)
    if initial is None:
        initial = sweep(analyze, grid, progress=False)
    elif not np.array_equal(initial.s, grid):
        raise ValueError("find_boundaries: initial is not the sweep of linspace(lo, hi, samples)")
    search.labels = signal_labels(initial)
    search.probes = probes_from_sweep(initial)  # sorted: the grid is increasing
    search.evaluations = samples
    for s in sorted({float(p) for p in points if lo < float(p) < hi} - set(grid.tolist())):
        search.evaluate(s)
    if max_evaluations is None:
        search.budget = search.evaluations + refinement_budget(search, grid, refine)
    search.bisect_all()
    if refine:
        search.refine_dips(grid)
        search.bisect_all()
    boundaries = merge(search.boundaries(), tol)
    changes = search.sign_changes()
    boundaries = attribute_bands(boundaries, changes)
    return BoundarySearch(
        tuple(boundaries),
        tuple(changes),
        initial,
        lo,
        hi,
        tol,
        (hi - lo) / (samples - 1),
        search.evaluations,
        time.perf_counter() - start,
    )


def refinement_budget(search: _Search, grid: np.ndarray, refine: bool) -> int:
    """Analyses the refinement may take after sampling: a share per bracket and per dip.

    A bracket of the sample spacing h is bisected to ``tol`` in
    ``ceil(log2(h / tol))`` analyses; each bracket is given four times that
    (changes found inside a bracket add brackets), each dip or peak a golden
    search of at most 62 analyses and four bisections after it, plus one spare
    bracket. The budget grows with the number of brackets, not of samples.
    """
    spacing = float(grid[1] - grid[0]) if len(grid) > 1 else 0.0
    steps = math.ceil(math.log2(max(spacing / search.tol, 2.0))) + 1
    dips = sum(1 for _ in search.dips(grid)) if refine else 0
    return 4 * steps * (search.brackets() + 1) + (GOLDEN_STEPS + 2 + 4 * steps) * dips


class _Search:
    """The sorted set of evaluated points and the refinement steps on it."""

    def __init__(self, analyze: Callable[[float], JamResult], tol: float, budget: float) -> None:
        self.analyze = analyze
        self.tol = tol
        self.budget = budget
        self.probes: list[Probe] = []
        self.labels: tuple[str, ...] = ()
        self.evaluations = 0
        self.analyze_many: Callable[[list[float]], Sequence[JamResult]] | None = None

    def add(self, probe: Probe) -> Probe:
        insort(self.probes, probe)
        return probe

    def evaluate(self, s: float) -> Probe:
        if self.evaluations >= self.budget:
            raise RuntimeError(
                f"find_boundaries: more than max_evaluations={self.budget} analyses needed; "
                "raise max_evaluations or tol"
            )
        self.evaluations += 1
        return self.add(probe_from_result(s, self.analyze(s), len(self.labels)))

    def evaluate_many(self, values: list[float]) -> list[Probe]:
        """:meth:`evaluate` of each value: in one ``analyze_many`` call within the budget and
        without errors, else one by one (so the budget and errors are met where they were)."""
        if self.analyze_many is None or len(values) < 2 or self.evaluations + len(values) > self.budget:
            return [self.evaluate(s) for s in values]
        try:
            results = self.analyze_many(values)
        except Exception:
            return [self.evaluate(s) for s in values]
        self.evaluations += len(values)
        return [self.add(probe_from_result(s, r, len(self.labels))) for s, r in zip(values, results)]

    def _split(self, left: Probe, right: Probe) -> bool:
        """True if the pair needs a midpoint: wider than tol and differing in state or signs."""
        if right.s - left.s <= self.tol:
            return False
        mid = 0.5 * (left.s + right.s)
        if not left.s < mid < right.s:
            return False
        return left.state != right.state or sign_differs(left.signals, right.signals).any()

    def bisect_all(self) -> None:
        """Insert midpoints until no neighbouring pair differs over more than tol.

        Only the pairs that need a midpoint, and the halves they are split into,
        are looked at again: the cost follows the brackets, not the samples.
        """
        flags = _pair_flags(self.probes, self.tol)
        work = [(self.probes[i], self.probes[i + 1]) for i in np.flatnonzero(flags)]
        while work:
            halves = []
            mids = self.evaluate_many([0.5 * (left.s + right.s) for left, right in work])
            for (left, right), mid in zip(work, mids):
                halves += [pair for pair in ((left, mid), (mid, right)) if self._split(*pair)]
            work = halves

    def refine_dips(self, grid: np.ndarray) -> None:
        """Golden-section refinement of near-zero dips and condition-number peaks at samples."""
        for before, here, after, objective in self.dips(grid):
            self._golden(before.s, after.s, objective, here)

    def dips(self, grid: np.ndarray) -> Iterator[tuple[Probe, Probe, Probe, Callable]]:
        """``(before, here, after, objective)`` of every dip or peak at a sample of ``grid``.

        A dip: a signal whose magnitude has a strict local minimum at a sample,
        without a sign change; a peak: a strict local maximum of cond(Φ_I); both
        where the sample and its two neighbours have the same state.
        """
        by_s = {p.s: p for p in self.probes}
        probes = [by_s[float(s)] for s in grid]
        if len(probes) < 3:
            return
        signals = np.array([p.signals for p in probes])
        condition = np.array([p.statics_condition for p in probes])
        before, here, after = signals[:-2], signals[1:-1], signals[2:]
        with np.errstate(invalid="ignore"):
            dipping = (before * here > 0.0) & (here * after > 0.0)
            dipping &= (np.abs(here) < np.abs(before)) & (np.abs(here) < np.abs(after))
        c0, c1, c2 = condition[:-2], condition[1:-1], condition[2:]
        peaks = np.isfinite(c0) & np.isfinite(c1) & np.isfinite(c2) & (c1 > c0) & (c1 > c2)
        for i in np.flatnonzero(dipping.any(axis=1) | peaks):
            before, here, after = probes[i : i + 3]
            if not (before.state == here.state == after.state):
                continue
            for k in np.flatnonzero(dipping[i]):
                yield before, here, after, lambda p, k=int(k): abs(p.signals[k])
            if peaks[i]:
                yield before, here, after, lambda p: -_log_condition(p)

    def brackets(self) -> int:
        """Neighbouring pairs of evaluated points that bisection will refine."""
        return int(_pair_flags(self.probes, self.tol).sum())

    def _golden(self, a: float, b: float, objective: Callable[[Probe], float], seed: Probe) -> None:
        """Minimize ``objective`` over [a, b]; stop once the state or a sign differs from seed."""
        x1, x2 = b - GOLDEN * (b - a), a + GOLDEN * (b - a)
        p1, p2 = self.evaluate(x1), self.evaluate(x2)
        for _ in range(GOLDEN_STEPS):
            if _differs(p1, seed) or _differs(p2, seed) or b - a <= self.tol:
                return
            f1, f2 = objective(p1), objective(p2)
            if not (math.isfinite(f1) and math.isfinite(f2)):
                return
            if f1 < f2:
                b, x2, p2 = x2, x1, p1
                x1 = b - GOLDEN * (b - a)
                p1 = self.evaluate(x1)
            else:
                a, x1, p1 = x1, x2, p2
                x2 = a + GOLDEN * (b - a)
                p2 = self.evaluate(x2)

    def boundaries(self) -> list[Boundary]:
        found = []
        for left, right in zip(self.probes[:-1], self.probes[1:]):
            if left.state != right.state:
                found.append(boundary_between(left, right, self.labels))
        return found

    def sign_changes(self) -> list[SignChange]:
        signals = np.array([p.signals for p in self.probes])
        if len(self.probes) < 2 or signals.shape[1] == 0:
            return []
        typical: dict[int, float] = {}
        changes = []
        for i, k in zip(*np.nonzero(sign_differs(signals[:-1], signals[1:]))):
            left, right = self.probes[i], self.probes[i + 1]
            small = max(abs(left.signals[k]), abs(right.signals[k]))
            if k not in typical:
                typical[k] = _typical(signals[:, k])
            kind = "zero" if small <= max(typical[k], 1e-300) else "pole"
            changes.append(
                SignChange(self.labels[k], left.s, right.s, kind, left.state != right.state)
            )
        return changes


def _typical(values: np.ndarray) -> float:
    """Median magnitude of a signal over the evaluated points (a scale for zero vs pole)."""
    values = np.abs(values)
    values = values[np.isfinite(values)]
    return float(np.median(values)) if values.size else 0.0


def _pair_flags(probes: Sequence[Probe], tol: float) -> np.ndarray:
    """For each neighbouring pair, whether it needs a midpoint (:meth:`_Search._split`), shape (n - 1,)."""
    if len(probes) < 2:
        return np.zeros(0, dtype=bool)
    s = np.array([p.s for p in probes])
    mid = 0.5 * (s[:-1] + s[1:])
    wide = (s[1:] - s[:-1] > tol) & (s[:-1] < mid) & (mid < s[1:])
    differ = np.array([a.state != b.state for a, b in zip(probes[:-1], probes[1:])])
    signals = np.array([p.signals for p in probes])
    signs = sign_differs(signals[:-1], signals[1:]).any(axis=1)
    return wide & (differ | signs)


def _noting(analyze: Callable[[float], JamResult]) -> Callable[[float], JamResult]:
    """``analyze`` whose exceptions carry a note with the parameter value."""

    def noted(s: float) -> JamResult:
        try:
            return analyze(s)
        except Exception as error:
            if hasattr(error, "add_note"):  # Python >= 3.11
                error.add_note(f"raised by analyze(s) at s = {s!r} during find_boundaries")
            raise

    return noted


def _differs(probe: Probe, seed: Probe) -> bool:
    return probe.state != seed.state or bool(sign_differs(probe.signals, seed.signals).any())


def _log_condition(probe: Probe) -> float:
    value = probe.statics_condition
    return math.log(value) if math.isfinite(value) and value > 0 else math.inf
