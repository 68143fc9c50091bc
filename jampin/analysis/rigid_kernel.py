"""Compiled placement of rigid contacts (numba), batched.

The compiled form of :meth:`jampin.contacts.kinematics.KinematicsPlan.evaluate` after its
Pinocchio loop, for contacts that are all rigid (:class:`jampin.Contact`,
:class:`jampin.VertexFaceContact`): points, normals and ``D = ΔJ_lin − [p]× ΔJ_ang``
from ``data.J`` and the joint placements, for :func:`jampin.analysis.pipeline_kernel.analyze_points`.
No kernel here calls one of another module: numba's disk cache is invalidated per
source file, so a compiled call across files could keep a stale copy of its callee.
"""

from __future__ import annotations

import numpy as np

from jampin.analysis.pipeline_kernel import REFER
from jampin.compiled import kernel


@kernel(error_model="numpy")  # x / 0 is inf or NaN, as in numpy
def place_rigid(
    world: np.ndarray,
    placements: np.ndarray,
    frame_slot: np.ndarray,
    local: np.ndarray,
    masks: np.ndarray,
    checked: np.ndarray,
    tolerance: np.ndarray,
    status: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points, normals and Jacobians D of rigid contacts from Pinocchio's arrays, batched.

    The compiled form of :meth:`jampin.contacts.kinematics.KinematicsPlan.evaluate` after
    its Pinocchio loop, for contacts that are all rigid. ``world``: ``data.J`` per
    configuration (B, 6, nv); ``placements``: joint placements (B, slots, 4, 4);
    ``frame_slot``, ``local``: the plan's table of local homogeneous vectors
    (points, then normals, then checked face points); ``masks``: signed support
    masks (k, nv); ``checked``, ``tolerance``: the vertices checked against their
    faces. A vertex off its face sets ``status`` to :data:`REFER`. Returns
    ``(points (B, k, 3), normals (B, k, 3), jacobians (B, k, 3, nv))``.
    """
    count, nv = world.shape[0], world.shape[2]
    k = masks.shape[0]
    table = frame_slot.shape[0]
    placed = np.empty((table, 3))
    points = np.empty((count, k, 3))
    normals = np.empty((count, k, 3))
    jacobians = np.empty((count, k, 3, nv))
    for b in range(count):
        for row in range(table):
            slot = frame_slot[row]
            for a in range(3):
                total = 0.0
                for c in range(4):
                    total += placements[b, slot, a, c] * local[row, c, 0]
                placed[row, a] = total
        for i in range(len(checked)):
            c = checked[i]
            distance = 0.0
            for a in range(3):
                distance += placed[k + c, a] * (placed[c, a] - placed[2 * k + i, a])
            if abs(distance) > tolerance[i]:
                status[b] = REFER
        for contact in range(k):
            p = placed[contact]
            for a in range(3):
                points[b, contact, a] = p[a]
                normals[b, contact, a] = placed[k + contact, a]
            for j in range(nv):
                mask = masks[contact, j]
                lx, ly, lz = world[b, 0, j] * mask, world[b, 1, j] * mask, world[b, 2, j] * mask
                wx, wy, wz = world[b, 3, j] * mask, world[b, 4, j] * mask, world[b, 5, j] * mask
                jacobians[b, contact, 0, j] = lx - (p[1] * wz - p[2] * wy)
                jacobians[b, contact, 1, j] = ly - (p[2] * wx - p[0] * wz)
                jacobians[b, contact, 2, j] = lz - (p[0] * wy - p[1] * wx)
    return points, normals, jacobians
