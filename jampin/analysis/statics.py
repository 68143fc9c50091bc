"""Condition 2, statics (eqs. 2 and 9): the applicable wrench matrix ``Φ`` and its conversion columns ``Φʸᶻ``."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from jampin.analysis.constraints import row_vectors
from jampin.contacts.contact import Mode
from jampin.contacts.frames import cross
from jampin.contacts.kinematics import ContactKinematics
from jampin.contacts.layout import ContactLayout


def stacked_wrenches(
    jacobians: np.ndarray,
    row_directions: np.ndarray,
    normals: np.ndarray,
    slip: np.ndarray,
    layout: ContactLayout,
    difference: bool = False,
    mu: np.ndarray | None = None,
) -> np.ndarray:
    """``[Φ | Φʸᶻ]`` of a stack, shape (B, nv, m + n_y + n_z) (eqs. 2 and 9).

    Columns of Φ: ``Dᵀ u`` for a rolling contact's row directions u,
    ``Dᵀ(n − μ s)`` for a sliding one (the force on the cone edge that opposes
    sliding). Then Φʸᶻ: all ``Dᵀ s⊥`` with ``s⊥ = n × s`` (3D only), then all
    ``Dᵀ(n + μ s)``.

    With ``difference=True`` the z columns are ``Dᵀ(2μ s)`` instead, the
    difference between the two cone edges. Since the edge ``Dᵀ(n − μ s)`` is a
    column of Φ, ``Φ_II Φ_I⁻¹`` maps its group-I part exactly onto its group-II
    part, so both choices give the same jamming matrix in exact arithmetic; the
    difference form avoids the cancellation (μ = 0 gives an exactly zero column).

    A frictionless sliding point (μ = 0) cannot convert to rolling (its cone is
    the normal ray): its z column is exactly zero and its y column is set to zero.

    ``mu``: friction of the sliding points per configuration, (B, k_s), instead
    of the layout's. The columns are then affine in each μ (docs/theory.md §4):
    the y column of a μ = 0 point is kept, the limit μ → 0⁺, so that a sign proven
    at the vertices of a friction box holds inside it.
    """
    vectors = row_directions
    contacts = layout.row_take
    if len(layout.sliding):
        sliding = layout.sliding_take
        own, edge_rows, contacts = layout.wrench_columns
        normal, s = normals[:, sliding], slip[:, sliding]
        friction = (own[None, :, None] if mu is None else mu[:, :, None]) * s
        vectors = row_directions.copy()
        edges = normal - friction
        vectors[:, edge_rows] = edges if layout.edge_pick is None else edges[:, layout.edge_pick]
        inward = 2.0 * friction if difference else normal + friction
        if layout.planar:
            extra = [inward]
        elif mu is None:  # a frictionless contact cannot stick: no y column either (docs/theory.md §4)
            extra = [cross(normal, s) * layout.sticks[None, :, None], inward]
        else:  # friction dependence: the affine extension to μ = 0 (y kept), which covers μ → 0⁺
            extra = [cross(normal, s), inward]
        vectors = np.concatenate([vectors, *extra], axis=1)
    return (vectors[:, :, None, :] @ jacobians[:, contacts])[:, :, 0].transpose(0, 2, 1)


def wrench_matrix(
    kinematics: ContactKinematics,
    modes: Sequence[Mode],
    mu: np.ndarray,
    directions: np.ndarray,
    plane: np.ndarray | None,
) -> np.ndarray:
    """The applicable wrench matrix Φ of eq. (2), shape (nv, m).

    Columns: ``Dᵀn, Dᵀt…`` for a rolling contact; ``Dᵀ(n − μ s)`` for a sliding
    one (the force on the cone edge that opposes sliding).
    """
    layout = ContactLayout.build(modes, mu, plane is not None)
    row_directions = row_vectors(kinematics.normals[None], layout, plane)
    stacked = stacked_wrenches(
        kinematics.jacobians[None], row_directions, kinematics.normals[None], directions[None], layout
    )
    return stacked[0, :, : layout.rows]
