"""Velocities from a path on the configuration manifold (free-flyer, planar, continuous joints)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from jampin import InputError
from jampin.exceptions import UnknownNameError
from jampin.trajectory.path import (
    configuration_samples,
    difference_step,
    path_velocities,
    sample_times,
    sample_velocities,
    velocity_samples,
)


@pytest.fixture(scope="module")
def model():
    """A free-flyer, a planar joint, a continuous joint and a revolute joint, in a chain."""
    model = pin.Model()
    parent = 0
    for joint, name in (
        (pin.JointModelFreeFlyer(), "free"),
        (pin.JointModelPlanar(), "planar"),
        (pin.JointModelRUBZ(), "wheel"),
        (pin.JointModelRY(), "elbow"),
    ):
        parent = model.addJoint(parent, joint, pin.SE3(np.eye(3), np.array([0.1, 0.0, 0.0])), name)
        model.appendBodyToJoint(parent, pin.Inertia.FromSphere(1.0, 0.1), pin.SE3.Identity())
    return model


TWIST = np.array([0.3, -0.2, 0.5, 1.1, -0.7, 2.0, 0.4, 0.1, -1.5, 4.0, 0.8])  # nv = 6 + 3 + 1 + 1


def uniform_motion(model, t):
    """A constant generalized velocity (a one-parameter subgroup: each step is TWIST · Δt exactly)."""
    q0 = pin.neutral(model)
    q0[11:13] = [np.cos(3.0), np.sin(3.0)]  # the wheel starts near π, so it wraps
    return np.array([pin.integrate(model, q0, TWIST * value) for value in t])


def test_uniform_motion_gives_its_velocity_for_uneven_samples(model):
    t = np.array([0.0, 0.05, 0.07, 0.2, 0.21, 0.5, 0.9, 1.0])
    q = uniform_motion(model, t)
    assert np.any(q[:, 12] < 0) and np.any(q[:, 12] > 0)  # the wheel passes π
    v = sample_velocities(model, t, q)
    np.testing.assert_allclose(v, np.tile(TWIST, (len(t), 1)), atol=1e-9)


def test_uniform_motion_from_a_callable(model):
    t = np.array([0.0, 0.3, 0.99999, 1.0])
    step = difference_step((0.0, 1.0), 1e-9)
    q, v = path_velocities(model, lambda s: uniform_motion(model, [s])[0], t, (0.0, 1.0), step)
    np.testing.assert_allclose(v, np.tile(TWIST, (len(t), 1)), atol=1e-7)
    np.testing.assert_allclose(q, uniform_motion(model, t))


def test_quadratic_motion_is_exact_and_odd_under_reversal(model):
    """Revolute coordinate θ(t) = 1 + 2t + 3t²: a straight line at any timing is exact."""
    t = np.array([0.0, 0.1, 0.35, 0.4, 0.8, 1.0])
    q = np.tile(pin.neutral(model), (len(t), 1))
    q[:, -1] = 1.0 + 2.0 * t + 3.0 * t**2
    v = sample_velocities(model, t, q)
    np.testing.assert_allclose(v[:, -1], 2.0 + 6.0 * t, atol=1e-12)
    np.testing.assert_allclose(v[:, :-1], 0.0, atol=1e-12)
    back = sample_velocities(model, 1.0 - t[::-1], q[::-1])
    np.testing.assert_allclose(back, -v[::-1], atol=1e-12)


def unit_rows(v):
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def test_any_retiming_keeps_every_direction(model):
    """The same samples (a curved motion on the group) timed uniformly, from rest to rest, and at random."""
    u = np.linspace(0.0, 1.0, 25)
    q = np.array([pin.integrate(model, pin.neutral(model), TWIST * x + np.sin(3 * x) * TWIST[::-1] * 0.3) for x in u])
    uniform = sample_velocities(model, u, q)
    rest_to_rest = 3 * u**2 - 2 * u**3  # zero speed at both ends
    rest_to_rest[1:-1] = np.interp(u[1:-1], rest_to_rest, u)  # times at which smoothstep passes each sample
    uneven = np.cumsum(np.random.default_rng(3).uniform(0.1, 2.0, len(u)))
    for times in (10.0 * rest_to_rest, np.sqrt(u), uneven):
        v = sample_velocities(model, times, q)
        np.testing.assert_allclose(unit_rows(v), unit_rows(uniform), atol=1e-12)
        assert np.all(np.isfinite(v)) and np.all(np.linalg.norm(v, axis=1) > 0)


def test_rest_ends_take_the_one_sided_direction_in_units_of_speed(model):
    """Constant acceleration from rest: the parabola's derivative at t = 0 is 0 (noise), the path's is not."""
    t = np.linspace(0.0, 1.0, 11)
    q = np.tile(pin.neutral(model), (len(t), 1))
    q[:, -1] = 0.5 * t**2
    q[:, 0] = -0.25 * t**2
    v = sample_velocities(model, t, q)
    direction = np.zeros(model.nv)
    direction[[0, -1]] = [-0.5, 1.0]
    np.testing.assert_allclose(unit_rows(v), np.tile(direction / np.linalg.norm(direction), (len(t), 1)), atol=1e-12)
    mean_speed = np.linalg.norm(q[1] - q[0]) / t[1]  # the mean speed over the first step
    assert np.linalg.norm(v[0]) == pytest.approx(mean_speed)
    np.testing.assert_allclose(v[1:, -1], t[1:], atol=1e-12)  # elsewhere the speed itself


def test_a_repeated_first_sample_looks_to_the_next_distinct_one(model):
    t = np.array([0.0, 0.1, 0.2, 0.3])
    q = uniform_motion(model, [0.0, 0.0, 0.1, 0.2])
    v = sample_velocities(model, t, q)
    np.testing.assert_allclose(unit_rows(v), np.tile(TWIST / np.linalg.norm(TWIST), (4, 1)), atol=1e-12)
    dwell = uniform_motion(model, [0.0, 0.1, 0.1, 0.1, 0.2])  # three equal samples: the middle one dwells
    v = sample_velocities(model, np.arange(5.0), dwell)
    assert np.all(v[2] == 0.0) and np.all(np.linalg.norm(v[[0, 1, 3, 4]], axis=1) > 0)


def test_a_rest_of_a_callable_takes_the_step_forward(model):
    """θ(t) = t²: at t = 0 the central difference is 0, so the direction is that of the step to t + h."""
    def path(x):
        q = pin.neutral(model)
        q[-1] = x * x
        return q

    step = difference_step((-1.0, 1.0), 1e-9)
    _, v = path_velocities(model, path, np.array([-1.0, 0.0, 0.5, 1.0]), (-1.0, 1.0), step)
    assert v[1, -1] == pytest.approx(step) and v[1, -1] > 0  # the mean velocity over [0, h]
    np.testing.assert_allclose(v[[0, 2, 3], -1], [-2.0, 1.0, 2.0], atol=1e-9)


def test_two_samples_give_the_secant(model):
    q = uniform_motion(model, [0.0, 0.5])
    np.testing.assert_allclose(sample_velocities(model, np.array([0.0, 0.5]), q), np.tile(TWIST, (2, 1)), atol=1e-12)


def test_difference_step_follows_the_tolerance():
    assert difference_step((0.0, 1.0), 1e-9) == pytest.approx(np.sqrt(1e-9))
    assert difference_step((0.0, 1.0), 1e-30) == pytest.approx(np.finfo(float).eps ** (1 / 3))
    assert difference_step((0.0, 2.0), 1.0) == pytest.approx(2e-3)


def test_malformed_samples_are_named(model):
    q = uniform_motion(model, [0.0, 0.5, 1.0])
    with pytest.raises(InputError, match=r"times: must be strictly increasing: t\[1\] = 0.5"):
        sample_times([0.0, 0.5, 0.5], 3)
    with pytest.raises(InputError, match=r"expected shape \(3,\)"):
        sample_times([0.0, 1.0], 3)
    with pytest.raises(InputError, match="at least 2 samples"):
        configuration_samples(model, q[:1])
    bad = q.copy()
    bad[1, 3] = 0.9
    with pytest.raises(InputError, match="sample 1 is not normalized"):
        configuration_samples(model, bad)
    with pytest.raises(UnknownNameError, match="unknown joint 'nope'.*valid names are: elbow, free"):
        configuration_samples(model, {"nope": q[:, 0]})
    with pytest.raises(InputError, match=r"no samples for joints \['planar', 'wheel', 'elbow'\]"):
        configuration_samples(model, {"free": q[:, :7]})
    with pytest.raises(InputError, match=r"trajectory\['elbow'\]: expected shape \(3, 1\)"):
        configuration_samples(
            model, {"free": q[:, :7], "planar": q[:, 7:11], "wheel": q[:, 11:13], "elbow": q[:2, 13]}
        )


def test_malformed_velocities_are_named(model):
    t = np.array([0.0, 0.5, 1.0])
    v = np.tile(TWIST, (3, 1))
    np.testing.assert_array_equal(velocity_samples(model, v, t), v)
    by_name = {"free": v[:, :6], "planar": v[:, 6:9], "wheel": v[:, 9], "elbow": v[:, 10]}
    np.testing.assert_array_equal(velocity_samples(model, by_name, t), v)
    with pytest.raises(InputError, match=r"velocities: expected shape \(3, 11\)"):
        velocity_samples(model, v[:, :10], t)
    with pytest.raises(UnknownNameError, match="unknown joint 'nope'"):
        velocity_samples(model, {"nope": v[:, 0]}, t)
    with pytest.raises(InputError, match=r"no velocities for joints \['elbow'\]"):
        velocity_samples(model, {k: by_name[k] for k in ("free", "planar", "wheel")}, t)
    with pytest.raises(InputError, match=r"velocities\['planar'\]: expected shape \(3, 3\)"):
        velocity_samples(model, by_name | {"planar": v[:2, 6:9]}, t)
    bad = v.copy()
    bad[1, 9] = np.nan
    with pytest.raises(InputError, match=r"joint 'wheel' at sample 1 \(t = 0.5 s\) is nan"):
        velocity_samples(model, bad, t)
    with pytest.raises(InputError, match="velocities"):
        velocity_samples(model, [["a"] * 11] * 3, t)
