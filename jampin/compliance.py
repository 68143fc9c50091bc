"""Which joints to make compliant: searching role partitions (issue 5, item 4).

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
:func:`scaled_conditioning`) are counted as ``ill-conditioned`` and not
ranked: their verdict depends on rounding.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import clarabel
import numpy as np
import pinocchio as pin
from scipy import sparse

from .analyzer import JamAnalyzer
from .contact import BoundContacts, ContactSource, Mode, bind_all
from .exceptions import InputError, JampinError, UnknownNameError
from .kinematics import contact_kinematics
from .result import JamResult
from .role_advice import explain_search, propose_efforts
from .roles import UNACTUATED_JOINT_TYPES, Role, joints_with_velocity
from .stability import (
    constraint_matrix,
    plane_normal,
    rows_per_contact,
    sliding_directions,
    wrench_matrix,
)
from .tolerances import Tolerances
from .verdict import Verdict

DEFAULT_LIMIT = 5000
DEFAULT_MAX_CONDITION = 1e6


@dataclass(frozen=True)
class RoleAssignment:
    """One role partition that was tried, and what the analysis said.

    Attributes:
        effort: the candidate joints made effort-controlled (the other
            candidates are position-controlled), in model order.
        roles: the full role map passed to :class:`JamAnalyzer`.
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
            system (:func:`scaled_conditioning`).
        proposed_tau: with ``search_roles(..., propose_efforts=True)``, the
            efforts :func:`jampin.propose_efforts` found for an assignment that
            was not first-order stable with the given ones (``result`` is then
            the analysis with them); else None.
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
    """

    impossible: tuple[RoleAssignment, ...]
    tried: tuple[RoleAssignment, ...] = field(repr=False)
    counts: dict[str, int]
    effort_coordinates: int
    candidates: tuple[str, ...]
    seconds: float
    tau: dict[str, float] = field(default_factory=dict)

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
) -> ComplianceSearch:
    """Try every effort/position partition of ``candidates`` at one configuration.

    Args:
        model: the Pinocchio model (robots and workpieces).
        contacts: contact sources, as for :class:`JamAnalyzer`.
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
            :func:`jampin.propose_efforts` (recorded as ``proposed_tau``).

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
        _check_joint(name, joint_names, "fixed")
    candidates = tuple(
        _default_candidates(model, fixed_roles) if candidates is None else candidates
    )
    _check_candidates(model, candidates, fixed_roles, joint_names)
    tau = dict(tau or {})
    for name in tau:
        _check_joint(name, joint_names, "tau")
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    if v.shape != (model.nv,):
        raise InputError("v", f"expected shape ({model.nv},), got {v.shape}")
    contacts = [_PreBound(model, bound) for bound in bind_all(model, contacts)]  # bind once
    constraint_rows = _check_plan(model, contacts, q, v, plane)
    n_effort = constraint_rows - _group_one_size(model, fixed_roles, candidates)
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
    tried = [
        _try(model, contacts, q, v, effort, candidates, fixed_roles, tau, plane, tolerances, max_condition,
             propose_efforts)
        for effort in itertools.combinations(candidates, n_effort)
    ]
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
        tuple(impossible), tuple(tried), counts, n_effort, candidates, time.perf_counter() - start, tau
    )


def holding_efforts(
    model: pin.Model,
    contacts: Sequence[ContactSource],
    q: Sequence[float] | np.ndarray,
    v: Sequence[float] | np.ndarray,
    intensities: Sequence[float] | np.ndarray,
    plane: str | Sequence[float] | None = None,
) -> dict[str, float]:
    """Efforts that hold the system in equilibrium with given contact intensities.

    ``τ = g(q) − Φ c`` (eq. 2) for every joint with one velocity coordinate,
    with Φ built for the sliding directions of the motion ``v``. Used as
    ``tau`` in :func:`search_roles`, every first-order stable assignment then
    has exactly the intensities ``c`` (the effort joints supply their part of
    ``τ``, the position joints the rest), so assignments differ only in their
    jamming matrix.

    Args:
        intensities: desired applicable intensities c_A [N], in the order of
            :attr:`JamAnalyzer.intensity_labels` (3 per rolling contact, 2 in
            a plane, 1 per sliding contact).
    """
    return bound_holding_efforts(model, bind_all(model, contacts), q, v, intensities, plane)


def bound_holding_efforts(
    model: pin.Model,
    bound: Sequence[BoundContacts],
    q: Sequence[float] | np.ndarray,
    v: Sequence[float] | np.ndarray,
    intensities: Sequence[float] | np.ndarray,
    plane: str | Sequence[float] | None = None,
) -> dict[str, float]:
    """:func:`holding_efforts` for contacts already bound to ``model`` (no re-binding)."""
    modes = [m for c in bound for m in c.modes]
    names = [n for c in bound for n in c.names]
    mu = np.concatenate([c.mu for c in bound])
    normal = plane_normal(plane)
    data = model.createData()
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    kinematics = contact_kinematics(model, data, q, bound)
    directions = sliding_directions(kinematics, v, modes, names, Tolerances().slip)
    wrench = wrench_matrix(kinematics, modes, mu, directions, normal)
    c = np.asarray(intensities, dtype=float)
    if c.shape != (wrench.shape[1],):
        raise InputError("intensities", f"expected shape ({wrench.shape[1]},), got {c.shape}")
    efforts = pin.computeGeneralizedGravity(model, data, q) - wrench @ c
    return {
        model.names[j]: float(efforts[model.joints[j].idx_v])
        for j in joints_with_velocity(model)
        if model.joints[j].nv == 1
    }


def impossibility_margin(normalized: np.ndarray, n_y: int) -> float:
    """``s* = max { s : λ ≥ 0, Σλ = 1, N_yᵀλ = 0, N_zᵀλ ≤ −s }`` (NaN if the LP fails).

    ``s* ≥ 0`` iff jamming is impossible for the row-normalized jamming
    matrix ``N`` (Motzkin); ``−inf`` if no ``λ`` has ``N_yᵀλ = 0``.
    Variables ``[λ, s]``; Clarabel minimizes ``−s``.
    """
    m, k = normalized.shape
    n_z = k - n_y
    rows = [
        np.hstack([np.ones((1, m)), np.zeros((1, 1))]),  # Σλ = 1
        np.hstack([normalized[:, :n_y].T, np.zeros((n_y, 1))]),  # N_yᵀλ = 0
        np.hstack([normalized[:, n_y:].T, np.ones((n_z, 1))]),  # N_zᵀλ + s ≤ 0
        np.hstack([-np.eye(m), np.zeros((m, 1))]),  # λ ≥ 0
    ]
    A = sparse.csc_matrix(np.vstack(rows))
    b = np.concatenate([[1.0], np.zeros(n_y + n_z + m)])
    cones = [clarabel.ZeroConeT(1 + n_y), clarabel.NonnegativeConeT(n_z + m)]
    q = np.zeros(m + 1)
    q[m] = -1.0
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    solution = clarabel.DefaultSolver(sparse.csc_matrix((m + 1, m + 1)), q, A, b, cones, settings).solve()
    if solution.status == clarabel.SolverStatus.PrimalInfeasible:
        return -np.inf
    if solution.status not in (clarabel.SolverStatus.Solved, clarabel.SolverStatus.AlmostSolved):
        return np.nan
    weights = _polish(normalized, n_y, np.asarray(solution.x[:m]), float(solution.x[m]))
    combined = normalized.T @ weights
    # the value the λ actually achieves, not the solver's claim
    if np.abs(combined[:n_y]).sum() > 1e-9:
        return np.nan
    return float(-np.max(combined[n_y:]))


def _polish(normalized: np.ndarray, n_y: int, weights: np.ndarray, value: float) -> np.ndarray:
    """Solve the optimal face exactly: support of λ, y-columns zero, active z-columns at −s."""
    weights = np.maximum(weights, 0.0)
    weights /= weights.sum()
    support = weights > 1e-7 * weights.max()
    combined = normalized.T @ weights
    active = np.flatnonzero(combined[n_y:] > -value - 1e-6) + n_y
    columns = list(range(n_y)) + list(active)
    k = int(support.sum())
    # unknowns [λ_S, s]: N_yᵀλ = 0, N_activeᵀλ + s = 0, Σλ = 1
    system = np.zeros((len(columns) + 1, k + 1))
    system[: len(columns), :k] = normalized[support][:, columns].T
    system[n_y : len(columns), k] = 1.0
    system[-1, :k] = 1.0
    rhs = np.zeros(len(columns) + 1)
    rhs[-1] = 1.0
    solution, *_ = np.linalg.lstsq(system, rhs, rcond=None)
    polished = np.zeros_like(weights)
    polished[support] = solution[:k]
    if np.any(polished < 0.0) or abs(polished.sum() - 1.0) > 1e-12:
        return weights
    better = normalized.T @ polished
    if np.abs(better[:n_y]).sum() <= np.abs(combined[:n_y]).sum() + 1e-12 and np.max(better[n_y:]) <= np.max(combined[n_y:]) + 1e-12:
        return polished
    return weights


def stability_slack(result: JamResult, modes: Sequence[Mode], mu: np.ndarray, planar: bool) -> float:
    """Smallest cone slack ``μ c_n − ‖c_t‖`` (rolling) or ``c_n`` (sliding) over ``max|c|``."""
    c = result.intensities
    if c is None:
        return np.nan
    scale = float(np.max(np.abs(c))) or 1.0
    slack, start = np.inf, 0
    for mode, m in zip(modes, mu):
        count = rows_per_contact(mode, planar)
        normal, tangential = c[start], c[start + 1 : start + count]
        start += count
        value = normal if mode is Mode.SLIDING else min(normal, m * normal - np.linalg.norm(tangential))
        slack = min(slack, value / scale)
    return float(slack)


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
        proposed = None
        if propose and result.failure is not None and result.failure.condition == 3:
            proposal = propose_efforts(analyzer, q, v_plan, tau=efforts)
            if proposal.tau is not None:
                result, proposed = proposal.result, proposal.tau
    except JampinError as error:
        return RoleAssignment(effort, roles, None, error=str(error))
    margin = np.nan
    if result.verdict in (Verdict.IMPOSSIBLE, Verdict.UNDETERMINED):
        matrix = result.jamming_matrix
        margin = impossibility_margin(matrix.normalized, matrix.n_y)
    slack = stability_slack(result, analyzer.modes, analyzer.mu, analyzer.planar)
    conditioning = scaled_conditioning(analyzer, q, result)
    well = max(conditioning) <= max_condition
    return RoleAssignment(
        effort, roles, result, margin, slack, well_conditioned=well, conditioning=conditioning,
        proposed_tau=proposed,
    )


def scaled_conditioning(analyzer: JamAnalyzer, q: np.ndarray, result: JamResult) -> tuple[float, float]:
    """How close ``A_I`` and ``Φ_I`` are to singular, scaled by the *whole* system's rows and columns.

    A ranking measure, stricter than the analyzer's singularity test (which
    scales each coordinate by its largest reach at one contact and compares a
    condition number with 1e12): a column that is rounding noise (a joint that
    moves the contact points only tangentially, e.g. a wrist spinning a tool
    about its face normal) must count against a partition. Here every row of ``A`` is scaled by its norm over all
    ``nv`` coordinates, every column ``j`` of ``A_I`` by the norm of the
    contact-point motion ``‖D[:, :, j]‖`` the coordinate causes, and
    ``Φ_I`` (rows: coordinates, columns: intensities) likewise by the
    coordinate's ``‖D[:, :, j]‖`` and the intensity's column norm over all
    coordinates; all scalings are by positive per-unit factors, so the figure
    is still independent of units, but a negligible column stays negligible.
    The figure is ``1 / σ_min`` of the scaled block (its entries are ≤ 1, so
    ``σ_max ≤ √n``): unlike a condition number it also sees a block that is
    rounding noise as a whole (a joint whose axis lies in the plane of all
    contact forces feels none of them).

    Returns:
        ``(kinematics, statics)``; ``inf`` when a scale is zero.
    """
    bound = analyzer.bound_contacts
    kinematics = contact_kinematics(analyzer.model, analyzer.model.createData(), q, bound)
    constraints = constraint_matrix(kinematics, analyzer.modes, analyzer.plane)
    one = analyzer.partition.group_one
    motion = np.sqrt(np.sum(kinematics.jacobians**2, axis=(0, 1)))  # per coordinate, shape (nv,)
    rows = np.linalg.norm(constraints, axis=1)
    if np.any(rows == 0.0) or np.any(motion[one] == 0.0):
        return np.inf, np.inf
    kinematic = _inverse_smallest_singular_value(constraints[:, one] / rows[:, None] / motion[one])
    if result.sliding_directions is None:
        return kinematic, np.inf
    wrench = wrench_matrix(kinematics, analyzer.modes, analyzer.mu, result.sliding_directions, analyzer.plane)
    columns = np.linalg.norm(wrench / np.where(motion > 0, motion, 1.0)[:, None], axis=0)
    if np.any(columns == 0.0):
        return kinematic, np.inf
    static = _inverse_smallest_singular_value(wrench[one] / motion[one][:, None] / columns)
    return kinematic, static


def _inverse_smallest_singular_value(scaled: np.ndarray) -> float:
    """``1 / σ_min`` of a block whose entries are at most 1 after whole-system scaling."""
    smallest = float(np.linalg.svd(scaled, compute_uv=False)[-1])
    return np.inf if smallest == 0.0 else 1.0 / smallest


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


def _check_joint(name: str, joint_names: list[str], where: str) -> None:
    if name not in joint_names:
        raise UnknownNameError("joint with velocity coordinates", name, joint_names, where)


def _default_candidates(model: pin.Model, fixed: dict[str, Role]) -> list[str]:
    return [
        model.names[j]
        for j in joints_with_velocity(model)
        if model.names[j] not in fixed and model.joints[j].shortname() not in UNACTUATED_JOINT_TYPES
    ]


def _check_candidates(
    model: pin.Model, candidates: tuple[str, ...], fixed: dict[str, Role], joint_names: list[str]
) -> None:
    if not candidates:
        raise InputError("candidates", "no candidate joint to search")
    for name in candidates:
        _check_joint(name, joint_names, "candidates")
        if name in fixed:
            raise InputError("candidates", f"joint {name!r} is both a candidate and fixed")
        if model.joints[model.getJointId(name)].nv != 1:
            raise InputError("candidates", f"joint {name!r} has more than one velocity coordinate")
    if len(set(candidates)) != len(candidates):
        raise InputError("candidates", f"repeated names in {list(candidates)}")


def _group_one_size(model: pin.Model, fixed: dict[str, Role], candidates: tuple[str, ...]) -> int:
    """Velocity coordinates that are passive or effort before the search."""
    size = 0
    for j in joints_with_velocity(model):
        name, joint = model.names[j], model.joints[j]
        if name in candidates:
            continue
        role = fixed.get(name)
        if role is None and joint.shortname() in UNACTUATED_JOINT_TYPES:
            role = Role.PASSIVE
        if role in (Role.PASSIVE, Role.EFFORT):
            size += joint.nv
    return size


def _check_plan(
    model: pin.Model,
    contacts: Sequence[ContactSource],
    q: np.ndarray,
    v: np.ndarray,
    plane: str | Sequence[float] | None,
) -> int:
    """Check ``A v = 0`` and return the number of constraint rows."""
    bound = bind_all(model, contacts)
    modes = [m for c in bound for m in c.modes]
    kinematics = contact_kinematics(model, model.createData(), q, bound)
    constraints = constraint_matrix(kinematics, modes, plane_normal(plane))
    residual = constraints @ v
    scale = np.abs(constraints) @ np.abs(v)
    if np.any(np.abs(residual) > 1e-8 * np.maximum(scale, 1e-300)):
        worst = int(np.argmax(np.abs(residual)))
        raise InputError(
            "v",
            f"the planned motion violates the contact constraints (A v has entry {residual[worst]:.3g} "
            f"in row {worst}); v must keep every contact in its planned mode",
        )
    return constraints.shape[0]
