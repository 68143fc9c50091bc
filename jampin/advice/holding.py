"""Efforts that hold a system in equilibrium with given contact intensities (eq. 2)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from jampin.analysis.constraints import sliding_directions
from jampin.analysis.statics import wrench_matrix
from jampin.contacts.contact import BoundContacts, ContactSource, bind_all
from jampin.contacts.frames import plane_normal
from jampin.contacts.kinematics import contact_kinematics
from jampin.contacts.patch import refuse_faces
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
    ``tau`` in :func:`search_roles`, every first-order stable assignment then
    has exactly the intensities ``c`` (the effort joints supply their part of
    ``τ``, the position joints the rest), so assignments differ only in their
    jamming matrix.

    Args:
        intensities: desired applicable intensities c_A [N], in the order of
            :attr:`JamAnalyzer.intensity_labels` (3 per rolling contact, 2 in
            a plane, 1 per sliding contact).
    """
    bound = bind_all(model, contacts)
    refuse_faces(bound, "holding_efforts")
    return bound_holding_efforts(model, bound, q, v, intensities, plane)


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
    data = model.createData()
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    kinematics = contact_kinematics(model, data, q, bound)
    directions = sliding_directions(kinematics, v, modes, names, Tolerances().slip)
    wrench = wrench_matrix(kinematics, modes, mu, directions, normal)
    c = np.asarray(intensities, dtype=float)
    if c.shape != (wrench.shape[1],):
        raise InputError("intensities", f"expected shape ({wrench.shape[1]},), got {c.shape}")
    efforts = pin.computeGeneralizedGravity(model, data, q) - wrench @ c
    return {
        model.names[j]: float(efforts[model.joints[j].idx_v])
        for j in joints_with_velocity(model)
        if model.joints[j].nv == 1
    }
