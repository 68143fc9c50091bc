"""The one-configuration views agree with the analysis: same kinematics, same Φ and M."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import pushed_box

from jampin.advice.compliance import scaled_conditioning
from jampin.analysis.constraints import constraint_matrix
from jampin.analysis.stack import ConfigurationStack
from jampin.analysis.stacked_analysis import configuration_view
from jampin.analysis.statics import wrench_matrix
from jampin.contacts.kinematics import contact_kinematics
from jampin.plan.friction import analyze_point, friction_dependence, with_friction
from jampin.plan.plan_point import PlanPoint
from jampin.scenes import block_in_palm, block_in_palm_geometry


@pytest.fixture(scope="module")
def scenes():
    """Rigid explicit contacts (block in palm) and coal geometry contacts (the same block)."""
    return {"explicit": block_in_palm(), "geometry": block_in_palm_geometry()}


@pytest.mark.parametrize("name", ["explicit", "geometry"])
def test_contact_kinematics_is_the_analyzers_kinematics(scenes, name):
    scene = scenes[name]
    analyzer = scene.analyzer
    points = [scene.plan(s) for s in np.linspace(*scene.default_range, 5)]
    qs = np.array([p.q for p in points])
    stacked = analyzer.kinematics_plan.evaluate(analyzer.model, analyzer.data, qs)
    for i, q in enumerate(qs):
        one = contact_kinematics(analyzer.model, analyzer.model.createData(), q, analyzer.bound_contacts)
        np.testing.assert_array_equal(one.points, stacked.points[i])
        np.testing.assert_array_equal(one.normals, stacked.normals[i])
        np.testing.assert_array_equal(one.jacobians, stacked.jacobians[i])
        view = configuration_view(analyzer.setup, q)
        np.testing.assert_array_equal(view.jacobians[0], stacked.jacobians[i])
        np.testing.assert_array_equal(view.gravity[0], stacked.gravity[i])


@pytest.mark.parametrize("name", ["explicit", "geometry"])
def test_the_view_holds_the_analysis_arrays(scenes, name):
    """A v = 0 for the analysis's velocity and τ + Φ c = g for its intensities and efforts;
    the one-configuration helpers (constraint_matrix, wrench_matrix) give the same A and Φ."""
    scene = scenes[name]
    analyzer = scene.analyzer
    one, two, m = analyzer.partition.group_one, analyzer.partition.group_two, analyzer.layout.rows
    for s in (0.3, 0.5):
        point = scene.plan(s)
        result = analyze_point(analyzer, point)
        view = configuration_view(analyzer.setup, point.q, result.sliding_directions)
        constraints, phi, gravity = view.constraints[0], view.wrenches[0, :, :m], view.gravity[0]
        scale = np.abs(constraints) @ np.abs(result.velocity)
        assert np.all(np.abs(constraints @ result.velocity) <= 1e-12 * scale.max())
        tau = np.zeros(analyzer.model.nv)
        tau[one] = analyzer.efforts(point.tau)
        tau[two] = result.position_efforts
        np.testing.assert_allclose(tau + phi @ result.intensities, gravity, atol=1e-10 * np.abs(gravity).max())
        kinematics = contact_kinematics(analyzer.model, analyzer.model.createData(), point.q, analyzer.bound_contacts)
        np.testing.assert_array_equal(constraint_matrix(kinematics, analyzer.modes, analyzer.plane), constraints)
        np.testing.assert_array_equal(
            wrench_matrix(kinematics, analyzer.modes, analyzer.mu, result.sliding_directions, analyzer.plane), phi
        )
        assert all(np.isfinite(scaled_conditioning(analyzer, point.q, result)))


def test_friction_dependence_is_the_analysis_at_every_mu():
    """c(μ) and X E_J M(μ) from the dependence equal the analyzer's at the same μ, to rounding
    (the analysis runs compiled, the dependence in numpy; a stack of μ may also sum in
    another order); planar block and 3D pushed box."""
    block = block_in_palm()
    analyzer, q = pushed_box()
    cases = [(block.analyzer, block.plan(0.3)), (analyzer, PlanPoint(q, {"pusher_joint": 1.0}))]
    for analyzer, point in cases:
        nominal = analyze_point(analyzer, point)
        dependence = friction_dependence(analyzer, point, nominal)
        mus = np.vstack([analyzer.mu, np.random.default_rng(5).uniform(0.05, 0.9, (3, len(analyzer.mu)))])
        values = dependence.evaluate(mus)
        for mu, intensities, matrix in zip(mus, values["intensities"], values["matrix"]):
            reference = analyze_point(with_friction(analyzer, mu), point)
            alone = dependence.evaluate(mu[None])
            for mine, theirs in (
                (alone["intensities"][0], reference.intensities), (alone["matrix"][0], reference.jamming_matrix.values),
                (intensities, reference.intensities), (matrix, reference.jamming_matrix.values),
            ):
                np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-14 * np.abs(theirs).max())
        own = dependence.evaluate(analyzer.mu[None])["matrix"][0]
        np.testing.assert_allclose(own, nominal.jamming_matrix.values, rtol=0, atol=1e-14 * np.abs(own).max())


def test_friction_replaced_contacts_keep_their_rigid_placement():
    """with_friction keeps the bound contacts' placements, so it is the same analysis exactly."""
    scene = block_in_palm()
    copy = with_friction(scene.analyzer, scene.analyzer.mu)
    assert not copy.kinematics_plan.generic
    for s in (0.3, 0.5, 0.76):
        point = scene.plan(s)
        a, b = analyze_point(scene.analyzer, point), analyze_point(copy, point)
        assert a.verdict is b.verdict
        np.testing.assert_array_equal(a.intensities, b.intensities)


def test_stack_keep_drops_from_every_array_carried():
    stack = ConfigurationStack(5, points=np.arange(15.0).reshape(5, 3), gravity=np.arange(5.0))
    assert stack.rows == slice(None) and len(stack) == 5
    stack.add(velocity=np.arange(10.0).reshape(5, 2))
    stack.keep(np.array([True, False, True, True, False]))
    np.testing.assert_array_equal(stack.index, [0, 2, 3])
    np.testing.assert_array_equal(stack.rows, [0, 2, 3])
    np.testing.assert_array_equal(stack.gravity, [0.0, 2.0, 3.0])
    np.testing.assert_array_equal(stack.points[:, 0], [0.0, 6.0, 9.0])
    np.testing.assert_array_equal(stack.velocity[:, 1], [1.0, 5.0, 7.0])
    stack.drop([1], carry=("gravity", "velocity"))
    assert not hasattr(stack, "points")
    np.testing.assert_array_equal(stack.index, [0, 3])
    np.testing.assert_array_equal(stack.gravity, [0.0, 3.0])
    np.testing.assert_array_equal(stack.velocity[:, 0], [0.0, 6.0])


def test_contact_kinematics_raises_what_locate_raises(scenes):
    """A vertex off its face: the view raises the contact's own error (as locate() does)."""
    from jampin import ContactError

    analyzer = scenes["explicit"].analyzer
    q = scenes["explicit"].plan(0.3).q.copy()
    q[1] = 0.01  # the block lifted off the palm
    with pytest.raises(ContactError, match="vertex is 0.01 m away from the face"):
        contact_kinematics(analyzer.model, analyzer.model.createData(), q, analyzer.bound_contacts)
    with pytest.raises(ContactError, match="vertex is 0.01 m away from the face"):
        configuration_view(analyzer.setup, q)
