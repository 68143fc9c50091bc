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

import sys

import numpy as np

from jampin.decision.decision_record import LP, METHODS, ROWS, STABILITY, VERTICES, BatchDecision
from jampin.decision.margin_lp import (
    Decision,
    MarginPrograms,
    decide_by_lp,
    margin_problem,
    witness_margin,
)
from jampin.decision.motzkin import (
    VERTEX_LIMIT,
    certificate_residual,
    certificate_support,
    nonnegative_certificate,
    refine_certificate,
    vertex_certificate,
    vertex_subsets,
)
from jampin.decision.vertex_search import decide_by_blocks, decide_by_vertices
from jampin.tolerances import Tolerances
from jampin.verdict import IMPOSSIBLE, POSSIBLE, UNDETERMINED, VERDICT_CODES, Verdict


def row_margins(normalized: np.ndarray, n_y: int) -> np.ndarray:
    """Each row's own best value over the box (any leading stack axes): ``‖N_y,j‖₁ + Σ max(N_z,j, 0)``.

    A row with value 0 is a certificate by itself (λ = e_j); with one row the
    value is exactly the margin t*.
    """
    return np.abs(normalized[..., :n_y]).sum(axis=-1) + np.maximum(normalized[..., n_y:], 0.0).sum(
        axis=-1
    )


__all__ = [
    "LP",
    "METHODS",
    "ROWS",
    "STABILITY",
    "VERTICES",
    "BatchDecision",
    "Decision",
    "MarginPrograms",
    "certificate_residual",
    "certificate_support",
    "decide",
    "decide_batch",
    "decide_small",
    "margin_problem",
    "nonnegative_certificate",
    "refine_certificate",
    "row_decision",
    "row_margins",
    "vertex_certificate",
    "witness_margin",
]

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
    enumerated = False  # whether the batch-of-one path already enumerated the vertices
    if normalized.shape[0] == 1 and (noise is None or not noise.any()):
        decision = decide_small(normalized, rows, n_y, tolerances)
        if isinstance(decision, BatchDecision):
            return decision
        enumerated = decision
    finite = np.isfinite(normalized).all(axis=2) | ~rows
    if not finite.all():  # non-finite entries are never decided: the system is undetermined
        broken = ~finite.all(axis=1)
        decision = decide_batch(np.where(finite[..., None], normalized, 0.0), rows & finite, n_y, tolerances,
                                programs, noise)
        decision.verdict[broken], decision.margin[broken] = UNDETERMINED, np.nan
        decision.witness[broken], decision.certificate[broken] = np.nan, np.nan
        for i in np.flatnonzero(broken):
            decision.solver_status[i] = "not decided: X E_J M has NaN or infinite entries"
        return decision
    if noise is not None and noise.any():
        decision = decide_batch(normalized, rows & ~noise, n_y, tolerances, programs)
        unsure = noise.any(axis=1) & (decision.verdict != IMPOSSIBLE)
        for i in np.flatnonzero(unsure):
            decision.verdict[i] = UNDETERMINED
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
    method = np.full(count, ROWS)
    if impossible.all():  # every system has a certificate row: no LP, no single-row witness
        verdict = np.full(count, IMPOSSIBLE)
        margin[:] = 0.0
        certificate[:] = 0.0
        certificate[index, best] = 1.0
        return BatchDecision(verdict, margin, witness, certificate, proof, method, [None] * count)
    single = ~impossible & ((rows.shape[1] == 1) if all_rows else (rows.sum(axis=1) == 1))
    verdict = np.where(impossible, IMPOSSIBLE, UNDETERMINED)
    if impossible.any():
        margin[impossible] = 0.0
        certificate[impossible] = 0.0
        certificate[index[impossible], best[impossible]] = 1.0
    if single.any():
        row = normalized[index, best]
        trial, value = row_witness(row, n_y)
        possible = single & (value >= tolerances.witness_margin)
        verdict[possible], margin[possible], proof[possible] = POSSIBLE, value[possible], value[possible]
        witness[possible] = trial[possible]
    status: list = [None] * count
    out = BatchDecision(verdict, margin, witness, certificate, proof, method, status)
    needs_lp = ~impossible & ~single & rows.any(axis=1)
    if needs_lp.any() and not enumerated:
        decide_by_vertices(normalized, rows, n_y, tolerances, needs_lp, out)
        needs_lp &= verdict == UNDETERMINED
    if needs_lp.any():
        decide_by_blocks(normalized, rows, n_y, tolerances, needs_lp, out)
        needs_lp &= verdict == UNDETERMINED
    if needs_lp.any():
        for i in np.flatnonzero(needs_lp):
            decision = decide_by_lp(normalized[i][rows[i]], n_y, tolerances, programs)
            verdict[i] = VERDICT_CODES.index(decision.verdict)
            margin[i], proof[i], method[i] = decision.margin, decision.proof_value, LP
            status[i] = decision.solver_status
            if decision.witness is not None:
                witness[i] = decision.witness
            if decision.certificate is not None:
                certificate[i] = 0.0
                certificate[i, rows[i]] = decision.certificate
    return BatchDecision(verdict, margin, witness, certificate, proof, method, status)


def decide_small(normalized: np.ndarray, rows: np.ndarray, n_y: int, tolerances: Tolerances) -> BatchDecision | bool:
    """The decision of one system (a stack of one, no noise rows) when a single row or a
    vertex certificate gives it, as :func:`decide_batch` would; else whether the
    vertices were already enumerated (then :func:`decide_batch` decides the rest)."""
    return _decide_one(normalized, rows, n_y, tolerances, f"{__package__}.kernel" in sys.modules)


def _decide_one(
    normalized: np.ndarray, rows: np.ndarray, n_y: int, tolerances: Tolerances, compiled: bool
) -> BatchDecision | bool:
    """:func:`decide_batch` of one small system by its row test or a vertex certificate.

    The same tests, in the same order, with the same numpy checks as the stack
    path, without its stack bookkeeping (~15 µs instead of ~40 µs). With
    ``compiled`` (numba already loaded), :func:`jampin.decision.kernel.small_certificate`
    proposes the row test's outcome and the vertex certificate in one call;
    otherwise the numpy row test runs first, so analyses that it decides never
    load numba. Numpy decides either way: :func:`row_margins` whenever a row
    comes within twice the tolerance (so the kernel's rounding cannot change
    which test applies), :func:`certificate_residual` of a vertex. Otherwise it
    leaves the system to the stack path (a single row, more than
    ``VERTEX_LIMIT`` subsets, no proof) and returns whether the vertices were
    already enumerated.
    """
    every = rows.all()
    system = normalized[0] if every else normalized[0][rows[0]]
    height, width = system.shape
    if height == 1:
        return _decide_row(normalized, rows, n_y, tolerances)
    if height < 2 or vertex_subsets(height, width, n_y) > VERTEX_LIMIT:
        return False
    kind = 0
    if not compiled:
        if not np.isfinite(system).all():
            return False
        compiled = float(row_margins(system, n_y).min()) > tolerances.certificate_residual
    if compiled:
        from jampin.decision import kernel  # noqa: I001  (numba loads its cache only when a system needs it)

        kind, best, _, weights = kernel.small_certificate(system, n_y, tolerances.certificate_residual)
    if kind == 0:
        margins = row_margins(system, n_y)
        best = int(margins.argmin())
        value = float(margins[best])
        if not value <= tolerances.certificate_residual:
            return False
        method = ROWS
        weights = np.zeros(height)
        weights[best] = 1.0
    elif kind == 1:
        value = certificate_residual(system, n_y, weights)
        if not value <= tolerances.certificate_residual:  # the numpy re-check decides
            return True
        method = VERTICES
    else:
        return kind == 2
    floats = np.full((1, 2 + width + normalized.shape[1]), np.nan)
    floats[0, :2] = 0.0, value
    if every:
        floats[0, 2 + width :] = weights
    else:
        floats[0, 2 + width :] = 0.0
        floats[0, 2 + width :][rows[0]] = weights
    return BatchDecision(
        np.array([IMPOSSIBLE]), floats[:, 0], floats[:, 2 : 2 + width], floats[:, 2 + width :], floats[:, 1],
        np.array([method]), [None],
    )


def row_witness(row: np.ndarray, n_y: int) -> tuple[np.ndarray, np.ndarray]:
    """The witness ``[sign N_y; N_z > 0]`` of single rows (B, n_c) and its value ``N c``, (B,).

    With one row that value is the margin t*; both decision paths take it from here.
    """
    trial = np.concatenate([np.sign(row[:, :n_y]), (row[:, n_y:] > 0.0).astype(float)], axis=1)
    return trial, (row[:, None, :] @ trial[:, :, None])[:, 0, 0]


def row_decision(row: np.ndarray, n_y: int, tolerances: Tolerances) -> tuple[int, float, float, np.ndarray | None] | None:
    """The decision of a system of the one row ``row`` (1, n_c): ``(verdict code, margin, proof
    value, witness)``, or None for a non-finite row (the stack path calls it undetermined).

    The row's own value (:func:`row_margins`) within ``certificate_residual`` of 0 is a
    certificate (``λ = 1``, margin 0); otherwise the witness ``[sign N_y; N_z > 0]`` decides
    ``possible`` when its value reaches ``witness_margin``, and nothing else can (with one
    row that value is the margin t*); else ``undetermined`` (margin NaN, the row's value as
    proof value). The witness is None unless ``possible``.
    """
    if not np.isfinite(row).all():
        return None
    proof = float(row_margins(row, n_y)[0])
    if proof <= tolerances.certificate_residual:
        return IMPOSSIBLE, 0.0, proof, None
    trial, value = row_witness(row, n_y)
    if value[0] >= tolerances.witness_margin:
        return POSSIBLE, float(value[0]), float(value[0]), trial[0]
    return UNDETERMINED, np.nan, proof, None


def _decide_row(normalized: np.ndarray, rows: np.ndarray, n_y: int, tolerances: Tolerances) -> BatchDecision | bool:
    """:func:`decide_batch` of one system of one row (:func:`row_decision`); False for a
    non-finite row, which goes to the stack path."""
    best = int(np.flatnonzero(rows[0])[0])
    decided = row_decision(normalized[:, best], n_y, tolerances)
    if decided is None:
        return False
    code, margin, proof, witness = decided
    width = normalized.shape[2]
    floats = np.full((1, 2 + width + rows.shape[1]), np.nan)
    floats[0, :2] = margin, proof
    if witness is not None:
        floats[0, 2 : 2 + width] = witness
    if code == IMPOSSIBLE:
        floats[0, 2 + width :] = 0.0
        floats[0, 2 + width + best] = 1.0
    return BatchDecision(
        np.array([code]), floats[:, 0], floats[:, 2 : 2 + width], floats[:, 2 + width :], floats[:, 1],
        np.array([ROWS]), [None],
    )
