"""Which joints to make compliant: searching role partitions.

First-order stability (the paper's §3) presumes that "the joints of the
manipulator have been partitioned into position- and effort-controlled
subsets". This module searches that choice: given a model, its contacts, a
configuration q and the planned motion v of the whole system, it tries every
partition of a set of candidate joints into effort- and position-controlled
ones and keeps those that are first-order stable and for which jamming is
impossible (Theorem 1).

Counting. First-order stability needs exactly as many passive + effort
coordinates as contact constraint rows (3 per rolling contact, 2 in a plane,
1 per sliding contact), so with ``n`` candidate joints of one coordinate each
and ``k`` effort coordinates needed, there are ``C(n, k)`` assignments
(``C(7, 2) = 21`` for a Panda with two sliding contacts, ``C(16, 4) = 1820``
for an Allegro hand with a free object and ten constraint rows). Each costs
one analysis (a few ``nv × nv`` solves and at most one small LP, ~0.1–1 ms),
so the search is exhaustive up to a cap (``limit``, default 5000
assignments, i.e. a few seconds); above the cap it refuses and says how many
assignments there would be, so the caller can fix the role of some joints.

Ranking. Every impossible verdict has margin 0, so impossible assignments are
ranked by their **impossibility margin** ``s* = max { s : λ ≥ 0, Σλ = 1,
N_yᵀλ = 0, N_zᵀλ ≤ −s·1 }`` over the row-normalized jamming matrix ``N``
(``s* ≥ 0`` exactly when a Motzkin certificate exists, and a larger ``s*``
means the best certificate combines the rows into one whose z-entries are all
at least ``s*`` below zero, so it survives larger changes of the z-columns),
then by their conditioning, then by their first-order stability slack (how far the rolling forces are
inside their cones and the sliding forces from zero, relative to ``max|c|``).
Assignments whose ``A_I`` or ``Φ_I`` is nearly singular (``1/σ_min`` after
scaling by the whole system above ``max_condition``, default 1e6; see
:func:`jampin.advice.ranking.scaled_conditioning`) are counted as ``ill-conditioned`` and not
ranked: their verdict depends on rounding.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from functools import partial

import numpy as np
import pinocchio as pin

from jampin.advice.assignments import ComplianceSearch, RoleAssignment
from jampin.advice.holding import bound_holding_efforts, holding_efforts
from jampin.advice.ranking import impossibility_margin, scaled_conditioning, stability_slack
from jampin.advice.effort_lp import stabilizing_efforts
from jampin.advice.search_inputs import (
    check_candidates,
    check_joint,
    check_plan,
    default_candidates,
    group_one_size,
)
from jampin.analysis.analyzer import JamAnalyzer
from jampin.contacts.contact import BoundContacts, ContactSource, bind_all
from jampin.exceptions import InputError, JampinError
from jampin.plan.executor import map_chunks
from jampin.roles import Role, joints_with_velocity
from jampin.solvers import SolverCache
from jampin.tolerances import Tolerances
from jampin.verdict import Verdict

__all__ = [
    "ComplianceSearch",
    "RoleAssignment",
    "assignment_count",
    "bound_holding_efforts",
    "holding_efforts",
    "impossibility_margin",
    "scaled_conditioning",
    "search_roles",
    "stability_slack",
]

DEFAULT_LIMIT = 5000
DEFAULT_MAX_CONDITION = 1e6


def assignment_count(n_candidates: int, n_effort: int) -> int:
    """Number of ways to make ``n_effort`` of ``n_candidates`` joints effort-controlled."""
    if n_effort < 0 or n_effort > n_candidates:
        return 0
    return math.comb(n_candidates, n_effort)


def search_roles(
    model: pin.Model,
    contacts: Sequence[ContactSource],
    q: Sequence[float] | np.ndarray,
    v: Sequence[float] | np.ndarray,
    candidates: Sequence[str] | None = None,
    fixed: Mapping[str, Role | str] | None = None,
    tau: Mapping[str, float] | None = None,
    plane: str | Sequence[float] | None = None,
    tolerances: Tolerances = Tolerances(),
    limit: int = DEFAULT_LIMIT,
    max_condition: float = DEFAULT_MAX_CONDITION,
    propose_efforts: bool = False,
    executor: Executor | None = None,
) -> ComplianceSearch:
    """Try every effort/position partition of ``candidates`` at one configuration.

    Args:
        model: the Pinocchio model (robots and workpieces).
        contacts: contact sources, as for :class:`JamAnalyzer` (point and face
            contacts; a face has the rows of its mode, docs/theory.md §8). From a
            bundled scene or an analyzer: :func:`jampin.advice.analyzer_roles.search_analyzer_roles`.
        q: configuration, shape (nq,).
        v: the planned generalized velocity of the whole system, shape (nv,)
            [m/s, rad/s; free-flyer velocities body-local as in Pinocchio]. It
            must satisfy the contact constraints (``A v = 0``); each
            assignment plans its position-controlled coordinates at their
            entries of ``v``.
        candidates: joints (one velocity coordinate each) that may be effort-
            or position-controlled. Default: every joint with velocity
            coordinates that is not a free-flyer or planar joint and not in
            ``fixed``.
        fixed: roles of the joints that are not searched (free-flyer and
            planar joints default to passive, as in :class:`JamAnalyzer`).
        tau: effort [N or N·m] each joint applies when it is effort-controlled
            or passive, by joint name (default 0 for every joint).
        plane: as for :class:`JamAnalyzer`.
        tolerances: numerical tolerances.
        limit: refuse to try more than this many assignments.
        max_condition: rank only assignments whose ``A_I`` and ``Φ_I`` have
            equilibrated condition numbers at most this.
        propose_efforts: for an assignment whose contacts leave their cones
            with ``tau`` (condition 3), analyse it again with the efforts of
            :func:`jampin.advice.role_advice.propose_efforts` (recorded as ``proposed_tau``;
            rolling polygon faces are not proposed for, see there).
        executor: try the assignments in chunks on this
            :class:`concurrent.futures.Executor` (``contacts`` must pickle;
            see :mod:`jampin.plan.executor`); None tries them here.

    Returns:
        A :class:`ComplianceSearch`.

    Raises:
        UnknownNameError: a candidate, fixed or tau name is not a joint.
        InputError: ``v`` violates the contact constraints, a candidate has
            more than one velocity coordinate, the counts admit no assignment,
            or there are more than ``limit`` assignments.
    """
    start = time.perf_counter()
    fixed_roles = {name: Role(role) for name, role in dict(fixed or {}).items()}
    joint_names = [model.names[j] for j in joints_with_velocity(model)]
    for name in fixed_roles:
        check_joint(name, joint_names, "fixed")
    candidates = tuple(
        default_candidates(model, fixed_roles) if candidates is None else candidates
    )
    check_candidates(model, candidates, fixed_roles, joint_names)
    tau = dict(tau or {})
    for name in tau:
        check_joint(name, joint_names, "tau")
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    if v.shape != (model.nv,):
        raise InputError("v", f"expected shape ({model.nv},), got {v.shape}")
    sources = contacts
    bound_contacts = bind_all(model, contacts)
    contacts = [_PreBound(model, bound) for bound in bound_contacts]  # bind once
    constraint_rows = check_plan(model, contacts, q, v, plane)
    n_effort = constraint_rows - group_one_size(model, fixed_roles, candidates)
    count = assignment_count(len(candidates), n_effort)
    if count == 0:
        raise InputError(
            "candidates",
            f"the contacts impose {constraint_rows} constraint rows, so {n_effort} of the "
            f"{len(candidates)} candidate joints would have to be effort-controlled: no assignment",
        )
    if count > limit:
        raise InputError(
            "candidates",
            f"{count} assignments (C({len(candidates)}, {n_effort})) exceed limit={limit}; "
            "fix the roles of some candidate joints or raise the limit",
        )
    efforts = list(itertools.combinations(candidates, n_effort))
    # in this process the contacts bound above serve every chunk; a worker binds its own
    try_chunk, given = (_try_chunk, contacts) if executor is None else (_try_sources, tuple(sources))
    work = partial(
        try_chunk, model, given, q, v, candidates, fixed_roles, tau, plane,
        tolerances, max_condition, propose_efforts,
    )
    # the same chunks with or without an executor: a chunk shares one solver setup, and a margin
    # from a reused setup depends (~1e-11) on the problems solved in it before, so serial and
    # parallel runs agree to the last bit only if they chunk alike
    size = max(1, math.ceil(len(efforts) / 64))
    pieces = [efforts[first : first + size] for first in range(0, len(efforts), size)]
    tried = [a for part in map_chunks(executor, work, pieces, progress=False) for a in part]
    impossible = sorted(
        (a for a in tried if a.verdict is Verdict.IMPOSSIBLE and a.well_conditioned),
        key=lambda a: (
            -round(a.impossibility_margin, 9),
            max(a.conditioning),
            -np.nan_to_num(a.stability_slack, nan=-np.inf),
        ),
    )
    counts = {verdict.value: sum(a.verdict is verdict for a in tried) for verdict in Verdict}
    counts["refused"] = sum(a.result is None for a in tried)
    counts["ill-conditioned"] = sum(
        a.result is not None and a.verdict is not Verdict.NOT_STABLE and not a.well_conditioned
        for a in tried
    )
    return ComplianceSearch(
        tuple(impossible), tuple(tried), counts, n_effort, candidates, time.perf_counter() - start, tau,
        proposed=propose_efforts,
    )


def _try_sources(model: pin.Model, sources: Sequence[ContactSource], *rest: object) -> list[RoleAssignment]:
    """:func:`_try_chunk` with ``sources`` bound here (in a worker); ``rest`` as for it."""
    return _try_chunk(model, [_PreBound(model, bound) for bound in bind_all(model, sources)], *rest)


def _try_chunk(
    model: pin.Model,
    contacts: Sequence[ContactSource],
    q: np.ndarray,
    v: np.ndarray,
    candidates: tuple[str, ...],
    fixed_roles: Mapping[str, Role],
    tau: Mapping[str, float],
    plane: str | Sequence[float] | None,
    tolerances: Tolerances,
    max_condition: float,
    propose: bool,
    efforts: Sequence[tuple[str, ...]],
) -> list[RoleAssignment]:
    """:func:`_try` for each of ``efforts``, with one solver setup cache for the chunk."""
    cache = SolverCache()  # every assignment's impossibility-margin LP has the same shape
    return [
        _try(model, contacts, q, v, effort, candidates, fixed_roles, tau, plane, tolerances,
             max_condition, cache, propose)
        for effort in efforts
    ]


def _try(
    model: pin.Model,
    contacts: Sequence[ContactSource],
    q: np.ndarray,
    v: np.ndarray,
    effort: tuple[str, ...],
    candidates: tuple[str, ...],
    fixed: dict[str, Role],
    tau: dict[str, float],
    plane: str | Sequence[float] | None,
    tolerances: Tolerances,
    max_condition: float,
    cache: SolverCache | None = None,
    propose: bool = False,
) -> RoleAssignment:
    roles = dict(fixed)
    roles.update({name: Role.EFFORT if name in effort else Role.POSITION for name in candidates})
    try:
        analyzer = JamAnalyzer(model, contacts, roles, plane, tolerances)
        v_plan = {
            name: _joint_slice(model, name, v)
            for name in analyzer.partition.joints_with_role(Role.POSITION)
        }
        efforts = {
            name: _joint_slice(model, name, np.full(model.nv, float(tau.get(name, 0.0))))
            for name in analyzer.partition.joints_with_role(Role.PASSIVE, Role.EFFORT)
            if name in tau
        }
        result = analyzer.analyze(q, v_plan, efforts)
        proposed, reason = None, ""
        if propose and result.failure is not None and result.failure.condition == 3:
            proposal = stabilizing_efforts(analyzer, q, v_plan, tau=efforts)
            if proposal.tau is not None:
                result, proposed = proposal.result, proposal.tau
            else:
                reason = proposal.reason
    except JampinError as error:
        return RoleAssignment(effort, roles, None, error=str(error))
    margin = np.nan
    if result.verdict in (Verdict.IMPOSSIBLE, Verdict.UNDETERMINED):
        matrix = result.jamming_matrix
        margin = impossibility_margin(matrix.normalized, matrix.n_y, cache)
    slack = stability_slack(result, analyzer, q)
    conditioning = scaled_conditioning(analyzer, q, result)
    well = max(conditioning) <= max_condition
    return RoleAssignment(
        effort, roles, result, margin, slack, well_conditioned=well, conditioning=conditioning,
        proposed_tau=proposed, proposal_reason=reason,
    )


@dataclass(frozen=True)
class _PreBound:
    """A contact source already bound to one model (so each assignment does not re-bind)."""

    model: pin.Model
    bound: BoundContacts

    def bind(self, model: pin.Model) -> BoundContacts:
        if model is not self.model:
            raise InputError("contacts", "a pre-bound contact source was given another model")
        return self.bound


def _joint_slice(model: pin.Model, name: str, values: np.ndarray) -> float | np.ndarray:
    joint = model.joints[model.getJointId(name)]
    part = values[joint.idx_v : joint.idx_v + joint.nv]
    return float(part[0]) if joint.nv == 1 else part
