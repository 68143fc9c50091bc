"""Deciding Theorem 1 with a proof that numpy alone can re-check (DESIGN.md §5).

Let ``N`` be ``X E_J M`` with rows scaled to unit norm, its first ``n_y``
columns free (``c_y``) and the rest sign-constrained (``c_z ≥ 0``).

* Jamming is **possible** iff some ``c`` with ``c_z ≥ 0`` has ``N c > 0``. The
  **margin** is ``t* = max { min_j (N c)_j : |c|∞ ≤ 1, c_z ≥ 0 }``, scale-free.
* By Motzkin's transposition theorem it is **impossible** iff some ``λ ≥ 0``,
  ``Σλ = 1`` has ``N_yᵀλ = 0`` and ``N_zᵀλ ≤ 0`` (a certificate).

In floating point a certificate is checked through its residual
``δ = ‖N_yᵀλ‖₁ + Σ max(N_zᵀλ, 0)``: for every ``c`` in the box,
``min_j (N c)_j ≤ λᵀ N c ≤ δ``, so ``δ`` bounds the margin of any witness.
A certificate is accepted when ``δ ≤ certificate_residual``, a witness when its
margin is ``≥ witness_margin``; the first is smaller than the second, so no
problem can get both.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import clarabel
import numpy as np
from scipy import sparse

from .tolerances import Tolerances
from .verdict import Verdict


@dataclass(frozen=True)
class Decision:
    """A verdict on the jamming inequalities and its proof.

    Attributes:
        verdict: ``possible``, ``impossible`` or ``undetermined``.
        margin: the jam margin t* (0 when impossible, NaN when undetermined).
        witness: ``c = [c_y; c_z]`` with ``c_z ≥ 0`` and ``X E_J M c > 0`` (possible only).
        certificate: ``λ`` over the rows of the *normalized* matrix (impossible only).
        proof_value: the verified witness margin, or the certificate residual δ.
        method: ``"rows"`` (exact row test, no LP) or ``"lp"`` (Clarabel).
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


def certificate_residual(normalized: np.ndarray, n_y: int, weights: np.ndarray) -> float:
    """The residual δ of a Motzkin certificate λ (``inf`` unless λ ≥ 0 and Σλ = 1)."""
    if np.any(weights < 0.0) or abs(weights.sum() - 1.0) > 1e-12:
        return np.inf
    combination = normalized.T @ weights
    return float(np.abs(combination[:n_y]).sum() + np.maximum(combination[n_y:], 0.0).sum())


def row_margins(normalized: np.ndarray, n_y: int) -> np.ndarray:
    """Each row's own best value over the box: ``‖N_y,j‖₁ + Σ max(N_z,j, 0)``.

    A row with value 0 is a certificate by itself (λ = e_j); with one row the
    value is exactly the margin t*.
    """
    return np.abs(normalized[:, :n_y]).sum(axis=1) + np.maximum(normalized[:, n_y:], 0.0).sum(axis=1)


def decide(normalized: np.ndarray, n_y: int, tolerances: Tolerances) -> Decision:
    """Decide the jamming inequalities for the row-normalized matrix, with proof."""
    margins = row_margins(normalized, n_y)
    best_row = int(np.argmin(margins))
    if margins[best_row] <= tolerances.certificate_residual:
        certificate = np.zeros(len(margins))
        certificate[best_row] = 1.0
        return Decision(Verdict.IMPOSSIBLE, 0.0, None, certificate, float(margins[best_row]), "rows")
    if len(margins) == 1:
        witness = np.concatenate([np.sign(normalized[0, :n_y]), normalized[0, n_y:] > 0.0]).astype(float)
        return _checked_witness(normalized, n_y, witness, tolerances, "rows", None, 0.0, margins[0])
    return _decide_by_lp(normalized, n_y, tolerances)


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


def margin_program(normalized: np.ndarray, n_y: int):
    """The margin LP in Clarabel's form: variables ``[c, t]``, minimize ``−t``.

    Constraints ``A x + s = b``, ``s ≥ 0``: ``t − N c ≤ 0`` (rows, whose duals
    are the certificate), ``c ≤ 1``, ``−c_y ≤ 1``, ``−c_z ≤ 0``.
    Returns ``(P, q, A, b, cones)``.
    """
    m, k = normalized.shape
    dense = np.zeros((m + 2 * k, k + 1))
    dense[:m, :k] = -normalized
    dense[:m, k] = 1.0
    dense[m : m + k, :k] = np.eye(k)
    dense[m + k :, :k] = -np.eye(k)
    b = np.concatenate([np.zeros(m), np.ones(k), np.ones(n_y), np.zeros(k - n_y)])
    q = np.zeros(k + 1)
    q[k] = -1.0
    P = sparse.csc_matrix((k + 1, k + 1))
    return P, q, sparse.csc_matrix(dense), b, [clarabel.NonnegativeConeT(m + 2 * k)]


def _decide_by_lp(normalized: np.ndarray, n_y: int, tolerances: Tolerances) -> Decision:
    m, k = normalized.shape
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    start = time.perf_counter()
    solution = clarabel.DefaultSolver(*margin_program(normalized, n_y), settings).solve()
    seconds = time.perf_counter() - start
    status = str(solution.status)
    x, z = np.asarray(solution.x), np.asarray(solution.z)
    if x.shape != (k + 1,) or not np.all(np.isfinite(x)):
        return Decision(Verdict.UNDETERMINED, np.nan, None, None, np.inf, "lp", status, seconds)
    witness = np.clip(x[:k], -1.0, 1.0)
    witness[n_y:] = np.maximum(witness[n_y:], 0.0)
    if witness_margin(normalized, n_y, witness) >= tolerances.witness_margin:
        return _checked_witness(normalized, n_y, witness, tolerances, "lp", status, seconds, x[k])
    certificate = _certificate_from_duals(normalized, n_y, z[:m])
    residual = certificate_residual(normalized, n_y, certificate)
    if residual > tolerances.certificate_residual:
        certificate = refine_certificate(normalized, n_y, certificate)
        residual = certificate_residual(normalized, n_y, certificate)
    if residual <= tolerances.certificate_residual:
        return Decision(Verdict.IMPOSSIBLE, 0.0, None, certificate, residual, "lp", status, seconds)
    return Decision(Verdict.UNDETERMINED, np.nan, None, None, residual, "lp", status, seconds)


def _certificate_from_duals(normalized: np.ndarray, n_y: int, duals: np.ndarray) -> np.ndarray:
    weights = np.maximum(np.nan_to_num(duals, nan=0.0), 0.0)
    total = weights.sum()
    return weights / total if total > 0 else np.full(len(weights), np.inf)


def refine_certificate(normalized: np.ndarray, n_y: int, approximate: np.ndarray) -> np.ndarray:
    """Polish an approximate certificate on its support.

    Keeps the rows where ``λ`` is not negligible and the z-columns that are
    (nearly) active, and solves ``N_Sᵀ λ_S = 0`` on those columns with
    ``Σ λ_S = 1`` by least squares. The caller re-checks the result.
    """
    if not np.all(np.isfinite(approximate)):
        return approximate
    support = approximate > 1e-6 * approximate.max()
    combination = normalized.T @ approximate
    active = np.ones(normalized.shape[1], dtype=bool)
    active[n_y:] = combination[n_y:] > -1e-6
    system = np.vstack([normalized[support][:, active].T, np.ones(support.sum())])
    rhs = np.zeros(system.shape[0])
    rhs[-1] = 1.0
    solution, *_ = np.linalg.lstsq(system, rhs, rcond=None)
    refined = np.zeros_like(approximate)
    refined[support] = np.maximum(solution, 0.0)
    total = refined.sum()
    return refined / total if total > 0 else approximate
