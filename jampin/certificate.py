"""Deciding Theorem 1 with a proof that numpy alone can re-check (docs/theory.md §5).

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
    if not np.all(np.isfinite(weights)) or np.any(weights < 0.0) or abs(weights.sum() - 1.0) > 1e-12:
        return np.inf
    combination = normalized.T @ weights
    return float(np.abs(combination[:n_y]).sum() + np.maximum(combination[n_y:], 0.0).sum())


def row_margins(normalized: np.ndarray, n_y: int) -> np.ndarray:
    """Each row's own best value over the box (any leading stack axes): ``‖N_y,j‖₁ + Σ max(N_z,j, 0)``.

    A row with value 0 is a certificate by itself (λ = e_j); with one row the
    value is exactly the margin t*.
    """
    return np.abs(normalized[..., :n_y]).sum(axis=-1) + np.maximum(normalized[..., n_y:], 0.0).sum(
        axis=-1
    )


VERDICT_CODES = tuple(Verdict)  # verdict code i is VERDICT_CODES[i]
METHODS = ("rows", "lp", "stability")


@dataclass(frozen=True)
class BatchDecision:
    """Decisions of a stack of B jamming systems, as arrays.

    Attributes:
        verdict: index into ``tuple(Verdict)`` (impossible, possible, undetermined), (B,).
        margin: the jam margin t* (0 when impossible, NaN when undetermined), (B,).
        witness: ``c = [c_y; c_z]`` where possible, else NaN, (B, n_c).
        certificate: ``λ`` over the rows of the normalized matrix where impossible
            (0 on rows outside the system), else NaN, (B, r).
        proof_value: verified witness margin or certificate residual δ, (B,).
        method: index into ``METHODS``, (B,).
        solver_status: Clarabel's status where the LP ran, else None, length B.
    """

    verdict: np.ndarray
    margin: np.ndarray
    witness: np.ndarray
    certificate: np.ndarray
    proof_value: np.ndarray
    method: np.ndarray
    solver_status: list


def decide(normalized: np.ndarray, n_y: int, tolerances: Tolerances) -> Decision:
    """Decide the jamming inequalities for the row-normalized matrix, with proof.

    The one-system view of :func:`decide_batch`.
    """
    batch = decide_batch(normalized[None], np.ones((1, len(normalized)), dtype=bool), n_y, tolerances)
    verdict = VERDICT_CODES[int(batch.verdict[0])]
    return Decision(
        verdict,
        float(batch.margin[0]),
        batch.witness[0] if verdict is Verdict.POSSIBLE else None,
        batch.certificate[0] if verdict is Verdict.IMPOSSIBLE else None,
        float(batch.proof_value[0]),
        METHODS[int(batch.method[0])],
        batch.solver_status[0],
    )


def decide_batch(
    normalized: np.ndarray,
    rows: np.ndarray,
    n_y: int,
    tolerances: Tolerances,
    programs: MarginPrograms | None = None,
    noise: np.ndarray | None = None,
) -> BatchDecision:
    """Decide B jamming systems at once, each with its proof.

    The exact row test runs on the whole stack: a row whose own best value
    ``‖N_y,j‖₁ + Σ max(N_z,j, 0)`` (:func:`row_margins`) is within
    ``certificate_residual`` of 0 is a certificate; a system with a single row
    gets the witness ``[sign N_y; N_z > 0]``. Only the others go to the margin
    LP (Clarabel, one system at a time, reusing ``programs``' solvers).

    Args:
        normalized: row-normalized ``X E_J M`` of every system, shape (B, r, n_c).
        rows: which rows belong to each system (its jammed coordinates), (B, r) bool.
        n_y: number of free columns, which come first.
        tolerances: the acceptance thresholds of witnesses and certificates.
        programs: reusable margin-LP solvers (a fresh set when None).
        noise: rows whose values are at rounding level (sign unknown), (B, r) bool.
            They are left out of the system: a certificate on the other rows is
            still a certificate, but a witness for the other rows says nothing
            about them, so such a system is ``undetermined`` instead of ``possible``.

    A system with a NaN or infinite entry in its rows is ``undetermined``.
    """
    finite = np.isfinite(normalized).all(axis=2) | ~rows
    if not finite.all():  # non-finite entries are never decided: the system is undetermined
        broken = ~finite.all(axis=1)
        decision = decide_batch(np.where(finite[..., None], normalized, 0.0), rows & finite, n_y, tolerances,
                                programs, noise)
        decision.verdict[broken], decision.margin[broken] = VERDICT_CODES.index(Verdict.UNDETERMINED), np.nan
        decision.witness[broken], decision.certificate[broken] = np.nan, np.nan
        for i in np.flatnonzero(broken):
            decision.solver_status[i] = "not decided: X E_J M has NaN or infinite entries"
        return decision
    if noise is not None and noise.any():
        decision = decide_batch(normalized, rows & ~noise, n_y, tolerances, programs)
        unsure = noise.any(axis=1) & (decision.verdict != 0)
        for i in np.flatnonzero(unsure):
            decision.verdict[i] = VERDICT_CODES.index(Verdict.UNDETERMINED)
            decision.margin[i] = np.nan
            decision.witness[i] = np.nan
            decision.solver_status[i] = "not decided: rows of X E_J M at rounding level"
        return decision
    count, width = normalized.shape[0], normalized.shape[2]
    index = np.arange(count)
    margins = row_margins(normalized, n_y)
    all_rows = rows.all()
    if not all_rows:
        margins = np.where(rows, margins, np.inf)
    best = margins.argmin(axis=1)
    best_margin = margins.min(axis=1)  # margins[index, best]
    impossible = best_margin <= tolerances.certificate_residual
    floats = np.full((count, 2 + width + rows.shape[1]), np.nan)
    margin, witness, certificate = floats[:, 0], floats[:, 2 : 2 + width], floats[:, 2 + width :]
    proof = best_margin
    method = np.zeros(count, dtype=int)
    if impossible.all():  # every system has a certificate row: no LP, no single-row witness
        verdict = np.zeros(count, dtype=int)
        margin[:] = 0.0
        certificate[:] = 0.0
        certificate[index, best] = 1.0
        return BatchDecision(verdict, margin, witness, certificate, proof, method, [None] * count)
    single = ~impossible & ((rows.shape[1] == 1) if all_rows else (rows.sum(axis=1) == 1))
    verdict = np.where(impossible, 0, 2)
    if impossible.any():
        margin[impossible] = 0.0
        certificate[impossible] = 0.0
        certificate[index[impossible], best[impossible]] = 1.0
    if single.any():
        row = normalized[index, best]
        trial = np.concatenate([np.sign(row[:, :n_y]), (row[:, n_y:] > 0.0).astype(float)], axis=1)
        value = (row[:, None, :] @ trial[:, :, None])[:, 0, 0]
        possible = single & (value >= tolerances.witness_margin)
        verdict[possible], margin[possible], proof[possible] = 1, value[possible], value[possible]
        witness[possible] = trial[possible]
    status: list = [None] * count
    needs_lp = ~impossible & ~single & rows.any(axis=1)
    if needs_lp.any():
        for i in np.flatnonzero(needs_lp):
            decision = _decide_by_lp(normalized[i][rows[i]], n_y, tolerances, programs)
            verdict[i] = VERDICT_CODES.index(decision.verdict)
            margin[i], proof[i], method[i] = decision.margin, decision.proof_value, 1
            status[i] = decision.solver_status
            if decision.witness is not None:
                witness[i] = decision.witness
            if decision.certificate is not None:
                certificate[i] = 0.0
                certificate[i, rows[i]] = decision.certificate
    return BatchDecision(verdict, margin, witness, certificate, proof, method, status)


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
    data, indices, indptr = _margin_csc(m, k)
    _fill_margin_values(data, normalized)
    b = np.concatenate([np.zeros(m), np.ones(k), np.ones(n_y), np.zeros(k - n_y)])
    q = np.zeros(k + 1)
    q[k] = -1.0
    A = sparse.csc_matrix((data, indices, indptr), shape=(m + 2 * k, k + 1))
    P = sparse.csc_matrix((k + 1, k + 1))
    return P, q, A, b, [clarabel.NonnegativeConeT(m + 2 * k)]


class MarginPrograms:
    """Clarabel solvers of the margin LP, set up once per shape and then updated.

    The LP of :func:`margin_program` has a sparsity pattern fixed by
    ``(rows, columns, n_y)`` when the ``−N`` block is stored dense (explicit
    zeros kept: the CSC arrays are built here, not by scipy, which would drop
    them). So each shape is set up once and later problems only overwrite the
    values of ``A`` (``solver.update(A=...)``; presolve is off so updates are
    allowed; with no infinite bounds it would remove nothing).
    """

    def __init__(self) -> None:
        self._solvers: dict[tuple[int, int, int], tuple[object, np.ndarray]] = {}
        self.setups = 0
        self.updates = 0

    def solve(self, normalized: np.ndarray, n_y: int):
        """Solve the margin LP of ``normalized`` (m, k); returns Clarabel's solution."""
        m, k = normalized.shape
        key = (m, k, n_y)
        entry = self._solvers.get(key)
        if entry is None:
            settings = clarabel.DefaultSettings()
            settings.verbose = False
            settings.presolve_enable = False
            P, q, A, b, cones = margin_program(normalized, n_y)
            data = A.data  # the solver keeps this pattern; later problems overwrite its values
            solver = clarabel.DefaultSolver(P, q, A, b, cones, settings)
            self._solvers[key] = (solver, data)
            self.setups += 1
            return solver.solve()
        solver, data = entry
        _fill_margin_values(data, normalized)
        solver.update(A=data)
        self.updates += 1
        return solver.solve()


def _margin_csc(m: int, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CSC arrays of the margin LP's A with every entry of the ``−N`` block stored."""
    indices = np.concatenate(
        [np.concatenate([np.arange(m), [m + j, m + k + j]]) for j in range(k)] + [np.arange(m)]
    ).astype(np.int64)
    indptr = np.concatenate([np.arange(k + 1) * (m + 2), [k * (m + 2) + m]]).astype(np.int64)
    data = np.ones(len(indices))
    data[: k * (m + 2)].reshape(k, m + 2)[:, m + 1] = -1.0
    return data, indices, indptr


def _fill_margin_values(data: np.ndarray, normalized: np.ndarray) -> None:
    m, k = normalized.shape
    data[: k * (m + 2)].reshape(k, m + 2)[:, :m] = -normalized.T


def _decide_by_lp(
    normalized: np.ndarray, n_y: int, tolerances: Tolerances, programs: MarginPrograms | None = None
) -> Decision:
    m, k = normalized.shape
    start = time.perf_counter()
    if programs is None:
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        solution = clarabel.DefaultSolver(*margin_program(normalized, n_y), settings).solve()
    else:
        solution = programs.solve(normalized, n_y)
    seconds = time.perf_counter() - start
    status = str(solution.status)
    x, z = np.asarray(solution.x), np.asarray(solution.z)
    if x.shape != (k + 1,) or not np.isfinite(x).all():
        return Decision(Verdict.UNDETERMINED, np.nan, None, None, np.inf, "lp", status, seconds)
    witness = np.clip(x[:k], -1.0, 1.0)
    witness[n_y:] = np.maximum(witness[n_y:], 0.0)
    if witness_margin(normalized, n_y, witness) >= tolerances.witness_margin:
        return _checked_witness(normalized, n_y, witness, tolerances, "lp", status, seconds, x[k])
    certificate = _certificate_from_duals(normalized, n_y, z[:m])
    residual = certificate_residual(normalized, n_y, certificate)
    if not residual <= tolerances.certificate_residual:
        for polished in (refine_certificate(normalized, n_y, certificate), nonnegative_certificate(normalized, n_y)):
            value = certificate_residual(normalized, n_y, polished)
            if value < residual:  # keep the best-verified candidate, never a worse one
                certificate, residual = polished, value
    if residual <= tolerances.certificate_residual:
        return Decision(Verdict.IMPOSSIBLE, 0.0, None, certificate, residual, "lp", status, seconds)
    return Decision(Verdict.UNDETERMINED, np.nan, None, None, residual, "lp", status, seconds)


def _certificate_from_duals(normalized: np.ndarray, n_y: int, duals: np.ndarray) -> np.ndarray:
    weights = np.maximum(np.nan_to_num(duals, nan=0.0), 0.0)
    total = weights.sum()
    return weights / total if total > 0 else np.full(len(weights), np.inf)


def certificate_support(
    matrix: np.ndarray, n_y: int, weights: np.ndarray, support: float, active: float, scale: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """Where an approximate certificate ``λ`` lives: its rows and its (nearly) active columns.

    Rows with ``λ_j > support · max λ``; every free column, and the z-columns with
    ``(Mᵀλ)_k > −active · scale`` (those a refined certificate must make zero).
    Returns two boolean masks, over the rows and over the columns of ``matrix``.
    """
    rows = weights > support * weights.max()
    combination = matrix.T @ weights
    columns = np.ones(matrix.shape[1], dtype=bool)
    columns[n_y:] = combination[n_y:] > -active * scale
    return rows, columns


def refine_certificate(normalized: np.ndarray, n_y: int, approximate: np.ndarray) -> np.ndarray:
    """Polish an approximate certificate on its support.

    Keeps the rows where ``λ`` is not negligible and the z-columns that are
    (nearly) active, and solves ``N_Sᵀ λ_S = 0`` on those columns with
    ``Σ λ_S = 1`` by least squares. The caller re-checks the result.
    """
    if not np.all(np.isfinite(approximate)):
        return approximate
    support, active = certificate_support(normalized, n_y, approximate, 1e-6, 1e-6)
    system = np.vstack([normalized[support][:, active].T, np.ones(support.sum())])
    rhs = np.zeros(system.shape[0])
    rhs[-1] = 1.0
    solution, *_ = np.linalg.lstsq(system, rhs, rcond=None)
    refined = np.zeros_like(approximate)
    refined[support] = np.maximum(solution, 0.0)
    total = refined.sum()
    return refined / total if total > 0 else approximate


def nonnegative_certificate(normalized: np.ndarray, n_y: int) -> np.ndarray:
    """A Motzkin certificate by nonnegative least squares, if one exists.

    Solves ``[N_yᵀ 0; N_zᵀ I; 1ᵀ 0] [λ; s] = [0; 0; 1]`` with ``λ, s ≥ 0``
    (``s`` the slack of ``N_zᵀλ ≤ 0``) by Lawson–Hanson NNLS, an active-set
    method whose answer sits on a vertex-like support, so it is accurate to
    rounding where the interior-point duals are only accurate to the solver's
    tolerance (degenerate optima with ``t* = 0``). The caller re-checks it.
    """
    from scipy.optimize import nnls

    m, k = normalized.shape
    system = np.zeros((k + 1, m + k - n_y))
    system[:k, :m] = normalized.T
    system[n_y:k, m:] = np.eye(k - n_y)
    system[k, :m] = 1.0
    rhs = np.zeros(k + 1)
    rhs[k] = 1.0
    try:
        solution, _ = nnls(system, rhs)
    except (RuntimeError, ValueError):
        return np.full(m, np.inf)
    weights = solution[:m]
    total = weights.sum()
    return weights / total if total > 0 else np.full(m, np.inf)
