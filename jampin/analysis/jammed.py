"""Which position-controlled joints are jammed (E_J), and the decision over them.

The paper takes E_J, the joints that jam, as known. Leaving a joint out of E_J
only removes inequalities from ``X E_J M c > 0``, so it can never create a false
``impossible``; keeping a joint that cannot jam can (docs/theory.md §4). So
jampin keeps only the joints that surely jam, in two stages:

1. **still** (before the statics): a candidate joint whose speed at the
   contacts, ``|v_j| · max_k ‖D_k[:, j]‖``, is at most ``Tolerances.moving`` of
   the fastest joint's stands still up to planner noise. Its error has no
   trustworthy sign, so it is left out. (A joint that moves no contact at all
   is judged by stage 2.)
2. **free** (after the jamming matrix): a candidate whose row of ``X E_J M`` is
   zero, exactly or at rounding level (the rule of
   :func:`jampin.analysis.jamming_matrix.rounding_rows`), is one whose effort no
   conversion force changes: it is kinematically free of the jam and keeps
   moving, so it is left out. If *every* candidate is free, no joint can jam:
   the verdict is ``impossible`` when all those rows are exactly zero (a zero
   row is its own certificate) and ``undetermined`` when some are only zero up
   to rounding (their signs are unknown).

The candidates come from a policy (:class:`JamPolicy`): the moving joints (the
default), a list of names, or the robust ``each`` policy, which answers
``impossible`` only if jamming is impossible for every non-empty subset of the
moving, loaded joints. By monotonicity (a witness for a subset is a witness for
each of its joints) that is: impossible for every single one.
"""

from __future__ import annotations

from enum import Enum

import numpy as np

from jampin.decision.certificate import decide_batch
from jampin.decision.decision_record import ROWS, BatchDecision
from jampin.decision.motzkin import certificate_residual
from jampin.tolerances import Tolerances
from jampin.verdict import IMPOSSIBLE, POSSIBLE, UNDETERMINED

# Why a position-controlled coordinate is or is not in E_J (``BatchResult.left_out``).
JAMMED = 0  # in E_J
UNNAMED = 1  # an explicit list of jammed joints does not name it
STILL = 2  # its speed at the contacts is below Tolerances.moving of the fastest joint's
FREE = 3  # its row of X E_J M is zero (exactly or up to rounding): no conversion force loads it
ALONE = 4  # policy "each": another joint can jam on its own, and the verdict rests on that one

#: The reason of each code, as results and outputs name it.
REASONS = {UNNAMED: "unnamed", STILL: "still", FREE: "free", ALONE: "alone"}
#: One sentence per reason (``JamResult.explain``).
REASON_TEXT = {
    "unnamed": "not named as jammed",
    "still": "stands still (its speed at the contacts is below Tolerances.moving of the fastest joint's)",
    "free": "free of the jam (no conversion force changes its effort: its row of M is zero)",
    "alone": "not needed: policy 'each' decides one joint at a time, and another jams on its own",
}


class JamPolicy(str, Enum):
    """How the jammed joints E_J are chosen when no list of names is given.

    * ``MOVING``: the moving joints that some conversion force loads (default).
    * ``EACH``: the same joints, each on its own: ``impossible`` only if jamming
      is impossible for every one of them alone (hence for every subset).
    """

    MOVING = "moving"
    EACH = "each"


# The policy codes a pipeline receives (with the candidate mask).
MOVING, NAMED, EACH = 0, 1, 2


def initial_reasons(candidates: np.ndarray, policy: np.ndarray) -> np.ndarray:
    """Reason codes before the pipeline: candidates ``JAMMED``, the rest ``UNNAMED`` or ``STILL``.

    ``candidates``: shape (B, n_II) bool; ``policy``: the policy code of each
    configuration, (B,). Returns int8 codes of the candidates' shape.
    """
    if np.count_nonzero(candidates) == candidates.size:  # the usual case (count_nonzero: no ufunc)
        return np.zeros(candidates.shape, dtype=np.int8)
    if len(policy) == 1:
        return (~candidates).view(np.int8) * np.int8(UNNAMED if policy[0] == NAMED else STILL)
    codes = (~candidates).view(np.int8) * np.int8(STILL)
    named = policy == NAMED
    if np.count_nonzero(named):
        codes[named] = (~candidates[named]).view(np.int8) * np.int8(UNNAMED)
    return codes


def still_joints(v_two: np.ndarray, lever: np.ndarray, moving: float) -> np.ndarray:
    """Coordinates that stand still up to noise: ``|v_j| · lever_j ≤ moving · max_i |v_i| · lever_i``.

    Args:
        v_two: planned group-II velocities, shape (B, n_II) [m/s or rad/s].
        lever: each coordinate's largest effect at a contact, ``max_k ‖D_k[:, j]‖``,
            shape (B, n_II) [m/rad or 1]: so ``|v_j| · lever_j`` is a speed [m/s]
            and the rule is independent of units and of revolute vs prismatic joints.
        moving: ``Tolerances.moving``.

    Returns:
        Shape (B, n_II) bool. A coordinate that moves no contact (lever 0) is not
        still: whether it jams is the free-row rule's question.
    """
    speed = np.abs(v_two) * lever
    top = speed.max(axis=1, initial=0.0, keepdims=True)
    return (lever > 0.0) & (speed <= moving * top)


def select_rows(
    normalized: np.ndarray, candidates: np.ndarray, noise: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """E_J after the free-row rule, the rows to treat as noise, and the free rows left out.

    Args:
        normalized: unit-normalized rows of ``X E_J M``, (B, n_II, n_c); rows
            outside ``candidates`` are zero.
        candidates: moving candidate rows, (B, n_II) bool.
        noise: candidate rows at rounding level, (B, n_II) bool.

    Returns:
        ``(jammed, noise, free)``, each (B, n_II) bool: where some candidate row is
        not free, ``jammed`` is those rows, no noise, and ``free`` the rows left
        out; where every candidate is free, ``jammed`` is all candidates and, if any
        of them is only zero up to rounding, all are noise (so ``undetermined``).
    """
    free = candidates & (noise | ~normalized.any(axis=2))  # rounding-level or exactly zero rows
    if not np.count_nonzero(free):  # the usual case
        return candidates, noise, free
    real = candidates & ~free
    loaded = real.any(axis=1, keepdims=True)
    jammed = np.where(loaded, real, candidates)
    unsure = ~loaded & noise.any(axis=1, keepdims=True)
    return jammed, candidates & unsure, free & loaded


def decide_jam(
    normalized: np.ndarray,
    candidates: np.ndarray,
    noise: np.ndarray,
    n_y: int,
    tolerances: Tolerances,
    programs: object,
    policy: np.ndarray,
) -> tuple[BatchDecision, np.ndarray, np.ndarray]:
    """The decision of Theorem 1 over the jammed rows chosen by :func:`select_rows`.

    ``policy``: the policy code of each configuration, (B,) int. Returns
    ``(decision, jammed, reasons)``: the decision (certificates over the group-II
    rows), E_J (B, n_II) bool, and the codes of the rows this step left out
    (``FREE`` or ``ALONE``; ``JAMMED`` elsewhere), (B, n_II) int8, or None if it
    left none out.
    """
    jammed, unsure, free = select_rows(normalized, candidates, noise)
    decision = decide_batch(normalized, jammed, n_y, tolerances, programs, unsure)
    each = policy == EACH
    reasons = None if jammed is candidates else free.astype(np.int8) * np.int8(FREE)
    if not np.count_nonzero(each):
        return decision, jammed, reasons
    reasons = np.zeros(jammed.shape, dtype=np.int8) if reasons is None else reasons
    return _decide_each(normalized, jammed, each & ~unsure.any(axis=1), n_y, tolerances, programs, decision, reasons)


def _decide_each(
    normalized: np.ndarray,
    jammed: np.ndarray,
    each: np.ndarray,
    n_y: int,
    tolerances: Tolerances,
    programs: object,
    whole: BatchDecision,
    reasons: np.ndarray,
) -> tuple[BatchDecision, np.ndarray, np.ndarray]:
    """Policy ``each``: one system per jammed row; possible iff some row can jam alone.

    ``impossible`` when every single row is (each row's certificate is itself;
    their mean is a certificate of the whole system, reported); ``possible``
    with the best single row's witness, E_J being that row; else ``undetermined``.
    ``each``: the configurations under this policy, (B,) bool; ``whole``: the
    decision of the whole systems, kept where a system has one row.
    """
    several = (jammed.sum(axis=1) > 1) & each
    if not several.any():  # one row (or none sure) each: the whole system is that row
        return whole, jammed, reasons
    count, n_two, _ = normalized.shape
    owners, rows = np.nonzero(jammed & several[:, None])
    masks = np.zeros((len(rows), n_two), dtype=bool)
    masks[np.arange(len(rows)), rows] = True
    singles = decide_batch(normalized[owners], masks, n_y, tolerances, programs)
    verdict, margin, proof = whole.verdict.copy(), whole.margin.copy(), whole.proof_value.copy()
    witness, certificate = whole.witness.copy(), whole.certificate.copy()
    method, status = whole.method.copy(), list(whole.solver_status)
    jammed = jammed.copy()
    for b in np.flatnonzero(several).tolist():
        mine = np.flatnonzero(owners == b)
        codes = singles.verdict[mine]
        if (codes == POSSIBLE).any():
            best = mine[np.argmax(np.where(codes == POSSIBLE, singles.margin[mine], -np.inf))]
            verdict[b], margin[b], proof[b] = POSSIBLE, singles.margin[best], singles.proof_value[best]
            witness[b], certificate[b], method[b] = singles.witness[best], np.nan, singles.method[best]
            status[b] = singles.solver_status[best]
            others = jammed[b].copy()
            others[rows[best]] = False
            reasons[b, others] = ALONE
            jammed[b] = False
            jammed[b, rows[best]] = True
        elif (codes == IMPOSSIBLE).all() and (
            residual := certificate_residual(normalized[b][rows[mine]], n_y, np.full(len(mine), 1.0 / len(mine)))
        ) <= tolerances.certificate_residual:  # the mean of the rows' own certificates, checked as a whole
            verdict[b], margin[b], method[b], status[b] = IMPOSSIBLE, 0.0, ROWS, None
            proof[b] = residual
            witness[b] = np.nan
            certificate[b] = 0.0
            certificate[b, rows[mine]] = 1.0 / len(mine)
        elif (codes == IMPOSSIBLE).all():  # cannot happen (δ is convex in λ); never certified unchecked
            verdict[b], margin[b], proof[b], method[b] = UNDETERMINED, np.nan, np.nan, ROWS
            witness[b], certificate[b] = np.nan, np.nan
            status[b] = "not decided: the mean of the rows' certificates fails its check"
        else:
            undecided = mine[np.flatnonzero(codes == UNDETERMINED)[0]]
            verdict[b], margin[b], proof[b], method[b] = UNDETERMINED, np.nan, np.nan, singles.method[undecided]
            witness[b], certificate[b] = np.nan, np.nan
            status[b] = singles.solver_status[undecided] or "not decided: a single joint's system"
    decision = BatchDecision(verdict, margin, witness, certificate, proof, method, status)
    return decision, jammed, reasons
