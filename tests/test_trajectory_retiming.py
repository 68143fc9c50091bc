"""Retimed trajectories get the verdicts of the same samples timed uniformly (real toppra, real scenes).

A trajectory generator starts and ends at rest, where the time derivative is rounding
noise; check_trajectory takes its directions from the path's geometry, so the verdict at
each sample depends on where the sample lies on the path, not on when it is reached.
"""

from __future__ import annotations

import numpy as np
import pytest

from jampin import InputError, check_trajectory
from jampin.exceptions import UnknownNameError
from jampin.scenes import block_in_palm, panda_push
from jampin.scenes.panda_push import ARM_JOINTS, RIGHT_FINGER

ta = pytest.importorskip("toppra", reason="toppra is not installed (pip install 'jampin[test]')")
from toppra import algorithm, constraint  # noqa: E402

SAMPLES = 41
GRIP = 10.0  # [N], panda_push's default
#: Franka Emika Panda joint acceleration limits [rad/s²] (Franka Control Interface specification);
#: example-robot-data's URDF carries velocity limits only.
PANDA_ACCELERATION = np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])


@pytest.fixture(scope="module")
def push():
    """The Panda push over its default range: the scene, path parameters s [m], samples q (T, nq)."""
    scene = panda_push()
    lo, hi = scene.default_range
    s = np.linspace(lo, hi, SAMPLES)
    q = np.array([scene.plan(float(value)).q for value in s])
    return scene, s, q


@pytest.fixture(scope="module")
def toppra_timing(push):
    """toppra's retiming of the push under the Panda's limits: times [s] at the samples, and
    the planner's joint velocities there (q'(s) ṡ: exactly zero at both ends)."""
    scene, s, q = push
    model = scene.analyzer.model
    arm = [model.joints[model.getJointId(name)].idx_q for name in ARM_JOINTS]
    path = ta.SplineInterpolator(s, q[:, arm])
    speed = model.velocityLimit[arm]
    limits = [
        constraint.JointVelocityConstraint(np.column_stack([-speed, speed])),
        constraint.JointAccelerationConstraint(np.column_stack([-PANDA_ACCELERATION, PANDA_ACCELERATION])),
    ]
    problem = algorithm.TOPPRA(limits, path, gridpoints=s)
    _, sd, _, _ = problem.compute_parameterization(0.0, 0.0, return_data=True)
    assert sd[0] == 0.0 and sd[-1] == 0.0 and np.all(sd[1:-1] > 0)  # rest to rest
    times = np.concatenate([[0.0], np.cumsum(2.0 * np.diff(s) / (sd[1:] + sd[:-1]))])  # constant s̈ per step
    velocities = np.zeros((len(s), model.nv))
    arm_v = [model.joints[model.getJointId(name)].idx_v for name in ARM_JOINTS]
    velocities[:, arm_v] = path(s, 1) * sd[:, None]
    return times, velocities


def verdicts(report):
    return [verdict.value for verdict in report.verdicts]


@pytest.fixture(scope="module")
def uniform_push(push):
    scene, s, q = push
    return check_trajectory(scene.analyzer, q, times=(s - s[0]) / 0.05, tau={RIGHT_FINGER: -GRIP})


def test_toppra_retiming_keeps_every_verdict(push, toppra_timing, uniform_push):
    scene, _, q = push
    times, _ = toppra_timing
    retimed = check_trajectory(scene.analyzer, q, times=times, tau={RIGHT_FINGER: -GRIP})
    assert verdicts(retimed) == verdicts(uniform_push)
    assert retimed.first_unsafe is None  # before: the last sample, at rest, "not-stable"
    cosine = np.sum(retimed.velocities * uniform_push.velocities, axis=1) / (
        np.linalg.norm(retimed.velocities, axis=1) * np.linalg.norm(uniform_push.velocities, axis=1)
    )
    np.testing.assert_allclose(cosine, 1.0, atol=1e-9)  # the same directions at every sample, ends included


def test_the_planners_velocities_give_the_same_verdicts_at_any_scale(push, toppra_timing, uniform_push):
    """toppra's own velocities (zero at both ends: there the path's direction is used), scaled by 1e-3 … 1e3."""
    scene, _, q = push
    times, velocities = toppra_timing
    assert np.all(velocities[[0, -1]] == 0.0)
    for scale in (1e-3, 1.0, 1e3):
        report = check_trajectory(scene.analyzer, q, times=times, tau={RIGHT_FINGER: -GRIP}, velocities=scale * velocities)
        assert verdicts(report) == verdicts(uniform_push), scale
    model = scene.analyzer.model
    by_name = {}
    for j in range(1, model.njoints):
        joint = model.joints[j]
        column = velocities[:, joint.idx_v : joint.idx_v + joint.nv]
        by_name[model.names[j]] = column[:, 0] if joint.nv == 1 else column
    report = check_trajectory(scene.analyzer, q, times=times, tau={RIGHT_FINGER: -GRIP}, velocities=by_name)
    assert verdicts(report) == verdicts(uniform_push)


def block_samples(x: np.ndarray) -> np.ndarray:
    """The paper's block in the palm (§4.1) at block positions x [m]; the finger on its top-left corner."""
    return np.column_stack([x, 0 * x, 1 + 0 * x, 0 * x, np.arctan2(1.0, x)])


@pytest.mark.parametrize(("samples", "x_end"), [(50, 1.0), (11, 0.7), (50, 0.7)])
def test_block_in_palm_from_rest_keeps_every_verdict(samples, x_end):
    """The same block positions timed uniformly, by constant acceleration from rest and by constant
    deceleration to rest (before, that rest flipped the last sample at x = 0.7 to not-stable)."""
    analyzer = block_in_palm().analyzer
    u = np.linspace(0.0, 1.0, samples)
    q = block_samples(0.3 + (x_end - 0.3) * u)
    uniform = check_trajectory(analyzer, q, times=u)
    from_rest = check_trajectory(analyzer, q, times=np.sqrt(u))  # x = 0.3 + (x_end − 0.3) t²
    to_rest = check_trajectory(analyzer, q, times=1.0 - np.sqrt(1.0 - u))  # at rest at t = 1
    assert verdicts(from_rest) == verdicts(uniform) == verdicts(to_rest)
    expected = {"impossible", "not-stable"} if x_end > 0.75 else {"impossible"}  # Φ_I singular at x = 3/4
    assert set(verdicts(uniform)) == expected


def test_a_rest_to_rest_callable_agrees_with_the_samples():
    """x(t) = 0.3 + 0.7 (3t² − 2t³): at rest at both ends of t_range."""
    analyzer = block_in_palm().analyzer

    def path(t: float) -> np.ndarray:
        return block_samples(np.array([0.3 + 0.7 * (3 * t * t - 2 * t**3)]))[0]

    t = np.linspace(0.0, 1.0, 21)
    report = check_trajectory(analyzer, path, t_range=(0.0, 1.0), times=t, tol=1e-3)
    x = np.array([report.configurations[i][0] for i in range(len(report.times))])
    samples = check_trajectory(analyzer, block_samples(x), times=np.arange(len(x), dtype=float))
    assert verdicts(report) == verdicts(samples)
    assert report.verdicts[0].value == "impossible" and report.verdicts[-1].value == "not-stable"


def test_bad_velocities_are_named(push, toppra_timing):
    scene, _, q = push
    times, velocities = toppra_timing
    analyzer = scene.analyzer
    with pytest.raises(InputError, match=r"velocities: expected shape \(41, 15\)"):
        check_trajectory(analyzer, q, times=times, velocities=velocities[:, :7])
    bad = velocities.copy()
    bad[3, 2] = np.inf
    with pytest.raises(InputError, match=r"velocities: joint 'panda_joint3' at sample 3 .* is inf"):
        check_trajectory(analyzer, q, times=times, velocities=bad)
    with pytest.raises(UnknownNameError, match="unknown joint 'elbow'"):
        check_trajectory(analyzer, q, times=times, velocities={"elbow": velocities[:, 0]})
    with pytest.raises(InputError, match="velocities: only sampled configurations"):
        check_trajectory(analyzer, lambda t: q[0], t_range=(0.0, 1.0), velocities=velocities)
