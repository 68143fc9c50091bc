"""The jamming matrix (the paper's eqs. 3–9, DESIGN.md §4).

If a sliding contact converted to rolling, its force could move off the
friction-cone edge that opposes sliding: towards the opposite edge
``z: Dᵀ(n + μ s)`` (intensity ``c_z ≥ 0``) and, in 3D, sideways
``y: Dᵀ s⊥`` with ``s⊥ = n × s`` (``c_y`` free). The efforts of the
position-controlled joints would then change by

    Δτ_II = M [c_y; c_z],   M = −(Φʸᶻ_II − Φ_II Φ_I⁻¹ Φʸᶻ_I)      (eq. 9)

and jamming is possible iff ``X E_J M [c_y; c_z] > 0`` has a solution with
``c_z ≥ 0`` (Theorem 1).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .contact import Mode
from .kinematics import ContactKinematics
from .stability import ContactLayout, stacked_wrenches


@dataclass(frozen=True)
class JammingMatrix:
    """``X E_J M`` with its labels; ``numpy.asarray`` gives the numbers.

    Attributes:
        values: the matrix, shape (number of jammed coordinates, n_y + n_z).
        rows: label of each jammed coordinate.
        columns: ``"<contact>:y"`` for each sliding contact (3D only), then
            ``"<contact>:z"`` for each sliding contact.
        n_y: number of free (``c_y``) columns, which come first.
        row_scale: per-row normalization ``max(‖row‖, 1e-12 · cancellation scale)``;
            the decision works on ``values / row_scale[:, None]``, so a row that is
            zero up to rounding stays (almost) zero instead of being blown up.
    """

    values: np.ndarray
    rows: tuple[str, ...]
    columns: tuple[str, ...]
    n_y: int
    row_scale: np.ndarray

    def __array__(self, dtype=None, copy=None) -> np.ndarray:
        return self.values if dtype is None else self.values.astype(dtype)

    @property
    def shape(self) -> tuple[int, int]:
        return self.values.shape

    @property
    def normalized(self) -> np.ndarray:
        """Rows scaled to unit norm (zero rows stay near zero), the decision's input."""
        return self.values / self.row_scale[:, None]

    def __str__(self) -> str:
        width = max([len(c) for c in self.columns] + [10])
        head = " " * 16 + "".join(f"{c:>{width + 1}}" for c in self.columns)
        lines = [head] + [
            f"{r:<16}" + "".join(f"{v:>{width + 1}.6g}" for v in row)
            for r, row in zip(self.rows, self.values)
        ]
        return "\n".join(lines)


def conversion_columns(
    kinematics: ContactKinematics,
    modes: Sequence[Mode],
    mu: np.ndarray,
    directions: np.ndarray,
    planar: bool,
) -> np.ndarray:
    """The columns Φʸᶻ: all ``Dᵀ s⊥`` (3D only), then all ``Dᵀ(n + μ s)``, shape (nv, n_y + n_z).

    The one-configuration view of :func:`jampin.stability.stacked_wrenches`.
    """
    layout = ContactLayout.build(modes, mu, planar)
    normals = kinematics.normals[None]
    stacked = stacked_wrenches(
        kinematics.jacobians[None], normals[:, layout.row_contact], normals, directions[None], layout
    )
    return stacked[0, :, layout.rows :]


def stacked_jamming(
    wrench_two: np.ndarray,
    conversion_two: np.ndarray,
    wrench_one_inverse_conversion: np.ndarray,
    signs: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """``X E_J M`` of a stack of configurations and the per-row cancellation scale of eq. (9).

    Args:
        wrench_two: rows of Φ of the jammed coordinates, shape (B, n_J, m).
        conversion_two: the same rows of Φʸᶻ, shape (B, n_J, n_c).
        wrench_one_inverse_conversion: ``Φ_I⁻¹ Φʸᶻ_I``, shape (B, m, n_c).
        signs: sign of the planned velocity of each jammed coordinate (X), shape (B, n_J).

    Returns:
        The matrices, shape (B, n_J, n_c), and for each row the size of the terms
        whose difference it is (so rounding-level rows can be recognised), (B, n_J).
    """
    through = wrench_two @ wrench_one_inverse_conversion
    matrix = -signs[..., None] * (conversion_two - through)
    size = np.abs(conversion_two) + np.abs(wrench_two) @ np.abs(wrench_one_inverse_conversion)
    return matrix, np.sqrt((size * size).sum(axis=-1))


def rounding_rows(
    norms: np.ndarray, size: np.ndarray, condition: np.ndarray, zero_row: float
) -> np.ndarray:
    """Rows of ``X E_J M`` at rounding level: their sign is unknown, shape (B, n_J) bool.

    A row is at rounding level when its norm (``norms``, shape (B, n_J)) is at most
    ``zero_row · size · cond(Φ_I)`` (``size`` from :func:`stacked_jamming`,
    ``condition`` shape (B,)) and its terms are not all zero. So a row that is
    exactly zero because all its terms are (μ = 0) is a true zero row, while one
    that is zero because its terms cancelled is noise.
    """
    floor = zero_row * size * np.maximum(condition, 1.0)[:, None]
    return (norms <= floor) & (size > 0.0)
