"""Searching role partitions (jampin.advice.compliance) on a real UR5 wiping a table with a two-tip tool."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from jampin import InputError, JamAnalyzer, Tolerances, Verdict, VertexFaceContact
from jampin.advice.compliance import (
    assignment_count,
    holding_efforts,
    impossibility_margin,
    search_roles,
)
from jampin.exceptions import UnknownNameError
from jampin.scenes.robot_data import load_example_robot

PRESS = 5.0  # [N] per tool tip


@pytest.fixture(scope="module")
def wiping():
    """UR5 (example-robot-data) whose tool0 carries two tips sliding along +x on a table."""
    model = load_example_robot("ur_description/urdf/ur5_robot.urdf")
    data = model.createData()
    q = np.array([0.0, -1.2, 1.6, -1.97, -1.3, 0.3])  # tool tilted ~15 degrees: generic
    pin.framesForwardKinematics(model, data, q)
    tool = model.getFrameId("tool0")
    placement = data.oMf[tool]
    normal = tuple(placement.rotation @ np.array([0.0, 0.0, -1.0]))  # the table is the tool's face plane
    tips = [(0.03, 0.0, 0.05), (-0.03, 0.0, 0.05)]
    contacts = [
        VertexFaceContact(
            f"tip_{k}", "tool0", tip, "universe", normal, "sliding", 0.4,
            face_point=tuple(placement.act(np.array(tip))), touch_tolerance=1e-9,
        )
        for k, tip in enumerate(tips)
    ]
    jacobian = pin.computeFrameJacobian(model, data, q, tool, pin.LOCAL_WORLD_ALIGNED)
    along = np.array([1.0, 0.0, 0.0]) - np.array(normal) * normal[0]  # world x, in the table
    v = np.linalg.solve(jacobian, np.r_[0.1 * along / np.linalg.norm(along), 0.0, 0.0, 0.0])
    v[np.abs(v) < 1e-12 * np.abs(v).max()] = 0.0  # rounding-level speeds would count as jammed
    tau = holding_efforts(model, contacts, q, v, [PRESS, PRESS])
    return model, contacts, q, v, tau


# The plan translates the tool: shoulder_pan and wrist_3 then turn at 1.3e-4 and 6.3e-6 of the
# elbow's speed at the contacts. The default Tolerances.moving (1e-4) leaves wrist_3 out of E_J
# as standing still (test_default_leaves_the_slowest_joint_out); the search below keeps it in
# (moving=1e-6), so that it explores the partitions whose certificate needs wrist_3's row.
KEEP_WRIST_3 = Tolerances(moving=1e-6)


@pytest.fixture(scope="module")
def search(wiping):
    model, contacts, q, v, tau = wiping
    return search_roles(model, contacts, q, v, tau=tau, tolerances=KEEP_WRIST_3)


def test_default_leaves_the_slowest_joint_out(wiping):
    """With the default tolerance wrist_3 (6.3e-6 of the fastest joint's speed) stands still: the
    partition that wrist_3's row made impossible (wrist_1 + wrist_2 compliant) becomes possible,
    since a joint moving the contacts that slowly need not accrue an error of its planned sign."""
    model, contacts, q, v, tau = wiping
    roles = {n: "position" for n in model.names[1:]}
    roles.update(wrist_1_joint="effort", wrist_2_joint="effort")
    plan = {n: v[model.joints[model.getJointId(n)].idx_v] for n in roles if roles[n] == "position"}
    efforts = {n: tau[n] for n in ("wrist_1_joint", "wrist_2_joint")}
    default = JamAnalyzer(model, contacts, roles).analyze(q, plan, efforts)
    assert default.left_out == {"wrist_3_joint": "still"}
    assert default.verdict is Verdict.POSSIBLE and default.verify()
    kept = JamAnalyzer(model, contacts, roles, tolerances=KEEP_WRIST_3).analyze(q, plan, efforts)
    assert kept.left_out == {} and "wrist_3_joint" in kept.jammed_joints
    assert kept.verdict is Verdict.IMPOSSIBLE and kept.verify()


def test_tries_every_assignment_once(search):
    assert assignment_count(6, 2) == 15
    assert len(search.tried) == 15
    assert len({a.effort for a in search.tried}) == 15
    assert search.effort_coordinates == 2
    verdicts = ("impossible", "possible", "undetermined", "not-stable", "refused")
    assert sum(search.counts[k] for k in verdicts) == 15
    # The wrist_3 partitions are singular up to rounding (see below), so their verdicts follow the
    # rounding of the analysis (on main, q + 1e-12 turns one from possible to not-stable): count
    # them instead of pinning how many of them come out "impossible".
    noisy = sum(1 for a in search.tried if a.verdict is Verdict.IMPOSSIBLE and not a.well_conditioned)
    assert search.counts["impossible"] == len(search.impossible) + noisy
    assert len(search.impossible) > 0
    # measured: wrist_1 + wrist_2 compliant is the most robust partition (s* = 0.531), then
    # shoulder_pan + wrist_2 (0.054); the 12 others can jam
    assert [a.effort for a in search.impossible] == [
        ("wrist_1_joint", "wrist_2_joint"),
        ("shoulder_pan_joint", "wrist_2_joint"),
    ]
    # wrist_3 spins the tool about its face normal: compliant, it leaves A_I singular up to
    # rounding. The analyzer's condition number (columns scaled by each coordinate's reach at
    # the contacts) sees it: ~1e11 for four partitions (still below the 1e12 threshold, so
    # they are decided but not ranked) and past the threshold for wrist_2 + wrist_3 (not-stable)
    assert search.counts["ill-conditioned"] == 4
    assert {a.effort for a in search.tried if not a.well_conditioned} == {
        e for e in (a.effort for a in search.tried) if "wrist_3_joint" in e
    }
    wrist_3 = next(a for a in search.tried if a.effort == ("shoulder_pan_joint", "wrist_3_joint"))
    assert wrist_3.verdict is Verdict.IMPOSSIBLE and not wrist_3.well_conditioned
    assert wrist_3.conditioning[0] > 1e9 and wrist_3.result.conditioning.kinematics > 1e9


def test_impossible_assignments_reproduce_and_verify(wiping, search):
    model, contacts, q, v, tau = wiping
    for assignment in search.impossible:
        assert assignment.result.verify()
        analyzer = JamAnalyzer(model, contacts, assignment.roles, tolerances=KEEP_WRIST_3)
        position = analyzer.partition.joints_with_role("position")
        again = analyzer.analyze(
            q, {n: v[model.joints[model.getJointId(n)].idx_v] for n in position},
            {n: tau[n] for n in assignment.effort},
        )
        assert again.verdict is Verdict.IMPOSSIBLE
        # the holding efforts give every stable assignment the same intensities
        # to rounding amplified by the conditioning (up to ~1e5 for wrist_2 + wrist_3)
        rtol = 1e-10 * max(again.conditioning.kinematics, again.conditioning.statics, 100.0)
        np.testing.assert_allclose(again.intensities, [PRESS, PRESS], rtol=rtol)
        np.testing.assert_allclose(again.velocity, v, rtol=rtol, atol=rtol)


def test_ranked_by_impossibility_margin(search):
    margins = [a.impossibility_margin for a in search.impossible]
    assert margins == sorted(margins, reverse=True)
    assert all(m >= 0 for m in margins)
    assert margins[0] > 0.5  # a clearly robust partition exists (measured 0.5309)


def test_impossibility_margin_bounds_the_certificate(search):
    """s* is the best certificate's z-slack, so it is at least the result's certificate's.

    The result's certificate cancels the y-columns only up to its residual (≤ 1e-9), which
    in the near-degenerate elbow + wrist_2 partition (y-entries ~1e-7) buys ~2e-5 of z-slack.
    """
    for assignment in search.impossible:
        matrix = assignment.result.jamming_matrix
        weights = assignment.result.certificate * matrix.row_scale
        weights /= weights.sum()
        combined = matrix.normalized.T @ weights
        assert assignment.impossibility_margin >= -np.max(combined[matrix.n_y :]) - 1e-4


def test_impossibility_margin_on_small_matrices():
    # rows (y, z): [1, -1] and [-1, -1]: λ = (½, ½) cancels y, z-entry -1
    assert impossibility_margin(np.array([[1.0, -1.0], [-1.0, -1.0]]) / math.sqrt(2), 1) == pytest.approx(
        1 / math.sqrt(2), abs=1e-7
    )
    # one row with a y-entry: no certificate
    assert impossibility_margin(np.array([[0.6, -0.8]]), 1) == -np.inf


def test_caps_the_search(wiping):
    model, contacts, q, v, tau = wiping
    with pytest.raises(InputError, match=r"15 assignments \(C\(6, 2\)\) exceed limit=10"):
        search_roles(model, contacts, q, v, tau=tau, limit=10)


def test_refuses_a_plan_that_breaks_contact(wiping):
    model, contacts, q, v, tau = wiping
    data = model.createData()
    jacobian = pin.computeFrameJacobian(model, data, q, model.getFrameId("tool0"), pin.LOCAL_WORLD_ALIGNED)
    lifting = np.linalg.solve(jacobian, [0.0, 0.0, 0.1, 0.0, 0.0, 0.0])
    with pytest.raises(InputError, match="violates the contact constraints"):
        search_roles(model, contacts, q, lifting, tau=tau)


def test_names_are_checked(wiping):
    model, contacts, q, v, tau = wiping
    with pytest.raises(UnknownNameError, match="elbow_joint"):
        search_roles(model, contacts, q, v, candidates=["elbow"])
    with pytest.raises(InputError, match="both a candidate and fixed"):
        search_roles(model, contacts, q, v, candidates=["elbow_joint"], fixed={"elbow_joint": "position"})
