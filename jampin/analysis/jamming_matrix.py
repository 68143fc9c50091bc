"""The jamming matrix (the paper's eqs. 3–9, docs/theory.md §4).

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

from jampin.analysis.statics import stacked_wrenches
from jampin.contacts.contact import Mode
from jampin.contacts.kinematics import ContactKinematics
from jampin.contacts.layout import ContactLayout
from jampin.tolerances import HUGE_NORM, TINY_NORM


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

    The one-configuration view of :func:`jampin.analysis.statics.stacked_wrenches`.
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
    intensity_scale: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """``X E_J M`` of a stack of configurations and the per-row size of its terms (eq. 9).

    The size is taken *before* any cancellation, including the one inside the
    solve ``Φ_I⁻¹ Φʸᶻ_I``: entry (j, k) is bounded by
    ``|Φʸᶻ_II[j, k]| + ‖(Φ_II C⁻¹)_j‖ ‖(C Φ_I⁻¹ Φʸᶻ_I)_k‖``, with ``C`` the
    intensity scales of the equilibration of ``Φ_I``, so the bound does not
    depend on units, frames or the choice of tangent directions (beyond a
    bounded factor). A rounding error of the solve of relative size ε moves the
    through-term by at most ε times the second part, whatever the direction.

    Args:
        wrench_two: rows of Φ of the jammed coordinates, shape (B, n_J, m).
        conversion_two: the same rows of Φʸᶻ, shape (B, n_J, n_c).
        wrench_one_inverse_conversion: ``Φ_I⁻¹ Φʸᶻ_I``, shape (B, m, n_c).
        signs: sign of the planned velocity of each jammed coordinate (X), shape (B, n_J).
        intensity_scale: ``C``, the column scales of Φ_I's equilibration, shape (B, m).

    Returns:
        The matrices, shape (B, n_J, n_c), and for each row the norm of its
        entries' term sizes, (B, n_J).
    """
    through = wrench_two @ wrench_one_inverse_conversion
    matrix = -signs[..., None] * (conversion_two - through)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        left = row_norms(wrench_two / intensity_scale[:, None, :])
        right = row_norms(np.swapaxes(wrench_one_inverse_conversion * intensity_scale[..., None], -1, -2))
        size = np.abs(conversion_two) + left[..., None] * right[:, None, :]
    return matrix, row_norms(size)


def row_norms(values: np.ndarray) -> np.ndarray:
    """Euclidean norms over the last axis, without overflow or underflow of the squares."""
    with np.errstate(over="ignore", under="ignore"):
        norms = np.sqrt((values * values).sum(axis=-1))
    if np.all((norms < HUGE_NORM) & (norms > TINY_NORM)):
        return norms
    peak = np.abs(values).max(axis=-1, initial=0.0)
    safe = np.where((peak > 0.0) & np.isfinite(peak), peak, 1.0)
    scaled = values / safe[..., None]
    return np.where(np.isfinite(peak), safe * np.sqrt((scaled * scaled).sum(axis=-1)), peak) * (peak > 0.0)


def rounding_rows(
    norms: np.ndarray, size: np.ndarray, condition: np.ndarray, zero_row: float
) -> np.ndarray:
    """Rows of ``X E_J M`` at rounding level: their sign is unknown, shape (B, n_J) bool.

    A row is at rounding level when its norm (``norms``, shape (B, n_J)) is at most
    ``zero_row · size · cond`` (``size`` from :func:`stacked_jamming`, ``condition``
    shape (B,): the larger equilibrated condition number of ``A_I`` and ``Φ_I``)
    and its terms are not all zero. So a row that is exactly zero because all its
    terms are (μ = 0, a joint no contact touches) is a true zero row, while one that
    is (nearly) zero because its terms cancelled, in the solve or after it, is
    noise. A non-finite size counts as noise. Both leave their joint out of E_J as
    free; they differ only where every candidate is free (:func:`jampin.analysis.jammed.select_rows`).
    """
    floor = zero_row * size * np.maximum(condition, 1.0)[:, None]
    return ~(norms > floor) & (size != 0.0)
