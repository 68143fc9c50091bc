"""Exact presolve of the margin LP (docs/theory.md §5, "Presolve").

The margin LP is ``t* = max { min_j (N c)_j : −1 ≤ c_y ≤ 1, 0 ≤ c_z ≤ 1 }``
and its dual ``min { δ(λ) : λ ≥ 0, Σλ = 1 }`` with
``δ(λ) = ‖N_yᵀλ‖₁ + Σ max(N_zᵀλ, 0)``. Two rules shrink it without changing
``t*`` (so no verdict can flip), and every point of the reduced problem maps
back to one of the full problem with the same value:

1. **One-signed columns are fixed.** If every entry of a column has the sign
   that its best bound favours in every row at once — a free column with all
   entries ≥ 0 (fixed at +1) or ≤ 0 (at −1), a z-column with all entries ≥ 0
   (at 1) or ≤ 0 (at 0), a zero column (at 0) — then setting it there never
   lowers any row: ``N_jc x ≤ N_jc f_c`` for every admissible ``x``. So some
   optimal ``c`` has ``c_c = f_c``, and the column becomes the row offset
   ``d = Σ_c N_c f_c ≥ 0``. On the dual side the column's term of ``δ(λ)`` is
   ``λᵀ N_c f_c`` for every ``λ ≥ 0``, so ``δ(λ) = δ'(λ) + λᵀd``: the reduced
   LP ``max t s.t. t ≤ N' c' + d`` has the same dual, and its duals are
   certificates of the full matrix.
2. **Constant rows leave the LP.** A row with no entry in a kept column has
   the value ``d_j`` whatever ``c``; with ``D`` the least such value,
   ``t* = min(D, t*_LP)`` since the remaining rows do not involve it.
   ``d_j`` equals the row's own best value (:func:`jampin.decision.certificate.row_margins`),
   so the row test has decided every system where ``D`` is 0; a certificate of
   the LP rows, padded with zeros, is one of the full matrix.

Both rules are a single pass: a constant row is zero on every kept column, so
removing it changes no column's signs. Dominated rows (``N_i,y = N_j,y``,
``N_i,z ≥ N_j,z``) would be a third exact rule, but finding them costs
``O(m²k)`` per system and they do not occur in jampin's matrices, so it is not run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Presolved:
    """The margin LP of ``N`` (m, k) reduced by the two rules.

    Attributes:
        matrix: ``N`` on the kept rows and columns, (m', k'), free columns first.
        n_y: free columns among the kept.
        offset: ``d`` on the kept rows, (m',), the fixed columns' contribution (≥ 0).
        rows, columns: indices of the kept rows and columns in ``N``.
        fixed: the fixed columns' values, 0 at the kept columns, (k,).
        constant: ``D``, the least value of the rows that left the LP (inf if none).
    """

    matrix: np.ndarray
    n_y: int
    offset: np.ndarray
    rows: np.ndarray
    columns: np.ndarray
    fixed: np.ndarray
    constant: float

    def witness(self, reduced: np.ndarray) -> np.ndarray:
        """The full ``c`` (k,) of a reduced ``c'`` (k',): the fixed values elsewhere."""
        full = self.fixed.copy()
        full[self.columns] = reduced
        return full

    def certificate(self, reduced: np.ndarray, height: int) -> np.ndarray:
        """The full ``λ`` (height,) of a reduced ``λ'`` (m',): 0 on the rows that left."""
        full = np.zeros(height)
        full[self.rows] = reduced
        return full


def fixed_values(normalized: np.ndarray, n_y: int) -> tuple[np.ndarray, np.ndarray] | None:
    """Rule 1's values ``f`` (k,) (0 at the kept columns) and the kept columns (bool, k), or None.

    None when no column is one-signed, or an entry is not finite.
    """
    if normalized.size == 0:
        return None
    low, high = normalized.min(axis=0), normalized.max(axis=0)
    free = (low < 0.0) & (high > 0.0)  # a column with both signs stays
    if free.all() or not (np.isfinite(low).all() and np.isfinite(high).all()):
        return None
    fixed = np.zeros(normalized.shape[1])
    fixed[:n_y] = np.where(low[:n_y] >= 0.0, 1.0, -1.0)
    fixed[n_y:] = high[n_y:] > 0.0  # a z-column ≥ 0 at 1, ≤ 0 at 0
    fixed[free | ((low == 0.0) & (high == 0.0))] = 0.0
    return fixed, free


def residual_floor(normalized: np.ndarray, n_y: int) -> float:
    """``min_j d_j``: no certificate λ has a residual below it (0 when no column is one-signed).

    Rule 1 makes ``δ(λ) = δ'(λ) + λᵀd ≥ λᵀd ≥ min_j d_j`` on the simplex. The
    numpy reference of :func:`jampin.decision.kernel.residual_floor`.
    """
    found = fixed_values(normalized, n_y)
    return 0.0 if found is None else float((normalized @ found[0]).min())


def presolve(normalized: np.ndarray, n_y: int) -> Presolved | None:
    """The reduced margin LP of ``normalized`` (m, k), or None when neither rule applies."""
    found = fixed_values(normalized, n_y)
    if found is None:
        return None
    fixed, free = found
    columns = np.flatnonzero(free)
    kept = normalized[:, columns]
    offset = normalized @ fixed
    varying = (kept != 0.0).any(axis=1)
    rows = np.flatnonzero(varying)
    constant = float(offset[~varying].min()) if len(rows) < len(normalized) else np.inf
    return Presolved(kept[rows], int(free[:n_y].sum()), offset[rows], rows, columns, fixed, constant)
