"""The results of a role search (:func:`jampin.search_roles`): each :class:`RoleAssignment`
tried, the :class:`ComplianceSearch` that ranks them, and why none was found."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from jampin.advice.diagnosis import stability_advice
from jampin.analysis.result import JamResult
from jampin.roles import Role
from jampin.verdict import Verdict


@dataclass(frozen=True)
class RoleAssignment:
    """One role partition that was tried, and what the analysis said.

    Attributes:
        effort: the candidate joints made effort-controlled (the other
            candidates are position-controlled), in model order.
        roles: the full role map passed to :class:`jampin.analysis.analyzer.JamAnalyzer`.
        result: the analysis at the configuration, or None if the analyzer
            refused the assignment (see ``error``).
        impossibility_margin: ``s*`` of the module docstring for an
            impossible verdict (≥ 0) and, as evidence only, for an
            undetermined one (``s* > 0`` there means a certificate exists that
            the analysis could not verify; the verdict is left as it is); NaN
            otherwise.
        stability_slack: smallest cone slack over the contacts divided by
            ``max|c|`` (> 0 when condition 3 holds), NaN if the intensities are
            unknown.
        error: why the analyzer refused the assignment (e.g. no
            position-controlled joint moves), else None.
        well_conditioned: both numbers of ``conditioning`` are at most
            ``max_condition``. A partition just short of singular (two
            parallel joint axes both compliant, or a compliant joint that
            moves the contacts only tangentially) can pass the analyzer's
            singularity test, but its verdict hangs on rounding, so it is not
            ranked.
        conditioning: ``1/σ_min`` of ``A_I`` and ``Φ_I`` scaled by the whole
            system (:func:`jampin.advice.ranking.scaled_conditioning`).
        proposed_tau: with ``search_roles(..., propose_efforts=True)``, the
            efforts :func:`jampin.advice.role_advice.propose_efforts` found for an assignment that
            was not first-order stable with the given ones (``result`` is then
            the analysis with them); else None.
        proposal_reason: why no efforts were proposed when they were asked for
            and none was found ("" otherwise).
    """

    effort: tuple[str, ...]
    roles: dict[str, Role]
    result: JamResult | None
    impossibility_margin: float = np.nan
    stability_slack: float = np.nan
    error: str | None = None
    well_conditioned: bool = False
    conditioning: tuple[float, float] = (np.inf, np.inf)
    proposed_tau: dict[str, float] | None = None
    proposal_reason: str = ""

    @property
    def verdict(self) -> Verdict | None:
        """The verdict, or None if the assignment was refused."""
        return None if self.result is None else self.result.verdict


@dataclass(frozen=True)
class ComplianceSearch:
    """All role partitions tried at one configuration.

    Attributes:
        impossible: well-conditioned, first-order stable assignments for which
            jamming is impossible, best first (impossibility margin, then
            stability slack).
        tried: every assignment, in enumeration order; ``len(tried)`` is the
            number of assignments tried.
        counts: number of assignments per verdict value, plus ``"refused"``
            and ``"ill-conditioned"`` (a verdict other than not-stable, but
            ``A_I`` or ``Φ_I`` beyond ``max_condition``: the verdict hangs on
            rounding).
        effort_coordinates: number of effort coordinates every assignment has.
        candidates: the joints that were searched.
        seconds: wall-clock time of the search [s].
        tau: the efforts the search was given, by joint name.
        proposed: the search proposed efforts for assignments failing condition 3
            (``search_roles(..., propose_efforts=True)``).
    """

    impossible: tuple[RoleAssignment, ...]
    tried: tuple[RoleAssignment, ...] = field(repr=False)
    counts: dict[str, int]
    effort_coordinates: int
    candidates: tuple[str, ...]
    seconds: float
    tau: dict[str, float] = field(default_factory=dict)
    proposed: bool = False

    @property
    def best(self) -> RoleAssignment | None:
        """The best-ranked impossible assignment, or None if there is none."""
        return self.impossible[0] if self.impossible else None

    def summary(self) -> str:
        """A few readable lines: counts and the best assignments."""
        lines = [
            f"{len(self.tried)} role assignments tried ({self.effort_coordinates} effort "
            f"coordinate(s) among {len(self.candidates)} candidate joints): "
            + ", ".join(f"{k} {v}" for k, v in self.counts.items())
        ]
        for assignment in self.impossible[:5]:
            lines.append(
                f"  effort {list(assignment.effort)}: impossible, impossibility margin "
                f"{assignment.impossibility_margin:.4g}, stability slack {assignment.stability_slack:.3g}"
            )
        return "\n".join(lines + ([self.explain()] if not self.impossible else []))

    def explain(self) -> str:
        """Why no assignment was found: the dominant failure, its contact and numbers ("" if found)."""
        return explain_search(self)



def explain_search(search: ComplianceSearch) -> str:
    """Why :func:`jampin.search_roles` ranked no assignment: the dominant failure with numbers.

    Empty when an assignment was found. Each assignment's failure is keyed by
    what failed (refused, a stability condition and where, possible,
    undetermined, ill-conditioned); the most common key is explained with the
    first such assignment's details and the efforts used.
    """
    if search.impossible:
        return ""
    reasons: Counter = Counter()
    example: dict[tuple, str] = {}
    for assignment in search.tried:
        result = assignment.result
        if result is None:
            key, text = ("refused",), f"the analyzer refuses it: {assignment.error}"
        elif result.failure is not None:
            failure = result.failure
            key = ("not-stable", failure.condition, failure.where)
            text = f"first-order stability condition {failure.condition} fails: {failure.detail}"
        elif not assignment.well_conditioned:
            key = ("ill-conditioned",)
            text = f"A_I or Phi_I is nearly singular (scaled 1/sigma_min {max(assignment.conditioning):.3g})"
        else:
            key = (result.verdict.value,)
            text = (f"jamming is possible (margin {result.margin:.3g})" if result.verdict.value == "possible"
                    else f"the verdict is {result.verdict.value}")
        reasons[key] += 1
        example.setdefault(key, f"{text} (e.g. effort-controlled {list(assignment.effort)})")
    key, count = reasons.most_common(1)[0]
    tau = ", ".join(f"{n} = {v:g}" for n, v in search.tau.items()) if search.tau else "0 for every joint"
    lines = [
        f"no role assignment makes jamming impossible: in {count} of {len(search.tried)}, "
        f"{example[key]}; with tau: {tau}"
    ]
    if key[0] == "not-stable":
        lines.append(_next_step(search, key))
    for other, n in reasons.most_common()[1:4]:
        lines.append(f"  {n} more: {example[other]}")
    return "\n".join(lines)


def _next_step(search: ComplianceSearch, key: tuple) -> str:
    """What to try next for the dominant stability failure, never what the search already did."""
    condition, where = key[1], list(key[2])
    if condition != 3:
        return stability_advice(condition, where, searched=True)
    if search.effort_coordinates == 0:
        return (
            f"no joint can be effort-controlled with these contact modes (the passive coordinates fill "
            f"every constraint row), so no efforts can keep {where} inside their cones: change the motion "
            "direction (it sets the sliding friction) or the contact modes (a sliding contact planned "
            "rolling adds rows, room for compliant joints), then search again"
        )
    if not search.proposed:
        return (
            "efforts decide condition 3: search_roles(..., propose_efforts=True) finds, for each "
            "assignment, efforts that put every contact strictly inside its cone"
        )
    reasons = {a.proposal_reason for a in search.tried if a.proposal_reason and a.result is not None
               and a.result.failure is not None and a.result.failure.condition == 3}
    said = f" ({sorted(reasons)[0]})" if len(reasons) == 1 else ""
    return (
        f"efforts were proposed for every such assignment and none helps{said}: no role assignment "
        f"and no efforts within the limits keep {where} inside their cones; change the plan: the "
        "motion direction (it sets the sliding friction), the contact modes, or the limits "
        "(jampin.advice.role_advice.propose_efforts(..., limit=))"
    )
