"""Per-contact diagnosis of a ``possible`` verdict (and, for a ``not-stable`` one, what failed).

A ``not-stable`` result has no jamming test to split, so its diagnosis names
the failed first-order stability condition, where it failed and the next step
(:func:`stability_advice`); everything below is about ``possible`` results.

Theorem 1 puts every sliding contact in one system, so a ``possible`` verdict
says only that *some* set of sliding contacts could convert to rolling and
sustain a jam. A planner wants to know which contact to fix. Restricting the
jamming inequalities to the columns of a set S of sliding contacts (``c_y,i``
and ``c_z,i`` for i ∈ S; the other intensities zero) is exactly the paper's
test for "the contacts in S convert to rolling while every other sliding
contact keeps sliding with its force on the same cone edge" (eqs. 7–8 for one
contact, 9–10 for a set). So, at the analysed configuration:

* contact i **can stick on its own** iff the system restricted to i's
  columns is feasible: the necessary condition for contact i alone to
  convert and sustain a jam holds (it is not a prediction that it will);
* a set S **jams only together** iff its restricted system is feasible but
  no proper subset's is (a minimal jamming set of size ≥ 2);
* a set R of contacts is a **fix** iff preventing the contacts in R from
  converting (e.g. lower friction or a different contact mode there) makes
  the system restricted to the other contacts infeasible, i.e. jamming
  impossible; the minimal fixes are the minimal sets meeting every minimal
  jamming set.

Feasibility is monotone (a superset of a jamming set jams: set the extra
intensities to 0), so minimal jamming sets are found by increasing size and
pruning supersets. Each set costs one small decision (an exact row test or a
Clarabel LP); there are at most ``2^n_S − 1`` sets, so the search is capped at
``max_sliding`` sliding contacts (default 12, i.e. ≤ 4095 decisions). Every
verdict carries the same kind of proof as the full analysis (a witness or a
certificate on the restricted matrix).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from jampin.analysis.result import JamResult
from jampin.analysis.stability import StabilityFailure
from jampin.decision.certificate import Decision, decide
from jampin.exceptions import InputError
from jampin.tolerances import Tolerances
from jampin.verdict import Verdict

DEFAULT_MAX_SLIDING = 12


@dataclass(frozen=True)
class SubsetDecision:
    """The jamming test restricted to the columns of a set of sliding contacts.

    Attributes:
        contacts: the sliding contacts whose conversion is allowed.
        verdict: ``possible``, ``impossible`` or ``undetermined``.
        margin: jam margin of the restricted system (rows normalized as in
            the full analysis, so it is ≤ the full margin).
        witness: ``[c_y; c_z]`` over the restricted columns (possible only).
        certificate: ``λ`` over the rows of the normalized matrix (impossible only).
    """

    contacts: tuple[str, ...]
    verdict: Verdict
    margin: float
    witness: np.ndarray | None
    certificate: np.ndarray | None


@dataclass(frozen=True)
class Diagnosis:
    """Which sliding contacts can sustain a jam alone, which only together, what to fix.

    Attributes:
        sliding: the sliding contacts of the analysis.
        alone: the restricted test for each sliding contact on its own.
        minimal_jamming_sets: the minimal sets of sliding contacts that can
            jam together (singletons are the contacts that can jam alone).
        minimal_fixes: the minimal sets of contacts whose conversion must be
            prevented for jamming to become impossible.
        decisions: every set decided, by its contacts (sorted as in ``sliding``).
        undetermined: sets whose restricted test was undetermined (treated as
            jamming, the safe side).
        failure: for a ``not-stable`` result, the failed condition (every set
            above is then empty); else None.
        next_step: for a ``not-stable`` result, what to do next; else "".
    """

    sliding: tuple[str, ...]
    alone: dict[str, SubsetDecision]
    minimal_jamming_sets: tuple[tuple[str, ...], ...]
    minimal_fixes: tuple[tuple[str, ...], ...]
    decisions: dict[tuple[str, ...], SubsetDecision]
    undetermined: tuple[tuple[str, ...], ...]
    failure: StabilityFailure | None = None
    next_step: str = ""

    @property
    def stick_alone(self) -> tuple[str, ...]:
        """Sliding contacts that can stick and sustain a jam on their own."""
        return tuple(n for n in self.sliding if self.alone[n].verdict is not Verdict.IMPOSSIBLE)

    @property
    def only_together(self) -> tuple[tuple[str, ...], ...]:
        """Minimal jamming sets of two or more contacts."""
        return tuple(s for s in self.minimal_jamming_sets if len(s) > 1)

    def summary(self) -> str:
        """Readable lines for a planner."""
        if self.failure is not None:
            return (f"not first-order stable: condition {self.failure.condition} fails at "
                    f"{list(self.failure.where)}: {self.failure.detail}\nnext: {self.next_step}")
        lines = [f"can stick on their own: {list(self.stick_alone) or 'none'}"]
        together = [list(s) for s in self.only_together]
        lines.append(f"can stick only together: {together or 'none'}")
        lines.append(f"minimal fixes (prevent these from sticking): {[list(f) for f in self.minimal_fixes]}")
        return "\n".join(lines)


def diagnose(
    result: JamResult,
    tolerances: Tolerances | None = None,
    max_sliding: int = DEFAULT_MAX_SLIDING,
) -> Diagnosis:
    """Diagnose which sliding contacts of a ``possible`` result can jam, and how to fix it.

    A ``not-stable`` result gets a :class:`Diagnosis` with its ``failure`` and
    ``next_step`` (:func:`stability_advice`) and no sets.

    Args:
        result: an analysis with verdict ``possible``, ``undetermined`` or ``not-stable``.
        tolerances: tolerances of the restricted decisions (default: the result's).
        max_sliding: refuse results with more sliding contacts than this.

    Raises:
        InputError: the result is ``impossible`` (nothing to fix: its certificate
            proves no contact can jam), has no jamming matrix, or has too many
            sliding contacts.
    """
    if result.verdict is Verdict.NOT_STABLE and result.failure is not None:
        failure = result.failure
        return Diagnosis((), {}, (), (), {}, (), failure, stability_advice(failure.condition, list(failure.where)))
    if result.verdict not in (Verdict.POSSIBLE, Verdict.UNDETERMINED):
        raise InputError("result", (
            f"verdict is {result.verdict.value}: no sliding contact can stick and sustain a jam "
            "(result.verify() re-checks the certificate), so there is nothing to fix"
        ))
    matrix = result.jamming_matrix
    if matrix is None:
        raise InputError("result", "has no jamming matrix")
    tolerances = tolerances or result.tolerances
    sliding = tuple(c[: -len(":z")] for c in matrix.columns[matrix.n_y :])
    if len(sliding) > max_sliding:
        raise InputError(
            "result",
            f"{len(sliding)} sliding contacts means up to {2 ** len(sliding) - 1} restricted tests; "
            f"max_sliding={max_sliding}",
        )
    normalized = matrix.normalized
    decisions: dict[tuple[str, ...], SubsetDecision] = {}

    def decide_set(subset: tuple[str, ...]) -> SubsetDecision:
        if subset not in decisions:
            decisions[subset] = restricted_decision(normalized, matrix.n_y, sliding, subset, tolerances)
        return decisions[subset]

    minimal: list[tuple[str, ...]] = []
    for size in range(1, len(sliding) + 1):
        for subset in itertools.combinations(sliding, size):
            if any(set(m) <= set(subset) for m in minimal):
                continue
            if decide_set(subset).verdict is not Verdict.IMPOSSIBLE:
                minimal.append(subset)
    fixes = _minimal_fixes(sliding, minimal)
    alone = {name: decide_set((name,)) for name in sliding}
    undetermined = tuple(s for s, d in decisions.items() if d.verdict is Verdict.UNDETERMINED)
    return Diagnosis(sliding, alone, tuple(minimal), fixes, decisions, undetermined)


def stability_advice(condition: int, where: list[str], searched: bool = False) -> str:
    """The next step for a failed first-order stability condition at ``where`` (docs/theory.md §3).

    ``searched``: the advice follows a role search (so it does not suggest one).
    """
    search = "" if searched else "jampin.search_roles ranks the role choices that are first-order stable; "
    if condition == 1:
        return (f"the velocities of {where} are not determined by the roles (A_I singular): {search}"
                "make other joints passive or effort-controlled, or change the contact modes")
    if condition == 2:
        return (f"the intensities {where} are not determined by the efforts (Phi_I singular): {search}"
                "choose other compliant joints, change the contact modes, or move along the plan (a "
                "configuration where Phi_I is singular is isolated)")
    return (f"{where} pull or leave their friction cones: jampin.advice.role_advice.propose_efforts(analyzer, "
            "q, v_plan) finds efforts of the effort-controlled joints that put every contact strictly inside "
            "its cone (with no effort-controlled joint it names the joints that could be made compliant); "
            "otherwise change the motion direction or the contact modes")


def restricted_decision(
    normalized: np.ndarray,
    n_y: int,
    sliding: tuple[str, ...],
    subset: tuple[str, ...],
    tolerances: Tolerances,
) -> SubsetDecision:
    """Decide the jamming inequalities on the columns of ``subset`` only.

    Args:
        normalized: the row-normalized ``X E_J M``, shape (n_J, n_y + n_S).
        n_y: number of y columns (n_S in 3D, 0 in a plane).
        sliding: all sliding contacts, in column order.
        subset: the contacts allowed to convert.
    """
    index = [sliding.index(name) for name in subset]
    y_columns = index if n_y else []
    z_columns = [n_y + i for i in index]
    decision: Decision = decide(normalized[:, y_columns + z_columns], len(y_columns), tolerances)
    return SubsetDecision(subset, decision.verdict, decision.margin, decision.witness, decision.certificate)


def _minimal_fixes(
    sliding: tuple[str, ...], jamming_sets: list[tuple[str, ...]]
) -> tuple[tuple[str, ...], ...]:
    """Minimal hitting sets of ``jamming_sets`` (every set must lose a member)."""
    fixes: list[tuple[str, ...]] = []
    for size in range(1, len(sliding) + 1):
        for candidate in itertools.combinations(sliding, size):
            if any(set(f) <= set(candidate) for f in fixes):
                continue
            if all(set(candidate) & set(s) for s in jamming_sets):
                fixes.append(candidate)
    return tuple(fixes)
