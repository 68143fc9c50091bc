"""The floor: one block-in-palm analysis written out by hand, with no library overhead.

The same Pinocchio and numpy calls the analysis needs (kinematics, the three
contact placements, point Jacobians, A_I and Φ_I with a cheap conditioning
bound, sliding directions, intensities, the jamming row and the row test),
specialised to this scene: three sliding vertex-face contacts, one jammed joint,
no LP (one row always decides). Its answer is checked against ``analyze()``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from jampin.kinematics import SKEW


def block_in_palm_floor(scene):
    """Return ``floor(x) -> (intensities, efforts, X·M row, impossible?, κ₁(Φ_I))`` for ``scene``."""
    analyzer = scene.analyzer
    model, data = analyzer.model, model_data(analyzer)
    block, finger = model.getJointId("block_planar"), model.getJointId("finger_joint")
    alpha = float(np.tan(scene.plan(1.0).q[4]))  # atan2(alpha, 1)
    beta = 2.0
    corners = np.array([[0.0, 0.0, 0.0, 1.0], [beta, 0.0, 0.0, 1.0], [0.0, alpha, 0.0, 1.0]])
    up = np.array([0.0, 1.0, 0.0])
    down = np.array([0.0, -1.0, 0.0])
    mu = 0.5
    one, two = analyzer.partition.group_one, analyzer.partition.group_two
    masks = np.zeros((3, model.nv))
    masks[:, model.joints[block].idx_v : model.joints[block].idx_v + 3] = 1.0
    masks[2, model.joints[finger].idx_v] = -1.0
    finger_speed = -1.0

    def floor(x: float):
        q = scene.plan(x).q
        gravity = pin.computeGeneralizedGravity(model, data, q)
        pin.computeJointJacobians(model, data, q)
        world = data.J
        corner_world = corners @ data.oMi[block].homogeneous.T
        normals = np.stack([up, up, data.oMi[finger].rotation @ down])
        points = corner_world[:, :3]
        delta = world[None] * masks[:, None, :]
        skew = (points @ SKEW).reshape(3, 3, 3)
        jac = delta[:, :3] - skew @ delta[:, 3:]
        a = np.einsum("ki,kiv->kv", normals, jac)
        a_one = a[:, one]
        velocity = np.empty(model.nv)
        velocity[two] = finger_speed
        velocity[one] = -np.linalg.solve(a_one, a[:, two] * finger_speed)[:, 0]
        relative = jac @ velocity
        tangential = relative - normals * np.einsum("ki,ki->k", normals, relative)[:, None]
        slip = tangential / np.linalg.norm(tangential, axis=1)[:, None]
        phi = np.einsum("kiv,ki->vk", jac, normals - mu * slip)
        conversion = np.einsum("kiv,ki->vk", jac, normals + mu * slip)
        phi_one = phi[one]
        inverse = np.linalg.inv(phi_one)
        condition = np.abs(phi_one).sum(0).max() * np.abs(inverse).sum(0).max()
        solved = inverse @ np.column_stack([gravity[one], conversion[one]])
        intensities = solved[:, 0]
        efforts = gravity[two] - phi[two] @ intensities
        row = -np.sign(finger_speed) * (conversion[two] - phi[two] @ solved[:, 1:])[0]
        impossible = np.maximum(row / np.linalg.norm(row), 0.0).sum() <= 1e-9
        return intensities, efforts, row, bool(impossible and intensities.min() > 0), condition

    return floor


def model_data(analyzer):
    """A Data of the analyzer's model, separate from the analyzer's own."""
    return analyzer.model.createData()
