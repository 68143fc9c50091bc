"""The Panda dragging a grasped box on a table, contacts by coal (jampin.scenes.panda_push).

Why the verdict is "impossible": the hand moves along +x with the arm in its
vertical plane, so only the shoulder, elbow and wrist pitch (joints 2, 4, 6) move
and jam. If the sliding table corner stuck, the only new force would be at that
corner: c_z pulls the force into the friction cone, c_y pushes sideways. Through
the rigid grasp both load joints 2 and 4 with opposite signs (their rows of
X·E_J·M have opposite signs in both columns, up to a y-entry too small to
compensate), so no force change at the corner can resist the accrued errors of
all moving joints at once: the corner slips again rather than sustain a jam.
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest
from scipy.optimize import linprog

from jampin import ContactError, Verdict
from jampin.analysis.statics import wrench_matrix
from jampin.contacts.kinematics import contact_kinematics
from jampin.scenes import panda_push
from jampin.scenes.panda_push import Grasp, panda_push_world

PLAN = (-0.1, -0.05, 0.05, 0.1)


@pytest.fixture(scope="module")
def scene():
    return panda_push()


@pytest.fixture(scope="module")
def results(scene):
    return {s: (scene.plan(s), scene.analyze(s)) for s in PLAN}


def independent_margin(matrix: np.ndarray, n_y: int) -> float:
    """max t s.t. N c ≥ t, c_z ≥ 0, |c| ≤ 1 with HiGHS (not the library's Clarabel path)."""
    normalized = matrix / np.linalg.norm(matrix, axis=1, keepdims=True)
    m, k = normalized.shape
    bounds = [(-1.0, 1.0)] * n_y + [(0.0, 1.0)] * (k - n_y) + [(None, None)]
    result = linprog(
        np.r_[np.zeros(k), -1.0], A_ub=np.c_[-normalized, np.ones(m)], b_ub=np.zeros(m),
        bounds=bounds, method="highs",
    )
    assert result.status == 0
    return float(-result.fun)


@pytest.mark.parametrize("s", PLAN)
def test_first_order_stable_and_jamming_impossible(results, s):
    _, result = results[s]
    assert result.verdict is Verdict.IMPOSSIBLE, result.failure
    assert result.verify()
    assert result.contact_names == ("left_tip[0]", "right_tip[0]", "table[0]")
    assert result.jamming_matrix.rows == ("panda_joint2", "panda_joint4", "panda_joint6")
    assert result.jamming_matrix.columns == ("table[0]:y", "table[0]:z")
    assert independent_margin(result.jamming_matrix.values, 1) < 1e-9


def test_independent_solver_also_finds_no_jam_where_the_core_is_undetermined(scene):
    """At s = 0 the core's certificate polishing fails (reported); HiGHS shows t* = 0."""
    result = scene.analyze(0.0)
    assert result.verdict in (Verdict.IMPOSSIBLE, Verdict.UNDETERMINED)
    assert independent_margin(result.jamming_matrix.values, 1) < 1e-9


def test_grip_holds_inside_the_cones_and_the_corner_presses_on_the_table(results, scene):
    for _, result in results.values():
        c = result.intensities
        for start in (0, 3):
            assert np.linalg.norm(c[start + 1 : start + 3]) < 1.0 * c[start]
        assert c[6] > 0.0
        np.testing.assert_allclose(result.sliding_directions[2], [1.0, 0.0, 0.0], atol=1e-9)


def test_forces_balance_gravity_and_efforts(results, scene):
    """τ + Φ c = g on every coordinate (Pinocchio's gravity, the planned efforts)."""
    analyzer = scene.analyzer
    one, two = analyzer.partition.group_one, analyzer.partition.group_two
    for point, result in results.values():
        kinematics = contact_kinematics(analyzer.model, analyzer.data, point.q, analyzer.bound_contacts)
        wrench = wrench_matrix(kinematics, analyzer.modes, analyzer.mu, result.sliding_directions, None)
        gravity = pin.computeGeneralizedGravity(analyzer.model, analyzer.data, point.q)
        tau = np.zeros(analyzer.model.nv)
        tau[analyzer.model.joints[analyzer.model.getJointId("panda_finger_joint2")].idx_v] = -10.0
        tau[two] = result.position_efforts
        np.testing.assert_allclose(tau + wrench @ result.intensities, gravity, atol=1e-9)
        assert np.count_nonzero(tau[one]) == 1  # the grip; the box is passive


def test_box_moves_with_the_hand(results, scene):
    """Rolling grasp: the box's velocity equals the hand's pure translation along x."""
    model = scene.analyzer.model
    box = model.getJointId("box_joint")
    for point, result in results.values():
        data = model.createData()
        pin.forwardKinematics(model, data, point.q, result.velocity)
        velocity = pin.getVelocity(model, data, box, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(velocity.linear, [0.05, 0.0, 0.0], atol=1e-9)
        np.testing.assert_allclose(velocity.angular, [0.0, 0.0, 0.0], atol=1e-9)


def test_no_other_robot_part_touches_the_box_or_the_table(results, scene):
    """Only the declared contacts touch: coal distances of every other robot object are positive."""
    world = panda_push_world()
    model = world.model
    data, geometry_data = model.createData(), pin.GeometryData(world.geometry)
    targets = [world.geometry.getGeometryId(n) for n in ("box", "table")]
    for point, _ in results.values():
        pin.forwardKinematics(model, data, point.q)
        pin.updateGeometryPlacements(model, data, world.geometry, geometry_data)
        for index, obj in enumerate(world.geometry.geometryObjects):
            if index in targets or obj.parentJoint == 0 or obj.name in ("panda_leftfinger_3", "panda_rightfinger_3"):
                continue
            for target in targets:
                other = world.geometry.geometryObjects[target]
                distance = coal.distance(
                    obj.geometry, coal.Transform3s(geometry_data.oMg[index].rotation, geometry_data.oMg[index].translation),
                    other.geometry, coal.Transform3s(geometry_data.oMg[target].rotation, geometry_data.oMg[target].translation),
                    coal.DistanceRequest(), coal.DistanceResult(),
                )
                assert distance > 1e-3, (obj.name, other.name, distance)


def test_a_grasp_off_the_face_is_reported_by_the_pair():
    """Tilted the other way, the computed tip corner misses the face: the pair says it is apart."""
    with pytest.raises(ContactError, match=r"'left_tip'.*'panda_leftfinger_3' and 'box' are apart"):
        panda_push(grasp=Grasp(rpy=(0.12, 0.35, 0.08))).analyze(0.0)


def test_dragging_the_other_way_tips_the_box_off_the_table():
    """Reversed, the corner's friction turns the box about the grip line away from the table:
    the table would have to pull, so the plan is not first-order stable (condition 3)."""
    result = panda_push(speed=-0.05).analyze(0.0)
    assert result.verdict is Verdict.NOT_STABLE
    assert result.failure.condition == 3 and result.failure.where == ("table[0]",)
    assert result.intensities[6] < 0.0


def test_contact_forces_balance_by_rnea(results, scene):
    """Independent of Φ: the contact forces, fed to ``pin.rnea`` as external forces, give
    Σ Jᵀf = g − τ with τ the grip and the efforts the result says the arm must supply."""
    from conftest import generalized_contact_force

    from jampin.contacts.frames import tangent_basis

    analyzer = scene.analyzer
    model, data = analyzer.model, analyzer.model.createData()
    two = analyzer.partition.group_two
    for point, result in results.values():
        kinematics = contact_kinematics(model, data, point.q, analyzer.bound_contacts)
        c, forces, start = result.intensities, [], 0
        for k, (mode, mu) in enumerate(zip(analyzer.modes, analyzer.mu)):
            normal = kinematics.normals[k]
            if mode.value == "rolling":
                basis = np.column_stack([normal, tangent_basis(normal, None)])
                force, start = basis @ c[start : start + 3], start + 3
            else:
                force, start = c[start] * (normal - mu * result.sliding_directions[k]), start + 1
            joints = analyzer.bound_contacts[0].joint_a[k], analyzer.bound_contacts[0].joint_b[k]
            forces.append((*joints, kinematics.points[k], force))
        tau = np.zeros(model.nv)
        tau[model.joints[model.getJointId("panda_finger_joint2")].idx_v] = -10.0
        tau[two] = result.position_efforts
        gravity = pin.computeGeneralizedGravity(model, data, point.q)
        np.testing.assert_allclose(generalized_contact_force(model, data, point.q, forces), gravity - tau, atol=1e-9)
