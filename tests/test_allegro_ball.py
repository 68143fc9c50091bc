"""The Allegro hand turning a ball (example-robot-data): rolling and sliding fingertips in 3D."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from jampin import Verdict
from jampin.advice.compliance import holding_efforts, search_roles
from jampin.contacts.frames import tangent_basis
from jampin.contacts.kinematics import contact_kinematics
from jampin.scenes.allegro_ball import (
    COMPLIANT,
    LIFT,
    SPIN,
    allegro_ball,
    allegro_ball_contacts,
    allegro_ball_model,
    grasp_intensities,
    planned_velocity,
    start_configuration,
)


@pytest.fixture(scope="module")
def scene():
    return allegro_ball()


def ball_slice(model):
    joint = model.joints[model.getJointId("ball_joint")]
    return joint.idx_q, joint.idx_v


def test_model_is_the_allegro_hand_with_a_free_ball(scene):
    model = scene.analyzer.model
    assert model.nv == 16 + 6
    assert model.joints[model.getJointId("ball_joint")].shortname() == "JointModelFreeFlyer"
    assert scene.analyzer.modes == ("rolling", "rolling", "sliding", "sliding")


def test_fingertips_touch_along_the_plan(scene):
    model, analyzer = scene.analyzer.model, scene.analyzer
    for t in (0.0, 0.37, 1.0):  # locate raises if a fingertip is off the ball by > 1e-7 m
        point = scene.plan(t)
        kinematics = contact_kinematics(model, model.createData(), point.q, analyzer.bound_contacts)
        assert kinematics.points.shape == (4, 3)


def test_ball_motion_follows_from_the_rolling_fingertips(scene):
    """The analyzer derives the ball's twist from the fingers' planned speeds alone."""
    model = scene.analyzer.model
    _, iv = ball_slice(model)
    for t in (0.0, 0.5):
        point = scene.plan(t)
        result = scene.analyze(t)
        data = model.createData()
        pin.forwardKinematics(model, data, point.q)
        rotation = data.oMi[model.getJointId("ball_joint")].rotation
        np.testing.assert_allclose(rotation @ result.velocity[iv : iv + 3], [LIFT, 0, 0], atol=1e-9)
        np.testing.assert_allclose(rotation @ result.velocity[iv + 3 : iv + 6], [0, 0, SPIN], atol=1e-9)
        kinematics = contact_kinematics(model, data, point.q, scene.analyzer.bound_contacts)
        relative = np.einsum("kij,j->ki", kinematics.jacobians, result.velocity)
        np.testing.assert_allclose(relative[:2], 0.0, atol=1e-10)  # thumb and index roll
        assert np.all(np.linalg.norm(relative[2:], axis=1) > 1e-3)  # middle and ring slip
        np.testing.assert_allclose(np.einsum("ki,ki->k", relative, kinematics.normals), 0.0, atol=1e-10)


def test_plan_turns_the_ball(scene):
    model = scene.analyzer.model
    iq, _ = ball_slice(model)
    start, end = scene.plan(0.0).q, scene.plan(1.0).q
    turn = pin.Quaternion(start[iq + 3 : iq + 7]).inverse() * pin.Quaternion(end[iq + 3 : iq + 7])
    assert pin.log3(turn.toRotationMatrix()) == pytest.approx([0, 0, SPIN * 1.0], abs=1e-9)
    # each 50 ms step integrates a constant body twist (a short screw), so the centre's path
    # deviates from the straight line by O(ω·dt) of the step: 1e-6 m over the plan
    assert end[iq] - start[iq] == pytest.approx(LIFT * 1.0, abs=2e-6)


def test_grasp_is_first_order_stable_and_in_equilibrium(scene):
    """Statics cross-checked with pin.rnea: τ + Σ Jᵀ f = g with the analyzer's forces."""
    model, analyzer = scene.analyzer.model, scene.analyzer
    point = scene.plan(0.0)
    result = scene.analyze(0.0)
    assert result.failure is None
    data = model.createData()
    kinematics = contact_kinematics(model, data, point.q, analyzer.bound_contacts)
    forces = []
    k = 0
    for name, mode, mu, normal, s in zip(analyzer.contact_names, analyzer.modes, analyzer.mu, kinematics.normals, result.sliding_directions):
        if mode.value == "rolling":
            forces.append(np.column_stack([normal, tangent_basis(normal, None)]) @ result.intensities[k : k + 3])
            k += 3
        else:
            forces.append(result.intensities[k] * (normal - mu * s))
            k += 1
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    joints = [(c.joint_a[0], c.joint_b[0]) for c in analyzer.bound_contacts]
    for (joint_a, joint_b), p, f in zip(joints, kinematics.points, forces):
        world = pin.Force(f, np.cross(p, f))
        for joint, sign in ((joint_b, 1.0), (joint_a, -1.0)):
            if joint != 0:
                fext[joint] += data.oMi[joint].actInv(world * sign)
    zero = np.zeros(model.nv)
    gravity = pin.computeGeneralizedGravity(model, data, point.q)
    generalized = gravity - pin.rnea(model, data, point.q, zero, zero, fext)
    tau = np.zeros(model.nv)
    tau[analyzer.partition.group_two] = result.position_efforts
    for name, value in point.tau.items():
        tau[model.joints[model.getJointId(name)].idx_v] = value
    np.testing.assert_allclose(tau + generalized, gravity, atol=1e-10)


def test_jamming_impossible_along_the_plan(scene):
    for t in np.linspace(0.0, 1.0, 6):
        result = scene.analyze(float(t))
        assert result.verdict is Verdict.IMPOSSIBLE, (t, result.explain())
        assert result.verify()
        assert result.jamming_matrix.columns == ("middle:y", "ring:y", "middle:z", "ring:z")


def test_compliant_pair_is_the_best_of_all_120(scene):
    model, analyzer = scene.analyzer.model, scene.analyzer
    q = start_configuration(model)
    v = planned_velocity(model, analyzer.bound_contacts, q)
    c = grasp_intensities(analyzer, q, v)
    contacts = allegro_ball_contacts(allegro_ball_model()[1])
    search = search_roles(model, contacts, q, v, tau=holding_efforts(model, contacts, q, v, c))
    assert len(search.tried) == 120
    assert search.best.effort == COMPLIANT
    assert search.best.impossibility_margin > 0.6  # measured 0.673
    assert search.counts["possible"] == 0  # with all 14 moving joints jammed, no partition can jam

