"""Checking the inputs of a role search (:func:`jampin.advice.compliance.search_roles`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from jampin.analysis.constraints import row_vectors, stacked_constraints
from jampin.contacts.contact import ContactSource, bind_all
from jampin.contacts.frames import plane_normal
from jampin.contacts.kinematics import contact_kinematics
from jampin.contacts.layout import ContactLayout
from jampin.contacts.patch import placed_patches
from jampin.exceptions import InputError, UnknownNameError
from jampin.roles import UNACTUATED_JOINT_TYPES, Role, joints_with_velocity

#: A planned velocity violates the contact constraints when its residual exceeds this (relative).
CONSISTENT_PLAN = 1e-8


def check_joint(name: str, joint_names: list[str], where: str) -> None:
    """Raise UnknownNameError unless ``name`` is a joint with velocity coordinates."""
    if name not in joint_names:
        raise UnknownNameError("joint with velocity coordinates", name, joint_names, where)


def default_candidates(model: pin.Model, fixed: dict[str, Role]) -> list[str]:
    """Every joint with velocity coordinates not fixed and not a free-flyer or planar joint."""
    return [
        model.names[j]
        for j in joints_with_velocity(model)
        if model.names[j] not in fixed and model.joints[j].shortname() not in UNACTUATED_JOINT_TYPES
    ]


def check_candidates(
    model: pin.Model, candidates: tuple[str, ...], fixed: dict[str, Role], joint_names: list[str]
) -> None:
    """Candidates exist, are not fixed, have one velocity coordinate and are not repeated."""
    if not candidates:
        raise InputError("candidates", "no candidate joint to search")
    for name in candidates:
        check_joint(name, joint_names, "candidates")
        if name in fixed:
            raise InputError("candidates", f"joint {name!r} is both a candidate and fixed")
        if model.joints[model.getJointId(name)].nv != 1:
            raise InputError("candidates", f"joint {name!r} has more than one velocity coordinate")
    if len(set(candidates)) != len(candidates):
        raise InputError("candidates", f"repeated names in {list(candidates)}")


def group_one_size(model: pin.Model, fixed: dict[str, Role], candidates: tuple[str, ...]) -> int:
    """Velocity coordinates that are passive or effort before the search."""
    size = 0
    for j in joints_with_velocity(model):
        name, joint = model.names[j], model.joints[j]
        if name in candidates:
            continue
        role = fixed.get(name)
        if role is None and joint.shortname() in UNACTUATED_JOINT_TYPES:
            role = Role.PASSIVE
        if role in (Role.PASSIVE, Role.EFFORT):
            size += joint.nv
    return size


def check_plan(
    model: pin.Model,
    contacts: Sequence[ContactSource],
    q: np.ndarray,
    v: np.ndarray,
    plane: str | Sequence[float] | None,
) -> int:
    """Check ``A v = 0`` and return the number of constraint rows.

    ``A`` is laid out as the analysis lays it out (:class:`jampin.contacts.layout.ContactLayout`),
    so a face contributes the rows of its mode (d + 1 sliding, 6 rolling, 3 for a rolling edge
    in a plane).
    """
    bound = bind_all(model, contacts)
    modes = [m for c in bound for m in c.modes]
    normal = plane_normal(plane)
    layout = ContactLayout.build(modes, np.zeros(len(modes)), normal is not None, placed_patches(bound))
    kinematics = contact_kinematics(model, model.createData(), q, bound)
    points, normals = kinematics.points[None], kinematics.normals[None]
    directions = row_vectors(normals, layout, normal, points if layout.transverse else None)
    constraints = stacked_constraints(kinematics.jacobians[None], directions, layout)[0]
    residual = constraints @ v
    scale = np.abs(constraints) @ np.abs(v)
    if np.any(np.abs(residual) > CONSISTENT_PLAN * np.maximum(scale, 1e-300)):
        worst = int(np.argmax(np.abs(residual)))
        raise InputError(
            "v",
            f"the planned motion violates the contact constraints (A v has entry {residual[worst]:.3g} "
            f"in row {worst}); v must keep every contact in its planned mode",
        )
    return constraints.shape[0]
