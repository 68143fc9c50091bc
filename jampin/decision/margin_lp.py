"""The margin LP of the decision, presolved, on Clarabel, its proof re-checked by numpy.

``t* = max { min_j (N c)_j : −1 ≤ c_y ≤ 1, 0 ≤ c_z ≤ 1 }`` for the
row-normalized ``N`` (docs/theory.md §5), after the exact presolve of
:mod:`jampin.decision.presolve`. A witness is the clipped primal point, re-checked on
the full matrix; a certificate is the row duals, polished when they miss the
bound (:mod:`jampin.decision.motzkin`) and re-checked on the full matrix.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from jampin import solvers
from jampin.decision.motzkin import (
    _certificate_from_duals,
    certificate_residual,
    nonnegative_certificate,
    refine_certificate,
    support_certificate,
)
from jampin.decision.presolve import Presolved, presolve
from jampin.solvers import LinearProgram, SolverCache
from jampin.tolerances import Tolerances
from jampin.verdict import Verdict


@dataclass(frozen=True)
class Decision:
    """A verdict on the jamming inequalities and its proof.

    Attributes:
        verdict: ``possible``, ``impossible`` or ``undetermined``.
        margin: the jam margin t* (0 when impossible, NaN when undetermined).
        witness: ``c = [c_y; c_z]`` with ``c_z ≥ 0`` and ``X E_J M c > 0`` (possible only).
        certificate: ``λ`` over the rows of the *normalized* matrix (impossible only).
        proof_value: the verified witness margin, or the certificate residual δ.
        method: ``"rows"`` (exact row test, no LP), ``"vertices"`` (a certificate at a
            vertex of the Motzkin system, found by enumeration, no LP) or ``"lp"`` (Clarabel).
        solver_status: Clarabel's status when the LP ran, else None.
        solve_seconds: time spent in the solver [s].
    """

    verdict: Verdict
    margin: float
    witness: np.ndarray | None
    certificate: np.ndarray | None
    proof_value: float
    method: str
    solver_status: str | None = None
    solve_seconds: float = 0.0


def witness_margin(normalized: np.ndarray, n_y: int, witness: np.ndarray) -> float:
    """``min_j (N c)_j`` for a witness in the box with ``c_z ≥ 0``, else ``-inf``."""
    if np.any(witness[n_y:] < 0.0) or np.any(np.abs(witness) > 1.0):
        return -np.inf
    return float(np.min(normalized @ witness))


def _checked_witness(
    normalized: np.ndarray,
    n_y: int,
    witness: np.ndarray,
    tolerances: Tolerances,
    method: str,
    status: str | None,
    seconds: float,
    claimed: float,
) -> Decision:
    value = witness_margin(normalized, n_y, witness)
    if value >= tolerances.witness_margin:
        return Decision(Verdict.POSSIBLE, value, witness, None, value, method, status, seconds)
    return Decision(Verdict.UNDETERMINED, np.nan, None, None, claimed, method, status, seconds)


@functools.lru_cache(maxsize=256)
def _margin_constants(m: int, k: int, n_y: int) -> tuple[np.ndarray, ...]:
    """Cost, right-hand side and bounds of the margin LP (read-only, shared by identity)."""
    cost = np.zeros(k + 1)
    cost[k] = -1.0
    lower = np.concatenate([-np.ones(n_y), np.zeros(k - n_y), [-np.inf]])
    upper = np.concatenate([np.ones(k), [np.inf]])
    empty = np.zeros((0, k + 1))
    arrays = (cost, np.zeros(m), empty, np.zeros(0), lower, upper)
    for array in arrays:
        array.flags.writeable = False
    return arrays


def margin_problem(normalized: np.ndarray, n_y: int, offset: np.ndarray | None = None) -> LinearProgram:
    """The margin LP: variables ``[c, t]``, minimize ``−t``.

    ``t − N c ≤ d`` (the rows, whose duals are the certificate; ``d`` is
    ``offset``, 0 when None), ``−1 ≤ c_y ≤ 1``, ``0 ≤ c_z ≤ 1``, ``t`` free.
    ``normalized`` is N, shape (m, k).
    """
    m, k = normalized.shape
    cost, b_ub, a_eq, b_eq, lower, upper = _margin_constants(m, k, n_y)
    a_ub = np.empty((m, k + 1))
    np.negative(normalized, out=a_ub[:, :k])
    a_ub[:, k] = 1.0
    return LinearProgram(cost, a_ub, b_ub if offset is None else offset, a_eq, b_eq, lower, upper)


class MarginPrograms(SolverCache):
    """The analyzer's Clarabel setups of the margin LP, one per structure (a :class:`SolverCache`)."""


def decide_by_lp(
    normalized: np.ndarray, n_y: int, tolerances: Tolerances, programs: SolverCache | None = None
) -> Decision:
    """Decide the jamming inequalities by the margin LP (presolved, Clarabel), with proof.

    The LP's witness or certificate is re-checked on ``normalized`` by numpy; one
    that fails the check leaves the system ``undetermined``.

    Args:
        normalized: row-normalized ``X E_J M``, shape (m, n_y + n_z).
        n_y: number of free (``c_y``) columns, which come first.
        tolerances: the acceptance thresholds of witnesses and certificates.
        programs: set-up solvers to reuse (a fresh solver when None).
    """
    m, k = normalized.shape
    reduced = presolve(normalized, n_y)
    if reduced is None:
        matrix, free, offset = normalized, n_y, None
    else:
        matrix, free, offset = reduced.matrix, reduced.n_y, reduced.offset
    if reduced is not None and (matrix.size == 0 or reduced.constant <= tolerances.certificate_residual):
        return _without_lp(normalized, n_y, reduced, tolerances)
    solution = solvers.solve(margin_problem(matrix, free, offset), programs)
    seconds = solution.setup_seconds + solution.solve_seconds
    status = solution.raw_status
    x = solution.x
    width = matrix.shape[1]
    if x.shape != (width + 1,) or not np.isfinite(x).all():
        return Decision(Verdict.UNDETERMINED, np.nan, None, None, np.inf, "lp", status, seconds)
    witness = np.clip(x[:width], -1.0, 1.0)
    witness[free:] = np.maximum(witness[free:], 0.0)
    if reduced is not None:
        witness = reduced.witness(witness)
    if witness_margin(normalized, n_y, witness) >= tolerances.witness_margin:
        return _checked_witness(normalized, n_y, witness, tolerances, "lp", status, seconds, x[width])
    certificate = _certificate_from_duals(matrix, free, solution.ub_duals)
    if reduced is not None:
        certificate = reduced.certificate(certificate, m)
    residual = certificate_residual(normalized, n_y, certificate)
    polishers = (support_certificate, refine_certificate, lambda n, y, _: nonnegative_certificate(n, y))
    for polish in polishers:  # cheapest first: NNLS on the dual's support, then on its active set, then all
        if residual <= tolerances.certificate_residual:
            break
        polished = polish(normalized, n_y, certificate)
        value = certificate_residual(normalized, n_y, polished)
        if value < residual:  # keep the best-verified candidate, never a worse one
            certificate, residual = polished, value
    if residual <= tolerances.certificate_residual:
        return Decision(Verdict.IMPOSSIBLE, 0.0, None, certificate, residual, "lp", status, seconds)
    return Decision(Verdict.UNDETERMINED, np.nan, None, None, residual, "lp", status, seconds)


def _without_lp(normalized: np.ndarray, n_y: int, reduced: Presolved, tolerances: Tolerances) -> Decision:
    """No solver needed: every row is constant (t* = D at the fixed values), or a constant row is 0.

    A constant row's value ``d_j`` is its own best value, so ``d_j ≤
    certificate_residual`` makes ``e_j`` a certificate (the row test).
    """
    value = witness_margin(normalized, n_y, reduced.fixed) if len(reduced.rows) == 0 else -np.inf
    if value >= tolerances.witness_margin:
        return Decision(Verdict.POSSIBLE, value, reduced.fixed, None, value, "lp", None, 0.0)
    offset = normalized @ reduced.fixed
    offset[reduced.rows] = np.inf
    weights = np.zeros(len(normalized))
    weights[int(np.argmin(offset))] = 1.0  # the least constant row, e_j
    residual = certificate_residual(normalized, n_y, weights)
    if residual <= tolerances.certificate_residual:
        return Decision(Verdict.IMPOSSIBLE, 0.0, None, weights, residual, "lp", None, 0.0)
    return Decision(Verdict.UNDETERMINED, np.nan, None, None, residual, "lp", None, 0.0)
