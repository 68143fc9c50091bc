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

from jampin.contacts.kinematics import SKEW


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


def _inverse3(m):
    """Inverse of a 3×3 matrix of plain floats (tuple of rows) by its adjugate, and |det|."""
    (a, b, c), (d, e, f), (g, h, i) = m
    co = (e * i - f * h, f * g - d * i, d * h - e * g)
    det = a * co[0] + b * co[1] + c * co[2]
    inv = (
        (co[0] / det, (c * h - b * i) / det, (b * f - c * e) / det),
        (co[1] / det, (a * i - c * g) / det, (c * d - a * f) / det),
        (co[2] / det, (b * g - a * h) / det, (a * e - b * d) / det),
    )
    return inv, abs(det)


def _norm1(m):
    """Largest column sum of |m| (the 1-norm) of a 3×3 tuple matrix."""
    return max(abs(m[0][j]) + abs(m[1][j]) + abs(m[2][j]) for j in range(3))


def block_in_palm_python_floor(scene):
    """The same analysis as :func:`block_in_palm_floor` in plain Python floats, no library at all.

    Kinematics are derived by hand for this scene: the block is a planar joint
    (x, y, cos θ, sin θ; velocity (v_x, v_y, ω) in the block frame, as Pinocchio's),
    the finger a revolute joint about z at the origin; contact k's relative
    Jacobian ``D_k = J_block(p_k) − J_face(p_k)``. Then the analysis of
    ``analyze()``: A_I with its equilibrated 1-norm condition, the velocities,
    slip directions, Φ and the conversion columns, gravity (the block's centre
    of mass from the model), intensities, efforts, the jamming row, the row test
    and the cone check. Returns ``floor(x) -> (intensities, efforts, X·M row,
    impossible?, κ₁(Φ_I))`` like :func:`block_in_palm_floor`; ``floor.at_q(q)`` takes the
    configuration (a sequence of 5 floats) instead of x, like ``analyze()`` of a planned point.
    """
    import math

    analyzer = scene.analyzer
    model = analyzer.model
    block, finger = model.getJointId("block_planar"), model.getJointId("finger_joint")
    if [model.joints[block].idx_v, model.joints[finger].idx_v] != [0, 3]:
        raise ValueError("the hand-derived floor assumes velocity order (block x, y, θ; finger)")
    plan = scene.plan
    alpha = float(math.tan(plan(1.0).q[4]))
    beta, mu, speed = 2.0, 0.5, -1.0
    mass = float(model.inertias[block].mass)
    lever_x, lever_y = (float(v) for v in model.inertias[block].lever[:2])
    gravity = -float(model.gravity.linear[1])
    corners = ((0.0, 0.0), (beta, 0.0), (0.0, alpha))

    def at_q(q):
        ox, oy, cos_b, sin_b, phi = float(q[0]), float(q[1]), float(q[2]), float(q[3]), float(q[4])
        cos_f, sin_f = math.cos(phi), math.sin(phi)
        normals = ((0.0, 1.0), (0.0, 1.0), (sin_f, -cos_f))
        jac = []  # per contact: 2 rows × 4 columns (v_x, v_y, ω, finger)
        for k, (cx, cy) in enumerate(corners):
            px, py = ox + cos_b * cx - sin_b * cy, oy + sin_b * cx + cos_b * cy
            finger_x, finger_y = (py, -px) if k == 2 else (0.0, 0.0)  # −ẑ × p on the finger
            jac.append(((cos_b, -sin_b, -(py - oy), finger_x), (sin_b, cos_b, px - ox, finger_y)))
        a = [tuple(n[0] * d[0][j] + n[1] * d[1][j] for j in range(4)) for n, d in zip(normals, jac)]
        a_one = tuple(row[:3] for row in a)
        a_inv, _ = _inverse3(a_one)
        kinematic = _norm1(a_one) * _norm1(a_inv)  # unequilibrated κ₁ (the floor's cheap bound)
        rhs = tuple(-row[3] * speed for row in a)
        v = tuple(sum(a_inv[i][j] * rhs[j] for j in range(3)) for i in range(3)) + (speed,)
        phi_cols, conv_cols = [], []
        for n, d in zip(normals, jac):
            rx = sum(d[0][j] * v[j] for j in range(4))
            ry = sum(d[1][j] * v[j] for j in range(4))
            along = n[0] * rx + n[1] * ry
            tx, ty = rx - along * n[0], ry - along * n[1]
            size = math.hypot(tx, ty)
            sx, sy = tx / size, ty / size
            fx, fy = n[0] - mu * sx, n[1] - mu * sy
            gx, gy = n[0] + mu * sx, n[1] + mu * sy
            phi_cols.append(tuple(d[0][j] * fx + d[1][j] * fy for j in range(4)))
            conv_cols.append(tuple(d[0][j] * gx + d[1][j] * gy for j in range(4)))
        cx, cy = cos_b * lever_x - sin_b * lever_y, sin_b * lever_x + cos_b * lever_y
        g = (mass * gravity * sin_b, mass * gravity * cos_b, mass * gravity * cx, 0.0)
        phi_one = tuple(tuple(phi_cols[k][i] for k in range(3)) for i in range(3))
        inverse, _ = _inverse3(phi_one)
        condition = _norm1(phi_one) * _norm1(inverse)
        c = tuple(sum(inverse[i][j] * g[j] for j in range(3)) for i in range(3))
        effort = g[3] - sum(phi_cols[k][3] * c[k] for k in range(3))
        through = [sum(inverse[i][j] * conv_cols[col][j] for j in range(3)) for col in range(3) for i in range(3)]
        row = tuple(
            -math.copysign(1.0, speed)
            * (conv_cols[col][3] - sum(phi_cols[k][3] * through[3 * col + k] for k in range(3)))
            for col in range(3)
        )
        norm = math.sqrt(sum(r * r for r in row))
        impossible = sum(max(r / norm, 0.0) for r in row) <= 1e-12
        stable = min(c) > 1e-9 * max(abs(value) for value in c) and kinematic < 1e12
        return c, (effort,), row, impossible and stable, condition

    def floor(x: float):
        return at_q(plan(x).q)

    floor.at_q = at_q
    return floor


def block_in_palm_bare_pinocchio(scene):
    """The Pinocchio calls one block-in-palm configuration needs, bare, in a Python loop.

    Joint Jacobians (with the joint placements), frame placements, generalized gravity
    and the world Jacobians of the two bodies in contact (``block``, ``finger``): what any
    analysis of this scene must ask Pinocchio for, with nothing around it. Returns
    ``bare(qs)`` for configurations ``qs`` (B, nq).
    """
    model = scene.analyzer.model
    data = model.createData()
    frames = [model.getFrameId(name) for name in ("block", "finger")]
    world = pin.ReferenceFrame.WORLD

    def bare(qs) -> None:
        for q in qs:
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            pin.computeGeneralizedGravity(model, data, q)
            for frame in frames:
                pin.getFrameJacobian(model, data, frame, world)

    return bare
