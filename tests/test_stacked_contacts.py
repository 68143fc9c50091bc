"""Geometry contacts over a stack of configurations (jampin.geometry.stacked_contacts) give, bit for bit,
what locating one configuration at a time gives: points, normals, touching pairs, errors."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest
from test_clearance import analyzer_with, placement_of  # the panda push with one more obstacle

from jampin.exceptions import NotTouchingError, PenetrationError
from jampin.robots.models import Obstacle
from jampin.scenes import block_in_palm_geometry, panda_push
from jampin.scenes.panda_push import panda_push_world


def one_at_a_time(analyzer, qs):
    """Points, normals, touching and errors of ``locate`` called configuration by configuration."""
    model, data = analyzer.model, analyzer.model.createData()
    (part, contacts), = analyzer.kinematics_plan.generic
    points, normals = np.zeros((len(qs), len(contacts), 3)), np.zeros((len(qs), len(contacts), 3))
    touching, errors = {}, {}
    for i, q in enumerate(qs):
        pin.computeJointJacobians(model, data, q)
        try:
            points[i], normals[i] = contacts.locate(data)
        except Exception as error:
            errors[i] = error
            continue
        if contacts.touching():
            touching[i] = contacts.touching()
    return points, normals, touching, errors


def stacked(analyzer, qs):
    plan = analyzer.kinematics_plan
    batch = plan.evaluate(analyzer.model, analyzer.data, np.asarray(qs), True)
    return batch, {i: error for i, (_, error) in batch.errors.items()}


def assert_same(analyzer, qs):
    batch, errors = stacked(analyzer, qs)
    points, normals, touching, expected = one_at_a_time(analyzer, qs)
    good = [i for i in range(len(qs)) if i not in expected]
    assert np.array_equal(batch.points[good], points[good]) and np.array_equal(batch.normals[good], normals[good])
    assert batch.touching == touching
    assert {i: (type(e), str(e)) for i, e in errors.items()} == {i: (type(e), str(e)) for i, e in expected.items()}
    return batch, errors


@pytest.fixture(scope="module")
def push():
    scene = panda_push()
    return scene, [scene.plan(float(s)).q for s in np.linspace(-0.1, 0.1, 9)]


def test_the_panda_push_is_located_stacked_and_equals_one_configuration_at_a_time(push):
    scene, qs = push
    locate = scene.analyzer.kinematics_plan.generic[0][1].locate
    assert locate.stacked(len(qs)) is not None  # three single-point polytope pairs: the stacked path
    batch, errors = assert_same(scene.analyzer, qs)
    assert not errors and batch.touching == {}


def test_a_configuration_with_an_error_is_named_and_the_others_are_located(push):
    scene, qs = push
    apart = qs[4].copy()
    apart[scene.analyzer.model.joints[scene.analyzer.model.getJointId("panda_finger_joint1")].idx_q] += 0.002
    batch, errors = assert_same(scene.analyzer, [qs[3], apart, qs[5]])
    assert list(errors) == [1] and isinstance(errors[1], NotTouchingError) and "left_tip" in str(errors[1])
    data, model = scene.analyzer.data, scene.analyzer.model
    expected = model.createData()
    pin.forwardKinematics(model, expected, qs[5])
    assert np.array_equal(data.oMi[model.njoints - 1].homogeneous, expected.oMi[model.njoints - 1].homogeneous)


def test_touching_and_penetrating_undeclared_pairs_and_the_recent_pairs_cache(push):
    scene, _ = push
    point = scene.plan(0.0)
    box = placement_of(scene.analyzer, point.q, "box")
    half = np.array(panda_push_world().geometry.geometryObjects[-2].geometry.halfSide)
    cube = 0.005
    stop = Obstacle("stop", coal.Box(2 * cube, 2 * cube, 2 * cube), box * pin.SE3(np.eye(3), np.array([half[0] + cube, 0, 0])))
    analyzer = analyzer_with(stop)
    check = analyzer.kinematics_plan.generic[0][1].locate.check
    far = [scene.plan(s).q for s in (-0.08, -0.06)]
    assert_same(analyzer, far)  # the stop is no candidate: it is not among the recent pairs
    names = [f"{a}/{b}" for a, b in check.pairs.pairs]
    before = {names[k] for k in check.recent.tolist()}
    assert "box/stop" not in before
    # the box touches the stop at s = 0 and pushes into it at s = 0.002: tested after the loop
    batch, errors = assert_same(analyzer, [point.q, scene.plan(0.002).q, scene.plan(-0.06).q])
    assert batch.touching == {0: ("box/stop",)}
    assert list(errors) == [1] and isinstance(errors[1], PenetrationError)
    assert "box/stop" in {names[k] for k in check.recent.tolist()}  # the cache follows the last check
    # now tested as each configuration is placed: far from it the pair is apart, and not reported
    assert_same(analyzer, far + [point.q])
    assert_same(analyzer, far)
    assert "box/stop" not in {names[k] for k in check.recent.tolist()}


def test_pairs_with_several_points_are_located_one_configuration_at_a_time():
    scene = block_in_palm_geometry()
    (_, contacts), = scene.analyzer.kinematics_plan.generic
    assert contacts.locate.stacked(4) is None
    lo, hi = scene.default_range
    assert_same(scene.analyzer, [scene.plan(float(s)).q for s in np.linspace(lo, hi, 4)])
