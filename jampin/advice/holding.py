"""Efforts that hold a system in equilibrium with given contact intensities (eq. 2)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from jampin.analysis.constraints import row_vectors, sliding_directions
from jampin.analysis.statics import stacked_wrenches
from jampin.contacts.contact import BoundContacts, ContactSource, bind_all
from jampin.contacts.frames import plane_normal
from jampin.contacts.kinematics import contact_kinematics
from jampin.contacts.layout import ContactLayout
from jampin.contacts.patch import all_face_states, placed_patches
from jampin.exceptions import InputError
from jampin.roles import joints_with_velocity
from jampin.tolerances import Tolerances


def holding_efforts(
    model: pin.Model,
    contacts: Sequence[ContactSource],
    q: Sequence[float] | np.ndarray,
    v: Sequence[float] | np.ndarray,
    intensities: Sequence[float] | np.ndarray,
    plane: str | Sequence[float] | None = None,
) -> dict[str, float]:
    """Efforts that hold the system in equilibrium with given contact intensities.

    ``τ = g(q) − Φ c`` (eq. 2) for every joint with one velocity coordinate,
    with Φ built for the sliding directions of the motion ``v``. Used as
    ``tau`` in :func:`jampin.advice.compliance.search_roles`, every first-order stable assignment then
    has exactly the intensities ``c`` (the effort joints supply their part of
    ``τ``, the position joints the rest), so assignments differ only in their
    jamming matrix.

    Face contacts are laid out as the analysis lays them out
    (:class:`jampin.contacts.layout.ContactLayout`): a face's intensities are the
    ones the analysis reports (``N, N·a, N·b`` for a sliding face, its wrench
    for a rolling one), turned into the forces at its basis vertices with the
    analysis's own report map (:func:`jampin.contacts.patch.face_state`).

    Args:
        intensities: desired applicable intensities c_A [N, N·m for a face's
            moments], in the order of
            :attr:`jampin.analysis.analyzer.JamAnalyzer.intensity_labels` (3 per
            rolling contact, 2 in a plane, 1 per sliding contact; a face as reported).
    """
    return bound_holding_efforts(model, bind_all(model, contacts), q, v, intensities, plane)


def bound_holding_efforts(
    model: pin.Model,
    bound: Sequence[BoundContacts],
    q: Sequence[float] | np.ndarray,
    v: Sequence[float] | np.ndarray,
    intensities: Sequence[float] | np.ndarray,
    plane: str | Sequence[float] | None = None,
) -> dict[str, float]:
    """:func:`holding_efforts` for contacts already bound to ``model`` (no re-binding)."""
    modes = [m for c in bound for m in c.modes]
    names = [n for c in bound for n in c.names]
    mu = np.concatenate([c.mu for c in bound])
    normal = plane_normal(plane)
    layout = ContactLayout.build(modes, mu, normal is not None, placed_patches(bound))
    data = model.createData()
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    kinematics = contact_kinematics(model, data, q, bound)
    slip = sliding_directions(kinematics, v, modes, names, Tolerances().slip)
    points, normals = kinematics.points[None], kinematics.normals[None]
    directions = row_vectors(normals, layout, normal, points if layout.transverse else None)
    wrench = stacked_wrenches(kinematics.jacobians[None], directions, normals, slip[None], layout)[0, :, : layout.rows]
    c = np.asarray(intensities, dtype=float)
    if c.shape != (layout.rows,):
        raise InputError("intensities", f"expected shape ({layout.rows},), got {c.shape}")
    c = c.copy()
    for (_, row, patch), state in zip(layout.patches, all_face_states(layout, points, normals, directions)):
        part = slice(row, row + patch.rows)  # reported = report @ c_vertices, so invert the face's report
        c[part] = np.linalg.solve(state.report[0], c[part])
    efforts = pin.computeGeneralizedGravity(model, data, q) - wrench @ c
    return {
        model.names[j]: float(efforts[model.joints[j].idx_v])
        for j in joints_with_velocity(model)
        if model.joints[j].nv == 1
    }
