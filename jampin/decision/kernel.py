"""Compiled kernels (numba) for the decision's small linear algebra, batched over systems.

Each kernel has its numpy reference (:func:`jampin.decision.certificate.row_margins`;
:func:`jampin.decision.motzkin.vertex_certificate`); the
tests hold the two equal to 1e-12 with identical verdicts. Kernels are compiled
on first use and cached on disk (``cache=True``), so later processes load them
instead of compiling. The decision uses :func:`vertex_certificates` (imported
when a system first needs it, so analyses that rows decide never load numba).
The analysis itself is compiled in :mod:`jampin.analysis.pipeline_kernel`.
A kernel only proposes; every certificate it returns is re-checked by
:func:`jampin.decision.motzkin.certificate_residual` before it is used.
"""

from __future__ import annotations

import numpy as np

from jampin.compiled import kernel
from jampin.tolerances import CONSISTENT, RANK, SIMPLEX


@kernel()
def _motzkin_system(matrix: np.ndarray, n_y: int) -> np.ndarray:
    """``G = [N_yᵀ 0; N_zᵀ I; 1ᵀ 0]``, shape (k + 1, m + n_z), for ``G [λ; s] = e_last``."""
    m, k = matrix.shape
    system = np.zeros((k + 1, m + k - n_y))
    for j in range(m):
        for c in range(k):
            system[c, j] = matrix[j, c]
        system[k, j] = 1.0
    for c in range(n_y, k):
        system[c, m + c - n_y] = 1.0
    return system


@kernel()
def _residual(matrix: np.ndarray, n_y: int, weights: np.ndarray) -> float:
    """The certificate residual δ (inf unless weights ≥ 0 sum to 1 within 1e-12)."""
    m, k = matrix.shape
    total = 0.0
    for j in range(m):
        if not np.isfinite(weights[j]) or weights[j] < 0.0:
            return np.inf
        total += weights[j]
    if abs(total - 1.0) > SIMPLEX:
        return np.inf
    delta = 0.0
    for c in range(k):
        combination = 0.0
        for j in range(m):
            combination += matrix[j, c] * weights[j]
        delta += abs(combination) if c < n_y else max(combination, 0.0)
    return delta


@kernel()
def _basic_solution(system: np.ndarray, basis: np.ndarray, m: int) -> np.ndarray:
    """λ of the basic solution on the columns ``basis`` of G, or an empty array.

    Empty when the columns are dependent (a QR pivot below ``RANK`` of the
    largest), the system is inconsistent, or a basic variable is negative.
    """
    rows = system.shape[0]
    size = len(basis)
    block = np.empty((rows, size))
    for i in range(size):
        for row in range(rows):  # element loops, not slice copies: see jampin.compiled
            block[row, i] = system[row, basis[i]]
    # Householder QR of the block, applied to e_last on the way (Qᵀ e_last)
    r = block.copy()
    rhs = np.zeros(rows)
    rhs[rows - 1] = 1.0
    reflector = np.empty(rows)
    for i in range(size):
        norm = 0.0
        for row in range(i, rows):
            norm += r[row, i] * r[row, i]
        norm = np.sqrt(norm)
        if norm == 0.0:
            return np.empty(0)
        alpha = -norm if r[i, i] >= 0.0 else norm
        length = 0.0
        for row in range(i, rows):
            reflector[row] = r[row, i]
        reflector[i] -= alpha
        for row in range(i, rows):
            length += reflector[row] * reflector[row]
        if length > 0.0:
            for column in range(i, size):
                dot = 0.0
                for row in range(i, rows):
                    dot += reflector[row] * r[row, column]
                factor = 2.0 * dot / length
                for row in range(i, rows):
                    r[row, column] -= factor * reflector[row]
            dot = 0.0
            for row in range(i, rows):
                dot += reflector[row] * rhs[row]
            factor = 2.0 * dot / length
            for row in range(i, rows):
                rhs[row] -= factor * reflector[row]
    largest = 0.0
    for i in range(size):
        largest = max(largest, abs(r[i, i]))
    for i in range(size):
        if abs(r[i, i]) <= RANK * largest:
            return np.empty(0)
    x = np.empty(size)
    for i in range(size - 1, -1, -1):
        total = rhs[i]
        for j in range(i + 1, size):
            total -= r[i, j] * x[j]
        x[i] = total / r[i, i]
    error = 0.0
    scale = 1.0
    for row in range(rows):
        value = -1.0 if row == rows - 1 else 0.0
        for i in range(size):
            value += block[row, i] * x[i]
            scale = max(scale, abs(block[row, i] * x[i]))
        error = max(error, abs(value))
    if error > CONSISTENT * scale:
        return np.empty(0)
    weights = np.zeros(m)
    total = 0.0
    for i in range(size):
        if x[i] < -CONSISTENT * scale:
            return np.empty(0)
        if basis[i] < m:
            weights[basis[i]] = max(x[i], 0.0)
            total += weights[basis[i]]
    if total <= 0.0:
        return np.empty(0)
    return weights / total


@kernel()
def residual_floor(matrix: np.ndarray, n_y: int) -> float:
    """``min_j d_j``, with ``d`` the offset of the one-signed columns: a lower bound on every δ(λ).

    The one-signed columns of :mod:`jampin.decision.presolve` add ``λᵀ N_c f_c`` to
    ``δ(λ)`` for every ``λ ≥ 0`` and the other columns add ``≥ 0``, so
    ``δ(λ) ≥ λᵀd ≥ min_j d_j`` on the simplex (docs/theory.md §5, "Presolve").
    The compiled form of :func:`jampin.decision.presolve.residual_floor`.
    """
    m, k = matrix.shape
    offset = np.zeros(m)
    for c in range(k):
        low, high = np.inf, -np.inf
        for j in range(m):
            low = min(low, matrix[j, c])
            high = max(high, matrix[j, c])
        sign = 0.0
        if low >= 0.0:
            sign = 1.0
        elif high <= 0.0 and c < n_y:
            sign = -1.0
        if sign != 0.0:
            for j in range(m):
                offset[j] += sign * matrix[j, c]
    floor = np.inf
    for j in range(m):
        floor = min(floor, offset[j])
    return floor


@kernel()
def vertex_certificate(matrix: np.ndarray, n_y: int, tolerance: float) -> np.ndarray:
    """A Motzkin certificate at a vertex of its polytope, or NaN (m,) if none is found.

    Enumerates the column subsets of ``G`` (:func:`_motzkin_system`) by size,
    then in lexicographic order, and returns the first basic solution whose λ
    passes the residual check ``δ ≤ tolerance``. The polytope ``{λ ≥ 0, Σλ = 1,
    N_yᵀλ = 0, N_zᵀλ ≤ 0}`` is bounded, so if it is not empty it has a vertex,
    which is the basic solution of its support: the enumeration is complete in
    exact arithmetic (a miss in floating point leaves the decision to the LP).
    Nothing is enumerated when :func:`residual_floor` exceeds twice the
    tolerance: then no λ can pass the check.
    """
    m, k = matrix.shape
    if residual_floor(matrix, n_y) > 2.0 * tolerance:
        return np.full(m, np.nan)
    system = _motzkin_system(matrix, n_y)
    columns = system.shape[1]
    for size in range(1, min(k + 1, columns) + 1):
        basis = np.arange(size)
        while True:
            if basis[0] < m:  # a λ column must be basic
                weights = _basic_solution(system, basis, m)
                if len(weights) and _residual(matrix, n_y, weights) <= tolerance:
                    return weights
            position = size - 1  # next combination in lexicographic order
            while position >= 0 and basis[position] == columns - size + position:
                position -= 1
            if position < 0:
                break
            basis[position] += 1
            for i in range(position + 1, size):
                basis[i] = basis[i - 1] + 1
    return np.full(m, np.nan)


@kernel()
def small_certificate(matrix: np.ndarray, n_y: int, tolerance: float) -> tuple[int, int, float, np.ndarray]:
    """One system's row test, then :func:`vertex_certificate`: ``(kind, best, value, λ)``.

    ``kind`` 0: row ``best`` has own best value ``value ≤ 2·tolerance`` (the
    caller's numpy row test decides); 1: no row is that close, and ``λ`` is a
    vertex certificate (to be re-checked); 2: neither (the enumeration ran, or
    :func:`residual_floor` showed that no certificate can pass); 3: a non-finite entry.
    """
    m, k = matrix.shape
    best, value = 0, np.inf
    for j in range(m):
        total = 0.0
        for c in range(k):
            entry = matrix[j, c]
            if not np.isfinite(entry):
                return 3, 0, np.nan, np.empty(0)
            if c < n_y:
                total += abs(entry)
            elif entry > 0.0:
                total += entry
        if total < value:
            best, value = j, total
    if value <= 2.0 * tolerance:
        return 0, best, value, np.empty(0)
    weights = vertex_certificate(matrix, n_y, tolerance)
    if np.isfinite(weights[0]):
        return 1, best, value, weights
    return 2, best, value, weights


@kernel()
def first_vertex_certificate(stack: np.ndarray, n_y: int, tolerance: float, start: int) -> tuple[int, np.ndarray]:
    """The first system of ``stack`` (G, h, w) from ``start`` on with a vertex certificate.

    Returns ``(index, λ (h,))``, or ``(-1, NaN)`` when none of them has one.
    """
    for index in range(start, stack.shape[0]):
        weights = vertex_certificate(stack[index], n_y, tolerance)
        if np.isfinite(weights[0]):
            return index, weights
    return -1, np.full(stack.shape[1], np.nan)


@kernel()
def vertex_certificates(
    normalized: np.ndarray, rows: np.ndarray, n_y: int, tolerance: float, systems: np.ndarray
) -> np.ndarray:
    """:func:`vertex_certificate` of each system in ``systems`` (indices into the stack).

    ``normalized`` (B, r, k), ``rows`` (B, r) bool: the rows of each system.
    Returns certificates over all r rows (0 outside the system), NaN where
    none was found, shape (len(systems), r).
    """
    height = normalized.shape[1]
    out = np.full((len(systems), height), np.nan)
    for index in range(len(systems)):
        b = systems[index]
        chosen = np.flatnonzero(rows[b])
        weights = vertex_certificate(normalized[b][chosen], n_y, tolerance)
        if np.isfinite(weights[0]):
            out[index, :] = 0.0
            for i in range(len(chosen)):
                out[index, chosen[i]] = weights[i]
    return out
