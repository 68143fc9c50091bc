"""Equilibrated condition numbers and solves of stacks of square matrices (``A_I``, ``Φ_I``).

The unit-free singularity test of conditions 1 and 2: a matrix is singular when
the 2-norm condition number of its row- and column-equilibrated form exceeds a
threshold.
"""

from __future__ import annotations

import numpy as np


def equilibration(
    matrices: np.ndarray, coordinate_scale: np.ndarray | None = None, coordinates: str = "columns"
) -> tuple[np.ndarray, np.ndarray]:
    """Row and column scales ``(R, C)`` that make ``R⁻¹ M C⁻¹`` unit-free, for a stack.

    Without ``coordinate_scale``: rows, then columns, to unit 2-norm. With it
    (shape (B, n), the size of each velocity coordinate's effect at the contacts,
    e.g. ``max_k ‖D_k[:, j]‖``), the coordinate side (``"columns"`` for ``A_I``,
    ``"rows"`` for ``Φ_I``) is divided by that natural scale and only the other
    side is normalized, so a coordinate whose entries are rounding noise stays
    noise instead of being scaled up to look healthy.

    Returns:
        ``R`` shape (B, n) and ``C`` shape (B, n); zeros where a row or column is zero.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return _equilibration(matrices, coordinate_scale, coordinates)


def _equilibration(
    matrices: np.ndarray, coordinate_scale: np.ndarray | None, coordinates: str
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`equilibration` without its ``np.errstate`` (the caller has one)."""
    if coordinate_scale is not None and coordinates == "columns":
        cols = coordinate_scale
        rows = np.sqrt(_finite_square_sum(matrices / cols[..., None, :], -1))
    elif coordinate_scale is not None:
        rows = coordinate_scale
        cols = np.sqrt(_finite_square_sum(matrices / rows[..., :, None], -2))
    else:
        rows = np.sqrt((matrices * matrices).sum(axis=-1))
        cols = np.sqrt(_finite_square_sum(matrices / rows[..., :, None], -2))
    return rows, cols


def _finite_square_sum(ratios: np.ndarray, axis: int) -> np.ndarray:
    """``np.nan_to_num(ratios ** 2).sum(axis)``, without ``nan_to_num`` where nothing needs it.

    The squares are nonnegative, so a NaN or infinite square makes its sum
    non-finite; where every sum is finite, ``nan_to_num`` would change nothing.
    """
    squares = ratios**2
    total = squares.sum(axis=axis)
    if np.isfinite(total).all():
        return total
    return np.nan_to_num(squares).sum(axis=axis)


def equilibrated_condition(
    matrix: np.ndarray, coordinate_scale: np.ndarray | None = None, coordinates: str = "columns"
) -> float:
    """2-norm condition number of ``R⁻¹ M C⁻¹`` (see :func:`equilibration`).

    The scaling makes the figure independent of the units of rows and columns
    (lengths, angles, forces); a zero row or column gives ``inf``.
    """
    if matrix.size == 0:
        return np.inf
    scale = None if coordinate_scale is None else coordinate_scale[None]
    rows, cols = equilibration(matrix[None], scale, coordinates)
    if not (rows.all() and cols.all()):
        return np.inf
    return float(np.linalg.cond(matrix / rows[0][:, None] / cols[0][None, :]))


def condition_screen(matrices: np.ndarray, threshold: float) -> tuple[np.ndarray, np.ndarray]:
    """Which square matrices of a stack are singular by :func:`equilibrated_condition`.

    See :func:`equilibrated_solve`, which does the same while solving.

    Args:
        matrices: shape (B, n, n).
        threshold: the singular-condition tolerance.

    Returns:
        ``(condition, singular)``, shapes (B,).
    """
    _, condition, singular = equilibrated_solve(matrices, np.zeros(matrices.shape[:2] + (0,)), threshold)
    return condition, singular


def equilibrated_solve(
    matrices: np.ndarray,
    rhs: np.ndarray,
    threshold: float,
    coordinate_scale: np.ndarray | None = None,
    coordinates: str = "columns",
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Solve ``M x = b`` for a stack and decide which ``M`` are singular, with one LU each.

    Decides ``κ₂ > threshold`` exactly as :func:`equilibrated_condition` would,
    without an SVD where a cheap bound settles it. One batched LU solve of
    ``M [x | Y] = [b | I]`` gives the solution (the same LAPACK arithmetic as
    ``np.linalg.solve(M, b)``) and ``Y = M⁻¹``. With the scales of
    :func:`equilibration`, ``Â = R⁻¹ M C⁻¹`` and ``Â⁻¹ = C Y R``, so
    ``κ₁ = ‖Â‖₁‖Â⁻¹‖₁`` costs no SVD, and ``κ₁/n ≤ κ₂ ≤ n·κ₁`` for n × n
    matrices. Where ``2n·κ₁ ≤ threshold`` the matrix is regular; elsewhere (near
    or past the threshold, or exactly singular) the SVD-based ``κ₂`` decides.

    Args:
        matrices: shape (B, n, n).
        rhs: right-hand sides, shape (B, n, r).
        threshold: the singular-condition tolerance.
        coordinate_scale, coordinates: see :func:`equilibration`.

    Returns:
        ``(x, condition, singular)``: solutions (B, n, r) (meaningless where
        singular), the equilibrated condition number (``κ₂`` where it was
        computed, else the 1-norm ``κ₁``), and the decision, shapes (B,).
    """
    count, n = matrices.shape[0], matrices.shape[-1]
    if n == 0:
        return rhs.copy(), np.full(count, np.inf), np.ones(count, dtype=bool)
    width = rhs.shape[-1]
    augmented = np.empty((count, n, width + n))
    augmented[..., :width] = rhs
    augmented[..., width:] = _identity(n)
    with np.errstate(divide="ignore", invalid="ignore"):  # as equilibration() (zero rows or columns)
        rows, cols = _equilibration(matrices, coordinate_scale, coordinates)
        scaled = matrices / rows[..., :, None] / cols[..., None, :]
    # A finite Â has no zero row or column and comes from a finite M: all usable.
    usable = None if np.isfinite(scaled).all() else (
        rows.all(axis=-1) & cols.all(axis=-1) & np.isfinite(matrices).all(axis=(-2, -1))
    )
    if usable is None or usable.all():  # the usual case: no zero row or column
        factored = matrices
    else:
        safe_rows = np.where(usable[:, None], rows, 1.0)
        safe_cols = np.where(usable[:, None], cols, 1.0)
        scaled = np.where(usable[:, None, None], matrices / safe_rows[..., :, None] / safe_cols[..., None, :], _identity(n))
        factored = np.where(usable[:, None, None], matrices, _identity(n))
    try:
        solved = np.linalg.solve(factored, augmented)
    except np.linalg.LinAlgError:
        solved = np.empty_like(augmented)
        for i in range(count):
            try:
                solved[i] = np.linalg.solve(factored[i], augmented[i])
            except np.linalg.LinAlgError:
                solved[i] = np.inf
    with np.errstate(invalid="ignore", over="ignore"):
        inverse = np.abs(solved[..., width:]) * cols[..., :, None] * rows[..., None, :]
        condition = np.abs(scaled).sum(axis=-2).max(axis=-1) * inverse.sum(axis=-2).max(axis=-1)
    unsure = ~(condition <= threshold / (2.0 * n))
    if usable is not None:
        condition[~usable] = np.inf
        unsure &= usable
    if unsure.any():
        for i in np.flatnonzero(unsure):
            scale = None if coordinate_scale is None else coordinate_scale[i]
            condition[i] = equilibrated_condition(matrices[i], scale, coordinates)
    return solved[..., :width], condition, condition > threshold


_IDENTITIES: dict[int, np.ndarray] = {}


def _identity(n: int) -> np.ndarray:
    if n not in _IDENTITIES:
        _IDENTITIES[n] = np.eye(n)
        _IDENTITIES[n].flags.writeable = False
    return _IDENTITIES[n]
