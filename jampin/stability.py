"""First-order stability of a planned contact mode (the paper's §3, docs/theory.md §3).

Three conditions, checked in order:

1. Kinematics, eq. (1): ``A v = 0`` with ``A_I`` square and invertible, so the
   plan's position-controlled velocities ``v_II`` fix ``v_I = −A_I⁻¹ A_II v_II``.
2. Statics, eq. (2): ``τ + Φ c = g`` with ``Φ_I`` invertible, so the contact
   intensities are ``c = Φ_I⁻¹ (g_I − τ_I)`` and ``τ_II = g_II − Φ_II c``.
3. Rolling contacts strictly inside their friction cones and sliding contacts
   compressive.

Rows of ``A`` and columns of ``Φ`` are ordered by contact (:mod:`jampin.layout`);
condition 1 is built in :mod:`jampin.constraints`, condition 2 in
:mod:`jampin.statics` (both solved by :mod:`jampin.equilibration`); this module
holds condition 3 and the record of a failure.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .layout import ContactLayout
from .patch import face_cones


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
    at its first vertex (``faces``: :func:`jampin.patch.all_face_states`); a rolling
    face's wrench must be strictly inside its contact wrench cone (:mod:`jampin.wrench_cone`).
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
