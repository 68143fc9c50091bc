"""First-order stability of a planned contact mode (the paper's §3, docs/theory.md §3).

Three conditions, checked in order:

1. Kinematics, eq. (1): ``A v = 0`` with ``A_I`` square and invertible, so the
   plan's position-controlled velocities ``v_II`` fix ``v_I = −A_I⁻¹ A_II v_II``.
2. Statics, eq. (2): ``τ + Φ c = g`` with ``Φ_I`` invertible, so the contact
   intensities are ``c = Φ_I⁻¹ (g_I − τ_I)`` and ``τ_II = g_II − Φ_II c``.
3. Rolling contacts strictly inside their friction cones and sliding contacts
   compressive.

Rows of ``A`` and columns of ``Φ`` are ordered by contact (:mod:`jampin.contacts.layout`);
condition 1 is built in :mod:`jampin.analysis.constraints`, condition 2 in
:mod:`jampin.analysis.statics` (both solved by :mod:`jampin.analysis.equilibration`); this module
holds condition 3 and the record of a failure.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from jampin.analysis.wrench_cone import edge_inside, polygon_inside
from jampin.contacts.contact import Mode
from jampin.contacts.layout import ContactLayout
from jampin.contacts.patch import FaceState


@dataclass(frozen=True)
class StabilityFailure:
    """Which first-order stability condition failed, and where.

    Attributes:
        condition: 1 (kinematics), 2 (statics) or 3 (friction cones).
        where: the contacts or coordinates at fault, by name.
        detail: one readable sentence.
    """

    condition: int
    where: tuple[str, ...]
    detail: str


def stacked_cones(
    intensities: np.ndarray, layout: ContactLayout, tolerance: float, faces: Sequence = ()
) -> tuple[np.ndarray, np.ndarray]:
    """Condition 3 over a stack: ``(pulls, outside)``, each (B, k) bool.

    ``pulls``: the normal intensity is ``≤ tolerance · max|c|``; ``outside``: a
    rolling contact's ``‖c_t‖ ≥ μ c_n − tolerance · max|c|`` (not strictly inside
    its cone), or a face's centre of pressure not strictly inside its patch
    (some edge's ``N·h_e(CoP)/w_e ≤ tolerance · max|c|``). A face's entries sit
    at its first vertex (``faces``: :func:`jampin.contacts.patch.all_face_states`); a rolling
    face's wrench must be strictly inside its contact wrench cone (:mod:`jampin.analysis.wrench_cone`).
    The margin makes a force on the boundary up to rounding fail, and a NaN
    intensity fails both tests.
    """
    margin = tolerance * np.abs(intensities).max(axis=-1, initial=0.0)
    if layout.patches:
        return face_cones(intensities, layout, margin, faces)
    normal = intensities[:, layout.normal_take]
    with np.errstate(invalid="ignore", over="ignore"):  # NaN-safe: a NaN never passes a test
        pulls = ~(normal > margin[:, None])
        outside = np.zeros_like(pulls)
        if len(layout.rolling):
            tangential = intensities[:, layout.tangent_rows]
            size = np.sqrt((tangential * tangential).sum(axis=-1))
            bound = layout.mu[layout.rolling] * normal[:, layout.rolling] - margin[:, None]
            outside[:, layout.rolling] = ~pulls[:, layout.rolling] & ~(size < bound)
    return pulls, outside


def face_cones(
    intensities: np.ndarray, layout: ContactLayout, margin: np.ndarray, faces: Sequence[FaceState]
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`stacked_cones` where some contacts are faces: ``(pulls, outside)``, (B, k).

    Points as there; a sliding face fails where N or some edge's ``N·h_e(CoP)/w_e``
    is not above ``margin`` (B,); a rolling face where its wrench is not shown
    strictly inside its contact wrench cone (:mod:`jampin.analysis.wrench_cone`). A face's
    entries sit at its first vertex; a NaN never passes.
    """
    count, k = intensities.shape[0], len(layout.modes)
    pulls = np.zeros((count, k), dtype=bool)
    outside = np.zeros((count, k), dtype=bool)
    single = layout.single
    normal = intensities[:, layout.normal_row[single]]
    with np.errstate(invalid="ignore", over="ignore"):  # a NaN never passes a test
        pulls[:, single] = ~(normal > margin[:, None])
        rolling = layout.rolling
        if len(rolling):
            tangential = intensities[:, layout.tangent_rows]
            size = np.sqrt((tangential * tangential).sum(axis=-1))
            bound = layout.mu[rolling] * intensities[:, layout.normal_row[rolling]] - margin[:, None]
            outside[:, rolling] = ~pulls[:, rolling] & ~(size < bound)
    for (first, row, patch), state in zip(layout.patches, faces):
        part = intensities[:, row : row + patch.rows]
        with np.errstate(invalid="ignore", over="ignore"):
            if patch.mode is Mode.SLIDING:
                pulls[:, first] = ~(part.sum(axis=-1) > margin)
                nearest = (state.edges @ part[..., None])[..., 0].min(axis=-1)
                outside[:, first] = ~pulls[:, first] & ~(nearest > margin)
                continue
            wrench = (state.report @ part[..., None])[..., 0]
            pulls[:, first] = ~(wrench[:, 0] > margin)
        basis, mu = list(patch.basis), layout.mu[first]
        for i in np.flatnonzero(~pulls[:, first]):
            if patch.rows == 3:
                inside = edge_inside(wrench[i], state.coordinates[i, basis, 0], mu, margin[i])
            else:
                inside = polygon_inside(wrench[i], state.coordinates[i], mu, margin[i])[0]
            outside[i, first] = not inside
    return pulls, outside
