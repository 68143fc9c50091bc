"""The stacked-boxes scene: two workpieces, two pushers, contacts between the boxes."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from jampin import Verdict, sweep
from jampin.scenes.stacked_boxes import LOWER_SPEED, stacked_boxes


@pytest.fixture(scope="module")
def scene():
    return stacked_boxes()


def contact_generalized_force(model, q, result, analyzer):
    """Σ Dᵀ f from pin.rnea with the contact forces as external forces (independent of Φ)."""
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    kinematics_points = []
    for bound in analyzer.bound_contacts:
        points, normals = bound.locate(data)
        kinematics_points += list(zip(bound.joint_a, bound.joint_b, points, normals))
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    for (joint_a, joint_b, point, normal), c, s, mu in zip(
        kinematics_points, result.intensities, result.sliding_directions, analyzer.mu
    ):
        force = c * (normal - mu * s)  # sliding: on the cone edge opposing the slip
        world = pin.Force(force, np.cross(point, force))
        for joint, sign in ((joint_b, 1.0), (joint_a, -1.0)):
            if joint != 0:
                fext[joint] += data.oMi[joint].actInv(world * sign)
    zero = np.zeros(model.nv)
    return pin.computeGeneralizedGravity(model, data, q) - pin.rnea(model, data, q, zero, zero, fext)


def test_box_velocities_follow_from_the_pushers(scene):
    result = scene.analyze(0.05)
    model = scene.analyzer.model
    lower = model.joints[model.getJointId("lower_joint")].idx_v
    upper = model.joints[model.getJointId("upper_joint")].idx_v
    np.testing.assert_allclose(result.velocity[lower : lower + 6], [LOWER_SPEED, 0, 0, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(result.velocity[upper : upper + 6], [2 * LOWER_SPEED, 0, 0, 0, 0, 0], atol=1e-12)
    names = scene.analyzer.contact_names
    directions = dict(zip(names, result.sliding_directions))
    # the upper box slides forward over the lower one, the pusher tips slide up the faces (+y)
    np.testing.assert_allclose(directions["upper_on_lower_left"], [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(directions["lower_floor_left"], [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(directions["lower_pusher"], [0, 1, 0], atol=1e-12)  # tip (B) on the box (A)


def test_equilibrium_cross_checked_with_rnea(scene):
    for s in (0.0, 0.05, 0.1):
        point = scene.plan(s)
        result = scene.analyze(s)
        assert result.verdict is not Verdict.NOT_STABLE
        model = scene.analyzer.model
        generalized = contact_generalized_force(model, point.q, result, scene.analyzer)
        tau = np.zeros(model.nv)
        tau[scene.analyzer.partition.group_two] = result.position_efforts
        np.testing.assert_allclose(tau + generalized, pin.computeGeneralizedGravity(model, model.createData(), point.q), atol=1e-10)
        # the lower box carries the upper one: floor forces hold both boxes' weight
        floor = sum(c for n, c in zip(scene.analyzer.contact_names, result.intensities) if n.startswith("lower_floor"))
        assert floor > 0.0


def test_jamming_possible_along_the_plan(scene):
    run = sweep(scene.analyze, np.linspace(0.0, 0.1, 5), progress=False)
    assert all(v is Verdict.POSSIBLE for v in run.verdicts)
    assert np.all(run.margins > 0.5)  # measured 0.6525 at every s
    assert run.jamming_matrices.shape == (5, 2, 24)


def test_low_friction_is_not_first_order_stable():
    """With μ = 0.1 everywhere the lower fence contact would have to pull."""
    result = stacked_boxes(0.1, 0.1, 0.1, 0.1).analyze(0.05)
    assert result.verdict is Verdict.NOT_STABLE
    assert result.failure.condition == 3
    assert "lower_fence_left" in result.failure.where
