"""Role advice from what a planner holds: an analyzer (e.g. a bundled scene's) and one plan point.

* :func:`search_analyzer_roles`: :func:`jampin.search_roles` over an analyzer's
  model, contact sources, plane and tolerances, with the full velocity read off
  the analysis of ``(q, v_plan)``;
* :func:`compliant_joints`: which position-controlled joints, made
  effort-controlled one at a time, let :func:`jampin.advice.effort_lp.stabilizing_efforts`
  put every contact strictly inside its cone (each a real analysis with the changed roles).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from jampin.advice.assignments import ComplianceSearch
from jampin.advice.compliance import search_roles
from jampin.advice.effort_lp import EffortProposal, stabilizing_efforts
from jampin.analysis.analyzer import JamAnalyzer, JointValues
from jampin.exceptions import InputError, JampinError
from jampin.roles import Role


def search_analyzer_roles(
    analyzer: JamAnalyzer,
    q: Sequence[float] | np.ndarray,
    v_plan: JointValues,
    tau: JointValues | None = None,
    candidates: Sequence[str] | None = None,
    **options: object,
) -> ComplianceSearch:
    """:func:`jampin.search_roles` at one point of an analyzer's plan.

    ``point = scene.plan(s); search_analyzer_roles(scene.analyzer, point.q, point.v_plan, point.tau)``.
    The motion of the whole system is the one the analyzer's roles give
    (``analyze(q, v_plan, tau).velocity``); the analyzer's passive joints (and
    its joints of more than one coordinate) keep their roles; ``tau`` is read
    as :meth:`JamAnalyzer.analyze` reads it.

    Args:
        analyzer: its model, contact sources (``analyzer.contacts``), plane and tolerances are used.
        q, v_plan, tau: as for :meth:`JamAnalyzer.analyze`.
        candidates: default every position- or effort-controlled joint of one coordinate.
        options: the other keyword arguments of :func:`jampin.search_roles`
            (``limit``, ``max_condition``, ``propose_efforts``, ``executor``).

    Raises:
        InputError: condition 1 fails for the analyzer's roles (the motion is then
            not determined: give :func:`jampin.search_roles` the velocity ``v``),
            or an option is not one of :func:`jampin.search_roles`'s.
    """
    for name in options:
        if name in ("model", "contacts", "q", "v", "fixed", "tau", "plane", "tolerances", "candidates"):
            raise InputError(name, "is set from the analyzer and the plan point here")
    result = analyzer.analyze(q, v_plan, tau)
    if result.failure is not None and result.failure.condition == 1:
        raise InputError("v_plan", (
            f"the analyzer's roles do not determine the motion ({result.failure.detail}); "
            "call jampin.search_roles with the velocity v of the whole system"
        ))
    model, partition = analyzer.model, analyzer.partition
    single = {name for name in partition.joints_with_role(Role.POSITION, Role.EFFORT)
              if model.joints[model.getJointId(name)].nv == 1}
    chosen = tuple(name for name in partition.joints_with_role(Role.POSITION, Role.EFFORT) if name in single) \
        if candidates is None else tuple(candidates)
    fixed = {name: role for role in Role for name in partition.joints_with_role(role) if name not in chosen}
    return search_roles(
        model, analyzer.contacts, q, result.velocity, candidates=chosen, fixed=fixed,
        tau=_named_efforts(analyzer, tau), plane=analyzer.plane, tolerances=analyzer.tolerances, **options,
    )


def _named_efforts(analyzer: JamAnalyzer, tau: JointValues | None) -> dict[str, float]:
    """The group-I efforts by joint name (one-coordinate joints), read as ``analyze`` reads them."""
    values, model = analyzer.efforts(tau), analyzer.model
    one = list(analyzer.partition.group_one)
    named = {}
    for name in analyzer.partition.joints_with_role(Role.PASSIVE, Role.EFFORT):
        joint = model.joints[model.getJointId(name)]
        if joint.nv == 1 and values[one.index(joint.idx_v)] != 0.0:
            named[name] = float(values[one.index(joint.idx_v)])
    return named


@dataclass(frozen=True)
class CompliantJoints:
    """Which position-controlled joints could be made effort-controlled (compliant), checked.

    Attributes:
        joints: the joints for which the analysis with that joint effort-controlled
            admits stabilizing efforts (``proposals[name].tau``).
        proposals: the effort proposal for each joint the analyzer accepted.
        refused: why the analyzer (or the effort LP) refused each other joint.
    """

    joints: tuple[str, ...]
    proposals: Mapping[str, EffortProposal]
    refused: Mapping[str, str]

    def summary(self) -> str:
        """One sentence for a planner."""
        if self.joints:
            return "could be made compliant (stabilizing efforts found with it effort-controlled): " + ", ".join(
                f"{name} (tau {self.proposals[name].tau})" for name in self.joints
            )
        reasons = sorted(set(self.refused.values()))
        return (
            "no position-controlled joint can be made compliant on its own"
            + (f": {reasons[0]}" if len(reasons) == 1 else f"; reasons: {reasons}" if reasons else "")
        )


def compliant_joints(
    analyzer: JamAnalyzer,
    q: Sequence[float] | np.ndarray,
    v_plan: JointValues,
    tau: Mapping[str, float] | None = None,
    jammed: Sequence[str] | None = None,
) -> CompliantJoints:
    """Make each position-controlled joint (one coordinate) effort-controlled and propose efforts.

    Each try is a real :class:`JamAnalyzer` with the changed roles and the other
    position-controlled joints at their entries of ``v_plan``, then
    :func:`jampin.advice.effort_lp.stabilizing_efforts`. First-order stability needs as many
    passive + effort coordinates as constraint rows, so when every such coordinate
    is already passive the analyzer refuses each try and says so (its count).
    """
    model, tau = analyzer.model, dict(tau or {})
    planned = analyzer.planned_velocities(v_plan)
    labels = analyzer.position_labels
    roles = {name: role for role in Role for name in analyzer.partition.joints_with_role(role)}
    proposals: dict[str, EffortProposal] = {}
    refused: dict[str, str] = {}
    rows, free = analyzer.layout.rows, len(analyzer.partition.group_one)
    full = (f"the contacts impose {rows} constraint rows and the passive + effort coordinates already "
            f"fill {free}; first-order stability needs exactly as many, so a joint more is refused")
    for name in analyzer.partition.joints_with_role(Role.POSITION):
        if model.joints[model.getJointId(name)].nv != 1:
            continue
        if free >= rows:  # JamAnalyzer's own count check would refuse the changed roles
            refused[name] = full
            continue
        try:
            changed = JamAnalyzer(model, analyzer.contacts, roles | {name: Role.EFFORT}, analyzer.plane,
                                  analyzer.tolerances)
            plan = {label: float(planned[i]) for i, label in enumerate(labels) if label != name}
            proposal = stabilizing_efforts(changed, q, plan, tau=tau, jammed=jammed)
        except JampinError as error:
            refused[name] = str(error)
            continue
        proposals[name] = proposal
        if proposal.tau is None:
            refused[name] = proposal.reason
    joints = tuple(name for name, p in proposals.items() if p.tau is not None)
    return CompliantJoints(joints, proposals, refused)
