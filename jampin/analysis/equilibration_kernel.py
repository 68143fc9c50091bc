"""Compiled twins (numba) of :mod:`jampin.analysis.equilibration` for one configuration, and
the small vector helpers of :mod:`jampin.analysis.pipeline_kernel`.

:func:`equilibrated_solve` is the kernel form of
:func:`jampin.analysis.equilibration.equilibrated_solve`: the same equilibration, an LU
solve, and κ₁ of the equilibrated matrix, or −1 where the reference must decide.
"""

from __future__ import annotations

import numpy as np

from jampin.compiled import kernel
from jampin.tolerances import HUGE_NORM, TINY_NORM


@kernel(error_model="numpy")  # x / 0 is inf or NaN, as in numpy
def cross(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@kernel(error_model="numpy")  # x / 0 is inf or NaN, as in numpy
def equilibrated_solve(matrix: np.ndarray, rhs: np.ndarray, scale: np.ndarray, scale_columns: bool,
                        threshold: float, solved: np.ndarray, other: np.ndarray,
                        lu: np.ndarray, work: np.ndarray) -> float:
    """Solve ``M X = rhs`` (n × n, n × r) by LU with partial pivoting; the 1-norm condition κ₁.

    As :func:`jampin.analysis.equilibration.equilibrated_solve`: ``scale`` is the coordinate
    scale (the columns of ``A_I`` when ``scale_columns``, the rows of ``Φ_I``
    otherwise), ``other`` receives the other side's equilibration. Returns κ₁ of
    the equilibrated matrix, or −1 where this kernel cannot decide (a zero or
    non-finite scale, a zero pivot, κ₁ not clearly below ``threshold``): the
    reference decides those. ``lu`` (n, n) and ``work`` (n, r + n): work space.
    """
    n = matrix.shape[0]
    width = rhs.shape[1]
    for p in range(n):  # the other side's 2-norms, each entry divided by its coordinate's scale
        total = 0.0
        for c in range(n):
            ratio = (matrix[p, c] if scale_columns else matrix[c, p]) / scale[c]
            total += ratio * ratio
        other[p] = np.sqrt(total)
    rows = other if scale_columns else scale
    cols = scale if scale_columns else other
    left = 0.0  # ‖Â‖₁
    for j in range(n):
        total = 0.0
        for i in range(n):
            total += abs(matrix[i, j] / rows[i] / cols[j])
        if not np.isfinite(total):
            return -1.0
        left = max(left, total)
    for i in range(n):  # element loops, not slice copies: see jampin.compiled
        for j in range(n):
            lu[i, j] = matrix[i, j]
        for j in range(width):
            work[i, j] = rhs[i, j]
    work[:, width:] = 0.0
    for i in range(n):
        work[i, width + i] = 1.0
    for c in range(n):
        pivot = c
        for i in range(c + 1, n):
            if abs(lu[i, c]) > abs(lu[pivot, c]):
                pivot = i
        if lu[pivot, c] == 0.0:
            return -1.0
        if pivot != c:
            for j in range(n):
                lu[c, j], lu[pivot, j] = lu[pivot, j], lu[c, j]
            for j in range(width + n):
                work[c, j], work[pivot, j] = work[pivot, j], work[c, j]
        for i in range(c + 1, n):
            factor = lu[i, c] / lu[c, c]
            for j in range(c + 1, n):
                lu[i, j] -= factor * lu[c, j]
            for j in range(width + n):
                work[i, j] -= factor * work[c, j]
    for c in range(n - 1, -1, -1):
        for j in range(width + n):
            total = work[c, j]
            for i in range(c + 1, n):
                total -= lu[c, i] * work[i, j]
            work[c, j] = total / lu[c, c]
    right = 0.0  # ‖Â⁻¹‖₁ with Â⁻¹ = C M⁻¹ R
    for j in range(n):
        total = 0.0
        for i in range(n):
            total += abs(work[i, width + j]) * cols[i] * rows[j]
        right = max(right, total)
    condition = left * right
    if not condition <= threshold / (2.0 * n):
        return -1.0
    for i in range(n):
        for j in range(width):
            if not np.isfinite(work[i, j]):
                return -1.0
            solved[i, j] = work[i, j]
    return condition


@kernel(error_model="numpy")  # x / 0 is inf or NaN, as in numpy
def norm(values: np.ndarray) -> float:
    total = 0.0
    for v in values:
        total += v * v
    return np.sqrt(total)


@kernel(error_model="numpy")  # x / 0 is inf or NaN, as in numpy
def regular_norm(value: float) -> bool:
    """A norm the direct formula gives as the reference does (no overflow or underflow)."""
    return value == 0.0 or (value > TINY_NORM and value < HUGE_NORM)
