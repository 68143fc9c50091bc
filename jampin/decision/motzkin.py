"""Motzkin certificates found without trusting a solver's tolerances.

A certificate for the row-normalized ``N`` (first ``n_y`` columns free) is
``λ ≥ 0``, ``Σλ = 1`` with ``N_yᵀλ = 0`` and ``N_zᵀλ ≤ 0``; its residual δ
(:func:`certificate_residual`) bounds the margin of every witness. This module
proposes certificates exactly to rounding: at a vertex of their polytope
(:func:`vertex_certificate`, enumerated, for small systems), by NNLS
(:func:`nonnegative_certificate`), or by polishing an interior-point dual on its
support (:func:`refine_certificate`). Callers re-check every proposal.
"""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np

from jampin.tolerances import CONSISTENT, RANK, SIMPLEX

#: A weight or a column value within this (relative) of the best is part of a certificate's support.
SUPPORT = 1e-6


def certificate_residual(normalized: np.ndarray, n_y: int, weights: np.ndarray) -> float:
    """The residual δ of a Motzkin certificate λ (``inf`` unless λ ≥ 0 and Σλ = 1)."""
    # ufunc reductions called directly: the same sums as ``.sum()``/``.min()``, without their wrappers
    total = np.add.reduce(weights)  # NaN or inf in λ makes the test below fail
    if not (abs(total - 1.0) <= SIMPLEX and np.minimum.reduce(weights) >= 0.0):
        return np.inf
    combination = normalized.T @ weights
    return float(np.add.reduce(np.abs(combination[:n_y])) + np.add.reduce(np.maximum(combination[n_y:], 0.0)))


def motzkin_system(normalized: np.ndarray, n_y: int) -> np.ndarray:
    """``G = [N_yᵀ 0; N_zᵀ I; 1ᵀ 0]``, shape (k + 1, m + n_z): certificates are ``G [λ; s] = e_last``, ``λ, s ≥ 0``."""
    m, k = normalized.shape
    system = np.zeros((k + 1, m + k - n_y))
    system[:k, :m] = normalized.T
    system[n_y:k, m:] = np.eye(k - n_y)
    system[k, :m] = 1.0
    return system


VERTEX_LIMIT = 600  # systems with at most this many column subsets are enumerated before any LP


@functools.lru_cache(maxsize=1024)
def vertex_subsets(m: int, k: int, n_y: int) -> int:
    """Column subsets :func:`vertex_certificate` may try for an (m, k) system."""
    columns = m + k - n_y
    return sum(math.comb(columns, size) for size in range(1, min(k + 1, columns) + 1))


def support_blocks(normalized: np.ndarray, n_y: int) -> list[tuple[np.ndarray, np.ndarray, int]]:
    """Blocks of rows with one nonzero pattern, small enough to enumerate, by shape.

    A certificate of a block's subsystem ``N[rows, columns]`` (the other columns
    are zero on those rows), padded with zeros, is a certificate of ``N``, and a
    vertex of the block's Motzkin polytope is a vertex of ``N``'s: the points of
    ``N``'s polytope with ``λ`` zero off the block are exactly the block's.
    Kept: blocks of at least two rows (one row is the row test), fewer than
    all, whose enumeration has at most ``VERTEX_LIMIT`` subsets. Jammed joints
    of one finger that only its own contacts load form such blocks.

    Returns, per shape, ``(rows (G, h), columns (G, w), free)``: the row and
    column indices of its G blocks (sorted, blocks in the order of their first
    row) and the number of free columns of each.
    """
    m = len(normalized)
    support = normalized != 0.0
    if support.all():  # one pattern, all rows: no block
        return []
    packed = np.packbits(support, axis=1)  # the pattern as 64-bit words, to sort rows by it
    words = np.zeros((m, -(-packed.shape[1] // 8) * 8), dtype=np.uint8)
    words[:, : packed.shape[1]] = packed
    words = words.view(np.uint64)
    order = np.argsort(words[:, 0], kind="stable") if words.shape[1] == 1 else np.lexsort(words.T[::-1])
    ordered = words[order]
    change = np.ones(m, dtype=bool)  # where a new pattern starts in the sorted rows
    np.any(ordered[1:] != ordered[:-1], axis=1, out=change[1:])
    starts = np.flatnonzero(change)
    counts = np.empty(len(starts), dtype=np.int64)
    counts[:-1] = starts[1:] - starts[:-1]
    counts[-1] = m - starts[-1]
    first = order[starts]  # the stable sort puts each pattern's first row first
    groups = np.flatnonzero((counts >= 2) & (counts < m) & support[first].any(axis=1))
    if not len(groups):
        return []
    groups = groups[np.argsort(first[groups])]
    pattern = support[first[groups]]
    widths, frees = pattern.sum(axis=1), pattern[:, :n_y].sum(axis=1)
    shapes = {}
    for index, key in enumerate(zip(counts[groups].tolist(), widths.tolist(), frees.tolist())):
        shapes.setdefault(key, []).append(index)
    blocks = []
    for (height, width, free), members in shapes.items():
        if vertex_subsets(height, width, free) > VERTEX_LIMIT:
            continue
        chosen = groups[members]
        rows = order[starts[chosen][:, None] + np.arange(height)]
        columns = np.nonzero(pattern[members])[1].reshape(len(members), width)
        blocks.append((rows, columns, free))
    return blocks


def vertex_certificate(normalized: np.ndarray, n_y: int, tolerance: float) -> np.ndarray:
    """A Motzkin certificate at a vertex of its polytope, or NaN (m,) if none is found.

    In ``[λ; s] ≥ 0`` with ``[N_yᵀ 0; N_zᵀ I; 1ᵀ 0] [λ; s] = [0; 0; 1]`` the
    certificates form a bounded polytope; if it is not empty it has a vertex,
    the unique solution on its support. So trying every column subset (by size,
    then in lexicographic order) with independent columns (QR pivots above
    ``1e-10`` of the largest) and a consistent nonnegative solution finds one
    exactly, to rounding; the first whose λ has residual δ ≤ ``tolerance`` is
    returned. The numpy reference of :func:`jampin.decision.kernel.vertex_certificate`.
    """
    m, k = normalized.shape
    system = motzkin_system(normalized, n_y)
    columns = system.shape[1]
    for size in range(1, min(k + 1, columns) + 1):
        for basis in itertools.combinations(range(columns), size):
            if basis[0] >= m:
                continue
            block = system[:, basis]
            q, r = np.linalg.qr(block)
            pivots = np.abs(np.diag(r))
            if np.any(pivots <= RANK * pivots.max()):
                continue
            x = np.linalg.solve(np.triu(r), q[-1])
            terms = np.abs(block * x)
            scale = max(1.0, float(terms.max()))
            error = block @ x
            error[-1] -= 1.0
            if np.abs(error).max() > CONSISTENT * scale or np.any(x < -CONSISTENT * scale):
                continue
            weights = np.zeros(m)
            chosen = np.array(basis) < m
            weights[np.array(basis)[chosen]] = np.maximum(x[chosen], 0.0)
            if weights.sum() <= 0.0:
                continue
            weights /= weights.sum()
            if certificate_residual(normalized, n_y, weights) <= tolerance:
                return weights
    return np.full(m, np.nan)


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
    support, active = certificate_support(normalized, n_y, approximate, SUPPORT, SUPPORT)
    system = np.vstack([normalized[support][:, active].T, np.ones(support.sum())])
    rhs = np.zeros(system.shape[0])
    rhs[-1] = 1.0
    solution, *_ = np.linalg.lstsq(system, rhs, rcond=None)
    refined = np.zeros_like(approximate)
    refined[support] = np.maximum(solution, 0.0)
    total = refined.sum()
    return refined / total if total > 0 else approximate


def support_certificate(normalized: np.ndarray, n_y: int, approximate: np.ndarray, support: float = SUPPORT) -> np.ndarray:
    """A certificate on the rows where an approximate one lives, by NNLS on that subsystem.

    Rows ``S`` with ``λ_j > support · max λ`` and the columns ``C`` where ``N_S``
    has a nonzero entry: every other column adds 0 to ``N_Sᵀλ_S``, so a
    certificate of ``N[S, C]`` (:func:`nonnegative_certificate`), padded with
    zeros, is one of ``N``. An interior-point dual lies near the relative
    interior of the optimal face, whose support holds every certificate's, so
    the subsystem is usually small (10 rows and columns of the 30-contact hand's
    64 × 58) and its NNLS answer accurate to rounding. The caller re-checks it.
    """
    m = len(approximate)
    if not (np.isfinite(approximate).all() and approximate.max() > 0.0):
        return np.full(m, np.inf)
    rows = approximate > support * approximate.max()
    block = normalized[rows]
    columns = (block != 0.0).any(axis=0)
    found = nonnegative_certificate(block[:, columns], int(columns[:n_y].sum()))
    weights = np.zeros(m)
    weights[rows] = found
    return weights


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
    system = motzkin_system(normalized, n_y)
    rhs = np.zeros(k + 1)
    rhs[k] = 1.0
    try:
        solution, _ = nnls(system, rhs)
    except (RuntimeError, ValueError):
        return np.full(m, np.inf)
    weights = solution[:m]
    total = weights.sum()
    return weights / total if total > 0 else np.full(m, np.inf)
