"""Verdict boundaries along a plan: where the verdict or first-order stability changes.

The **state** of a configuration is its verdict together with the first-order
stability condition that failed (0 if none), so a change from "not stable
because Φ_I is singular" to "not stable because a contact pulls" is a boundary
too. :func:`find_boundaries` samples the plan, then bisects every pair of
neighbouring evaluated points whose states differ until they are at most
``tol`` apart, or neighbouring floats: a ``tol`` below the float resolution at
``|s|`` (about ``2.2e-16 |s|``) is met by that resolution, and the bracket's
``hi − lo`` is the width achieved (:func:`jampin.tolerances.bracket_open`).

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
   ``hi − lo ≤ tol`` (or one float spacing, where that is wider) at whose ends ``analyze`` was evaluated and returned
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

from jampin.analysis.result import JamResult
from jampin.plan.boundary_results import (
    Boundary,
    BoundarySearch,
    Probe,
    SignChange,
    State,
    attribute_bands,
    boundary_between,
    merge,
    probe_from_result,
    sign_differs,
)
from jampin.plan.boundary_scan import PEAK, SampleScan
from jampin.plan.sweep import Sweep, sweep
from jampin.tolerances import BISECTION, bisection_tol, bracket_open, midpoint

__all__ = ["Boundary", "BoundarySearch", "Probe", "SignChange", "State", "find_boundaries"]

GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
GOLDEN_STEPS = 60
"""Most narrowing steps of one golden-section search of a dip or peak."""


def find_boundaries(
    analyze: Callable[[float], JamResult],
    lo: float,
    hi: float,
    tol: float = BISECTION,
    samples: int = 201,
    refine: bool = True,
    max_evaluations: int | None = None,
    points: Sequence[float] = (),
    initial: Sweep | SampleScan | None = None,
    analyze_many: Callable[[list[float]], Sequence[JamResult]] | None = None,
) -> BoundarySearch:
    """Every s in ``[lo, hi]`` where the verdict or first-order stability changes.

    Args:
        analyze: ``analyze(s)`` returns a :class:`JamResult`, e.g. ``scene.analyze``.
        lo, hi: the interval of the parameter, ``lo < hi``.
        tol: bracket width of every reported boundary [units of s], or the float
            resolution at the boundary where that is coarser; finite, positive, not a bool.
        samples: number of equally spaced initial samples (≥ 2), endpoints included.
        refine: also run the dip and peak refinements (module docstring).
        max_evaluations: upper bound on ``analyze`` calls (samples included);
            exceeding it raises. Default: a budget that follows the work found
            after sampling, :func:`refinement_budget` analyses beyond the samples
            and ``points``, so any number of samples can be refined.
        points: extra parameter values to evaluate besides the grid (e.g. where
            a boundary is expected); those outside ``[lo, hi]`` are ignored.
        initial: the sweep of ``analyze`` over ``np.linspace(lo, hi, samples)``
            if already done, or the :class:`jampin.plan.boundary_scan.SampleScan` of its
            samples (fed as they streamed, not closed here); it is used instead of
            analysing the samples again.
        analyze_many: ``[analyze(s) for s in values]`` computed at once (e.g. in a
            batch); each bisection round then evaluates all its midpoints in one
            call. Same result as without it.

    Returns:
        A :class:`BoundarySearch` (a sequence of :class:`Boundary`).

    Raises:
        ValueError: bad interval or sample count; :class:`jampin.exceptions.InputError`
            (a ValueError) naming ``tol`` for a bad tolerance.
        RuntimeError: more than ``max_evaluations`` analyses were needed.
    """
    tol = bisection_tol(tol)
    lo, hi = float(lo), float(hi)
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
    if isinstance(initial, SampleScan):
        scan, owned, swept = initial, False, None
        if scan.n != samples:
            raise ValueError("find_boundaries: initial does not scan linspace(lo, hi, samples)")
    else:
        if initial is None:
            initial = sweep(analyze, grid, progress=False)
        elif not np.array_equal(initial.s, grid):
            raise ValueError("find_boundaries: initial is not the sweep of linspace(lo, hi, samples)")
        scan, owned, swept = SampleScan.of_sweep(initial, refine), True, initial
    try:
        return _run(search, scan, grid, points, refine, max_evaluations, swept, (lo, hi, tol, samples), start)
    finally:
        if owned:
            scan.close()


def _run(search: _Search, scan: SampleScan, grid: np.ndarray, points: Sequence[float], refine: bool,
         max_evaluations: int | None, swept: Sweep | None, interval: tuple, start: float) -> BoundarySearch:
    """The search from the scanned samples (the part of :func:`find_boundaries` after sampling)."""
    lo, hi, tol, samples = interval
    search.labels = scan.labels
    inside = sorted({float(p) for p in points if lo < float(p) < hi})
    extra = [p for p in inside if grid[np.searchsorted(grid, p)] != p]  # not a sample
    search.start(scan, grid, extra)
    search.evaluations = samples
    for s in extra:
        search.evaluate(s)
    if max_evaluations is None:
        search.budget = search.evaluations + refinement_budget(search, grid, refine)
    search.bisect_all()
    if refine:
        search.refine_dips()
        search.bisect_all()
    boundaries = merge(search.boundaries(), tol)
    changes = search.sign_changes()
    boundaries = attribute_bands(boundaries, changes)
    return BoundarySearch(
        tuple(boundaries),
        tuple(changes),
        swept,
        lo,
        hi,
        tol,
        (hi - lo) / (samples - 1),
        search.evaluations,
        time.perf_counter() - start,
        scan.first_state,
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
    dips = len(search.scan.dips) if refine else 0
    return 4 * steps * (search.brackets() + 1) + (GOLDEN_STEPS + 2 + 4 * steps) * dips


class _Search:
    """The sorted evaluated points that matter and the refinement steps on them.

    Of the samples, only those next to a bracket or a dip are kept as probes
    (:class:`jampin.plan.boundary_scan.SampleScan`); two kept samples that are not
    neighbours on the grid are not a pair. Every point evaluated besides the
    samples lies between two kept samples.
    """

    def __init__(self, analyze: Callable[[float], JamResult], tol: float, budget: float) -> None:
        self.analyze = analyze
        self.tol = tol
        self.budget = budget
        self.probes: list[Probe] = []
        self.labels: tuple[str, ...] = ()
        self.evaluations = 0
        self.analyze_many: Callable[[list[float]], Sequence[JamResult]] | None = None
        self.scan: SampleScan | None = None
        self.grid_index: dict[float, int] = {}
        self.kept: dict[int, Probe] = {}

    def start(self, scan: SampleScan, grid: np.ndarray, extra: Sequence[float]) -> None:
        """Keep the samples around the scan's pairs and dips and around the ``extra`` points."""
        self.scan = scan
        kept = set(scan.kept())
        for s in extra:
            k = int(np.searchsorted(grid, s))
            kept.update((k - 1, k))
        self.kept = {k: scan.probe(k) for k in sorted(kept)}
        self.probes = list(self.kept.values())  # sorted: the grid is increasing
        self.grid_index = {probe.s: k for k, probe in self.kept.items()}

    def pairs(self) -> Iterator[tuple[Probe, Probe]]:
        """Neighbouring evaluated points among the probes (not two samples with a gap)."""
        index = self.grid_index
        for left, right in zip(self.probes[:-1], self.probes[1:]):
            a, b = index.get(left.s), index.get(right.s)
            if a is None or b is None or b == a + 1:
                yield left, right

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
        """True if the pair needs a midpoint: open (wider than tol, above the float resolution)
        and differing in state or signs."""
        if not bracket_open(left.s, right.s, self.tol):
            return False
        return left.state != right.state or sign_differs(left.signals, right.signals).any()

    def bisect_all(self) -> None:
        """Insert midpoints until no neighbouring pair differs over more than tol.

        Only the pairs that need a midpoint, and the halves they are split into,
        are looked at again: the cost follows the brackets, not the samples.
        """
        work = [pair for pair in self.pairs() if self._split(*pair)]
        while work:
            halves = []
            mids = self.evaluate_many([float(midpoint(left.s, right.s)) for left, right in work])
            for (left, right), mid in zip(work, mids):
                halves += [pair for pair in ((left, mid), (mid, right)) if self._split(*pair)]
            work = halves

    def refine_dips(self) -> None:
        """Golden-section refinement of near-zero dips and condition-number peaks at samples."""
        for before, here, after, objective in self.dips():
            self._golden(before.s, after.s, objective, here)

    def dips(self) -> Iterator[tuple[Probe, Probe, Probe, Callable]]:
        """``(before, here, after, objective)`` of every dip or peak at a sample.

        A dip: a signal whose magnitude has a strict local minimum at a sample,
        without a sign change; a peak: a strict local maximum of cond(Φ_I); both
        where the sample and its two neighbours have the same state.
        """
        for dip in self.scan.dips:
            before, here, after = (self.kept[dip.centre + k] for k in (-1, 0, 1))
            if dip.signal == PEAK:
                yield before, here, after, lambda p: -_log_condition(p)
            else:
                yield before, here, after, lambda p, k=dip.signal: abs(p.signals[k])

    def brackets(self) -> int:
        """Neighbouring pairs of evaluated points that bisection will refine."""
        return sum(1 for pair in self.pairs() if self._split(*pair))

    def _golden(self, a: float, b: float, objective: Callable[[Probe], float], seed: Probe) -> None:
        """Minimize ``objective`` over [a, b]; stop once the state or a sign differs from seed, or
    [a, b] is at most tol wide or too narrow for two distinct inner points (float resolution)."""
        x1, x2 = b - GOLDEN * (b - a), a + GOLDEN * (b - a)
        p1, p2 = self.evaluate(x1), self.evaluate(x2)
        for _ in range(GOLDEN_STEPS):
            if _differs(p1, seed) or _differs(p2, seed) or b - a <= self.tol or not a < x1 < x2 < b:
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
        return [
            boundary_between(left, right, self.labels)
            for left, right in self.pairs()
            if left.state != right.state
        ]

    def sign_changes(self) -> list[SignChange]:
        """Every sign change between neighbouring evaluated points, called a zero or a pole
        by comparing the signal's size there with its median size over all evaluated points."""
        if not self.labels:
            return []
        typical: dict[int, float] = {}
        changes = []
        for left, right in self.pairs():
            for k in np.flatnonzero(sign_differs(left.signals, right.signals)).tolist():
                small = max(abs(left.signals[k]), abs(right.signals[k]))
                if k not in typical:
                    besides = [p.signals[k] for p in self.probes if p.s not in self.grid_index]
                    typical[k] = self.scan.typical(k, besides)
                kind = "zero" if small <= max(typical[k], 1e-300) else "pole"
                changes.append(
                    SignChange(self.labels[k], left.s, right.s, kind, left.state != right.state)
                )
        return changes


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
