"""Contact kinematics: relative-velocity Jacobians at the contact points.

For a contact between bodies A and B at world point p, ``D = J_B(p) − J_A(p)``,
shape (3, nv), where ``J_X(p)`` maps the generalized velocity v to the world
velocity of the material point of body X at p (DESIGN.md §2). ``D v`` is the
velocity of B relative to A; ``Dᵀ f`` is the generalized force of a force f
on B at p (and −f on A).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .contact import BoundContacts


@dataclass(frozen=True)
class ContactKinematics:
    """Where the contacts are at one configuration and how they move.

    Attributes:
        points: contact points in world coordinates [m], shape (k, 3).
        normals: unit normals in world coordinates (force direction on B), shape (k, 3).
        jacobians: relative-velocity Jacobians D, shape (k, 3, nv); columns of
            revolute coordinates in [m/rad], of prismatic ones dimensionless.
    """

    points: np.ndarray
    normals: np.ndarray
    jacobians: np.ndarray


def point_jacobian(model: pin.Model, data: pin.Data, joint: int, point: np.ndarray) -> np.ndarray:
    """Jacobian of the world velocity of the point of ``joint``'s body at ``point``.

    Needs ``pin.computeJointJacobians`` to have run on ``data``. The universe
    (joint 0) does not move. Returns shape (3, nv).
    """
    if joint == 0:
        return np.zeros((3, model.nv))
    jacobian = pin.getJointJacobian(model, data, joint, pin.ReferenceFrame.WORLD)
    return jacobian[:3] - pin.skew(point) @ jacobian[3:]


def contact_kinematics(
    model: pin.Model, data: pin.Data, q: np.ndarray, contacts: Sequence[BoundContacts]
) -> ContactKinematics:
    """Run kinematics at ``q`` and return points, normals and Jacobians D of all contacts."""
    pin.computeJointJacobians(model, data, q)
    located = [source.locate(data) for source in contacts]
    points = np.vstack([p for p, _ in located])
    normals = np.vstack([n for _, n in located])
    joints_a = [j for source in contacts for j in source.joint_a]
    joints_b = [j for source in contacts for j in source.joint_b]
    jacobians = np.stack(
        [
            point_jacobian(model, data, jb, p) - point_jacobian(model, data, ja, p)
            for p, ja, jb in zip(points, joints_a, joints_b)
        ]
    )
    return ContactKinematics(points, normals, jacobians)
