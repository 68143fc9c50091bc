"""What :func:`jampin.find_boundaries` reports: states, evaluated points, boundaries.

A :class:`State` is a verdict with the failed first-order stability condition;
a :class:`Probe` is one evaluated parameter value; a :class:`Boundary` is a
bracket of width at most ``tol`` across which the state changes, with its
cause; a :class:`SignChange` is a bracketed sign change of a monitored signal;
:class:`BoundarySearch` holds them all. The functions at the end turn
neighbouring probes into boundaries, join the brackets around a singular
sample and attribute undetermined bands to the sign changes inside them.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np

from jampin.analysis.result import JamResult
from jampin.plan.sweep import Sweep
from jampin.tolerances import bracket_open
from jampin.verdict import Verdict

SINGULAR_CONDITION = 1e6  # Φ_I condition above which a bracket end counts as near-singular


@dataclass(frozen=True)
class State:
    """The verdict at a configuration and the stability condition that failed (0: none)."""

    verdict: Verdict
    condition: int

    def __str__(self) -> str:
        if self.verdict is Verdict.NOT_STABLE:
            return f"not-stable (condition {self.condition})"
        return self.verdict.value


@dataclass(frozen=True, slots=True)
class Probe:
    """One evaluated point: parameter, state and the monitored signals.

    Attributes:
        s: parameter value.
        state: verdict and failed condition.
        signals: jamming-matrix elements then intensities, shape (n,) (NaN where
            not computed).
        statics_condition: condition number of Φ_I (inf when not computed).
        kinematics_condition: condition number of A_I (NaN for sweep samples,
            which do not record it).
        where: the contacts or coordinates of a stability failure (empty for
            sweep samples).
    """

    s: float
    state: State
    signals: np.ndarray = field(repr=False)
    statics_condition: float
    kinematics_condition: float = np.nan
    where: tuple[str, ...] = ()

    def __lt__(self, other: Probe) -> bool:
        return self.s < other.s


@dataclass(frozen=True)
class Boundary:
    """A change of state between two evaluated points at most ``tol`` apart (2 ``tol`` if joined).

    Attributes:
        s: midpoint of the bracket.
        lo, hi: bracket ends; ``analyze`` was evaluated at both.
        left, right: verdicts at ``lo`` and ``hi``.
        left_state, right_state: verdict and failed condition at ``lo`` and ``hi``.
        cause: what changes across the bracket: ``"singular kinematics"`` (A_I
            is near-singular at a bracket end: the plan's velocities blow up and
            the sliding directions reverse, so Φ jumps), ``"singular statics"``
            (Φ_I is near-singular at a bracket end: intensities and
            jamming-matrix elements pass through infinity),
            ``"jamming matrix"`` (elements change sign, listed in ``signals``),
            ``"intensity"`` (intensities change sign or reach the stability
            tolerance; the contacts are listed) or ``"margin"``
            (none of these; e.g. an undetermined band around a zero crossing).
        signals: labels of the jamming-matrix elements and intensities whose
            sign differs between ``lo`` and ``hi``.
    """

    s: float
    lo: float
    hi: float
    left_state: State
    right_state: State
    cause: str
    signals: tuple[str, ...] = ()

    @property
    def left(self) -> Verdict:
        return self.left_state.verdict

    @property
    def right(self) -> Verdict:
        return self.right_state.verdict

    def __str__(self) -> str:
        where = f" ({', '.join(self.signals)})" if self.signals else ""
        return (
            f"s = {self.s:.10g} (+-{(self.hi - self.lo) / 2:.1e}): {self.left_state} -> "
            f"{self.right_state}; {self.cause}{where}"
        )


@dataclass(frozen=True)
class SignChange:
    """A sign change of one monitored signal, bracketed to ``tol``.

    Attributes:
        label: the element (``"row/column"``) or intensity label.
        lo, hi: bracket ends.
        kind: ``"zero"`` (the signal is small at the bracket ends) or ``"pole"``
            (it is large: Φ_I is singular in between).
        state_changes: True if the state differs between ``lo`` and ``hi``.
    """

    label: str
    lo: float
    hi: float
    kind: str
    state_changes: bool

    @property
    def s(self) -> float:
        return 0.5 * (self.lo + self.hi)


@dataclass(frozen=True)
class BoundarySearch(Sequence):
    """The boundaries found along ``[lo, hi]``; iterates over :class:`Boundary`.

    Attributes:
        boundaries: state changes in increasing s.
        sign_changes: every bracketed sign change of a monitored signal,
            including those across which the state does not change.
        samples: the initial sweep (from :func:`jampin.sweep`), None when it was streamed.
        lo, hi, tol: the search interval and tolerance.
        spacing: sample spacing; guarantee 2 of the module docstring uses it.
        evaluations: number of ``analyze`` calls, samples included.
        seconds: wall-clock time [s].
        first_state: the state at ``lo``.
    """

    boundaries: tuple[Boundary, ...]
    sign_changes: tuple[SignChange, ...]
    samples: Sweep | None = field(repr=False)
    lo: float
    hi: float
    tol: float
    spacing: float
    evaluations: int
    seconds: float
    first_state: State | None = None

    def __getitem__(self, index):
        return self.boundaries[index]

    def __len__(self) -> int:
        return len(self.boundaries)

    def __iter__(self) -> Iterator[Boundary]:
        return iter(self.boundaries)

    def regions(self) -> list[tuple[float, float, State]]:
        """Intervals of constant state: ``(start, end, state)`` covering ``[lo, hi]``."""
        states = [self.boundaries[0].left_state] if self.boundaries else []
        if not self.boundaries:
            return [(self.lo, self.hi, self.first_state)]
        edges = [self.lo] + [b.s for b in self.boundaries] + [self.hi]
        states += [b.right_state for b in self.boundaries]
        return [(edges[i], edges[i + 1], states[i]) for i in range(len(states))]

    def __str__(self) -> str:
        head = (
            f"{len(self.boundaries)} boundaries in [{self.lo:.6g}, {self.hi:.6g}] "
            f"(tol {self.tol:g}, {self.evaluations} analyses, {self.seconds:.3f} s)"
        )
        return "\n".join([head] + [f"  {b}" for b in self.boundaries])


def sign_differs(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Signals that are finite and nonzero on both sides with opposite signs."""
    with np.errstate(invalid="ignore"):
        return np.isfinite(a) & np.isfinite(b) & (a * b < 0.0)


def boundary_between(left: Probe, right: Probe, labels: Sequence[str]) -> Boundary:
    flipped = tuple(labels[k] for k in np.flatnonzero(sign_differs(left.signals, right.signals)))
    n_intensity_start = next((i for i, label in enumerate(labels) if "/" not in label), len(labels))
    conditions = (left.state.condition, right.state.condition)
    kinematics = np.nanmax([left.kinematics_condition, right.kinematics_condition, 0.0])
    if 1 in conditions or kinematics > SINGULAR_CONDITION:
        cause = "singular kinematics"
    elif (
        2 in conditions or max(left.statics_condition, right.statics_condition) > SINGULAR_CONDITION
    ):
        cause = "singular statics"
    elif any(labels.index(f) < n_intensity_start for f in flipped):
        cause = "jamming matrix"
    elif flipped:
        cause = "intensity"
    elif 3 in conditions:
        # an intensity reached zero or a cone edge within the stability tolerance, just
        # before its sign changes
        cause = "intensity"
        flipped = left.where if left.state.condition == 3 else right.where
    else:
        cause = "margin"
    return Boundary(
        0.5 * (left.s + right.s), left.s, right.s, left.state, right.state, cause, flipped
    )


def merge(boundaries: list[Boundary], tol: float) -> list[Boundary]:
    """Join a boundary pair around a state that holds only inside one tolerance window.

    At a singular point sampled exactly (e.g. x = 3/4 on a grid), the state
    there ("not stable, condition 2") differs from both neighbours; the two
    resulting boundaries are reported as one across that point, with a bracket
    of at most ``2 tol`` (or two float spacings, where ``tol`` is below the float
    resolution there and both brackets ended at it). A state met only inside such a window between two
    equal states is kept as two boundaries.
    """
    merged: list[Boundary] = []
    for boundary in boundaries:
        previous = merged[-1] if merged else None
        if (
            previous is not None
            and (boundary.hi - previous.lo <= 2.0 * tol or _at_resolution(previous, boundary, tol))
            and previous.left_state != boundary.right_state
        ):
            signals = tuple(dict.fromkeys(previous.signals + boundary.signals))
            cause = previous.cause if previous.cause.startswith("singular") else boundary.cause
            merged[-1] = Boundary(
                0.5 * (previous.lo + boundary.hi),
                previous.lo,
                boundary.hi,
                previous.left_state,
                boundary.right_state,
                cause,
                signals,
            )
            continue
        merged.append(boundary)
    return merged


def _at_resolution(previous: Boundary, boundary: Boundary, tol: float) -> bool:
    """True if two brackets around one evaluated point both ended at the float resolution."""
    return previous.hi == boundary.lo and not (
        bracket_open(previous.lo, previous.hi, tol) or bracket_open(boundary.lo, boundary.hi, tol)
    )


def attribute_bands(boundaries: list[Boundary], changes: list[SignChange]) -> list[Boundary]:
    """Name the cause of the two edges of a narrow ``undetermined`` band.

    Where an element crosses zero, the margin is near zero on both sides, so
    the verdict passes through ``undetermined`` over a band a few ``tol`` wide
    and the sign change lies inside the band or within one band width of it
    (a certificate tolerates a residual), not across either edge. Edges whose
    cause is ``"margin"`` get the sign changes that lie there.
    """
    result = list(boundaries)
    for i in range(len(result) - 1):
        first, second = result[i], result[i + 1]
        if (
            first.right_state.verdict is not Verdict.UNDETERMINED
            or first.right_state != second.left_state
        ):
            continue
        width = second.hi - first.lo
        inside = [c for c in changes if first.lo - width <= c.lo and c.hi <= second.hi + width]
        if not inside:
            continue
        labels = tuple(dict.fromkeys(c.label for c in inside))
        cause = "jamming matrix" if any("/" in label for label in labels) else "intensity"
        for j in (i, i + 1):
            if result[j].cause == "margin":
                result[j] = Boundary(
                    result[j].s,
                    result[j].lo,
                    result[j].hi,
                    result[j].left_state,
                    result[j].right_state,
                    cause,
                    labels,
                )
    return result


def probe_from_result(s: float, result: JamResult, size: int) -> Probe:
    """The probe of one analysis at ``s``; ``size`` signals (NaN where the result has none)."""
    matrix = (
        np.asarray(result.jamming_matrix.values, dtype=float).ravel()
        if result.jamming_matrix is not None
        else np.array([])
    )
    intensities = result.intensities if result.intensities is not None else np.array([])
    signals = np.full(size, np.nan)
    n_matrix = size - len(result.intensity_labels)
    if matrix.size == n_matrix:
        signals[:n_matrix] = matrix
    if intensities.size:
        signals[n_matrix:] = intensities
    condition = result.failure.condition if result.failure is not None else 0
    return Probe(
        float(s),
        State(result.verdict, condition),
        signals,
        float(result.conditioning.statics),
        float(result.conditioning.kinematics),
        result.failure.where if result.failure is not None else (),
    )
