"""Roles of the velocity coordinates: passive, effort- or position-controlled.

Every joint of the model with velocity coordinates gets exactly one role
(docs/theory.md §1). Group I is passive ∪ effort, group II is position.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from enum import Enum

import numpy as np
import pinocchio as pin

from jampin.exceptions import RoleError, UnknownNameError


class Role(str, Enum):
    """Control role of a joint."""

    PASSIVE = "passive"
    EFFORT = "effort"
    POSITION = "position"


UNACTUATED_JOINT_TYPES = ("JointModelFreeFlyer", "JointModelPlanar")


@dataclass(frozen=True)
class RolePartition:
    """The partition of the velocity coordinates into groups I and II.

    Attributes:
        joint_roles: role of each joint with velocity coordinates, by joint name,
            in model order.
        group_one: velocity indices of passive and effort coordinates, shape (n_I,).
        group_two: velocity indices of position coordinates, shape (n_II,).
        coordinate_labels: one label per velocity coordinate, "joint" or
            "joint[k]" for multi-coordinate joints, length nv.
    """

    joint_roles: dict[str, Role]
    group_one: np.ndarray
    group_two: np.ndarray
    coordinate_labels: tuple[str, ...]

    def joints_with_role(self, *roles: Role) -> list[str]:
        """Names of the joints having one of ``roles``, in model order."""
        return [name for name, role in self.joint_roles.items() if role in roles]


def joints_with_velocity(model: pin.Model) -> list[int]:
    """Indices of the model's joints that have velocity coordinates."""
    return [j for j in range(1, model.njoints) if model.joints[j].nv > 0]


def coordinate_labels(model: pin.Model) -> tuple[str, ...]:
    """A label per velocity coordinate: the joint name, indexed if it has several."""
    labels = [""] * model.nv
    for j in joints_with_velocity(model):
        joint = model.joints[j]
        for k in range(joint.nv):
            suffix = f"[{k}]" if joint.nv > 1 else ""
            labels[joint.idx_v + k] = model.names[j] + suffix
    return tuple(labels)


def partition_roles(model: pin.Model, roles: Mapping[str, Role | str] | None) -> RolePartition:
    """Assign every joint a role and split the velocity coordinates into groups I and II.

    Free-flyer and planar joints default to passive; any other joint must be named.

    Raises:
        UnknownNameError: a name in ``roles`` is not a joint with velocity coordinates.
        RoleError: an actuated joint has no role, a role is not valid, or no joint
            is position-controlled.
    """
    roles = dict(roles or {})
    names = {model.names[j]: j for j in joints_with_velocity(model)}
    for name in roles:
        if name not in names:
            raise UnknownNameError("joint with velocity coordinates", name, names, "roles")
    joint_roles: dict[str, Role] = {}
    unnamed = []
    for name, j in names.items():
        if name in roles:
            joint_roles[name] = _parse_role(roles[name], name)
        elif model.joints[j].shortname() in UNACTUATED_JOINT_TYPES:
            joint_roles[name] = Role.PASSIVE
        else:
            unnamed.append(name)
    if unnamed:
        raise RoleError(
            "every actuated joint needs a role (passive, effort or position); "
            f"no role given for: {', '.join(unnamed)}"
        )
    group_two = [
        model.joints[names[n]].idx_v + k
        for n, role in joint_roles.items()
        if role is Role.POSITION
        for k in range(model.joints[names[n]].nv)
    ]
    if not group_two:
        given = ", ".join(f"{n}={r.value}" for n, r in joint_roles.items())
        raise RoleError(
            f"no joint is position-controlled: nothing can jam; roles are {given}; "
            "make at least one joint 'position'"
        )
    group_one = sorted(set(range(model.nv)) - set(group_two))
    return RolePartition(
        joint_roles,
        np.array(group_one, dtype=int),
        np.array(sorted(group_two), dtype=int),
        coordinate_labels(model),
    )


def _parse_role(role: Role | str, joint: str) -> Role:
    try:
        return Role(role)
    except ValueError:
        raise RoleError(
            f"joint {joint!r}: role {role!r} is not one of {[r.value for r in Role]}"
        ) from None
