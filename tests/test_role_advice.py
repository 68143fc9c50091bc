"""Efforts proposed by an LP over τ, and why a role search found nothing (jampin.advice.role_advice)."""

from __future__ import annotations

import numpy as np
import pytest
from test_compliance import wiping  # noqa: F401  (the UR5 wiping fixture)

from jampin import JamAnalyzer, Mode, Verdict
from jampin.advice.compliance import holding_efforts, search_roles
from jampin.advice.role_advice import propose_efforts
from jampin.scenes import panda_push, peg_in_hole
from jampin.scenes.panda_push import RIGHT_FINGER


def cone_slack(analyzer, c):
    """min over contacts of μ c_n − ‖c_t‖ (rolling) or c (sliding), recomputed from the intensities."""
    slack, start = np.inf, 0
    for mode, mu in zip(analyzer.modes, analyzer.mu):
        count = 1 if mode is Mode.SLIDING else (2 if analyzer.planar else 3)
        normal, tangential = c[start], c[start + 1 : start + count]
        slack = min(slack, normal if mode is Mode.SLIDING else min(normal, mu * normal - np.linalg.norm(tangential)))
        start += count
    return slack


@pytest.fixture(scope="module")
def push():
    scene = panda_push()
    return scene, scene.plan(0.0)


def test_a_grip_from_zero(push):
    scene, point = push
    analyzer = scene.analyzer
    loose = analyzer.analyze(point.q, point.v_plan, {RIGHT_FINGER: 0.0}, point.jammed)
    assert loose.failure is not None and loose.failure.condition == 3
    proposal = propose_efforts(analyzer, point.q, point.v_plan, {RIGHT_FINGER: 0.0}, point.jammed)
    assert proposal.reason == "" and set(proposal.tau) == {RIGHT_FINGER}
    assert proposal.tau[RIGHT_FINGER] < 0.0  # the right finger squeezes
    result = proposal.result
    assert result.failure is None and result.verdict is Verdict.IMPOSSIBLE and result.verify()
    assert cone_slack(analyzer, result.intensities) >= proposal.slack * (1 - 1e-6) > 0
    again = analyzer.analyze(point.q, point.v_plan, proposal.tau, point.jammed)
    np.testing.assert_allclose(again.intensities, result.intensities)


def test_no_proposal_within_tight_limits(push):
    scene, point = push
    proposal = propose_efforts(scene.analyzer, point.q, point.v_plan, {RIGHT_FINGER: 0.0}, point.jammed, limit=1e-3)
    assert proposal.tau is None and "no efforts with |tau| <= {'panda_finger_joint2': 0.001}" in proposal.reason


def test_efforts_are_read_as_analyze_reads_them(push):
    """tau names are checked against the passive and effort joints, as analyze() checks them."""
    from jampin.exceptions import UnknownNameError

    scene, point = push
    with pytest.raises(UnknownNameError, match="panda_finger_jointX"):
        propose_efforts(scene.analyzer, point.q, point.v_plan, {"panda_finger_jointX": 0.0}, point.jammed)
    with pytest.raises(UnknownNameError, match="panda_joint1"):  # position-controlled: not an effort
        propose_efforts(scene.analyzer, point.q, point.v_plan, {"panda_joint1": 0.0}, point.jammed)


def test_planar_peg_moment():
    scene = peg_in_hole(moment=0.0, mu=0.3)
    point = scene.plan(0.2)
    proposal = propose_efforts(scene.analyzer, point.q, point.v_plan, {"peg_x": 0.0, "peg_rotation": 0.0})
    assert proposal.tau is not None and proposal.result.failure is None
    assert proposal.result.verdict is Verdict.POSSIBLE  # efforts never change the jamming matrix
    assert cone_slack(scene.analyzer, proposal.result.intensities) >= 0.1 * (1 - 1e-6)
    held = peg_in_hole(moment=proposal.tau["peg_rotation"], force_x=proposal.tau["peg_x"], mu=0.3)
    assert held.analyze(0.2).failure is None


def test_search_explains_why_nothing_was_found(wiping):  # noqa: F811
    model, contacts, q, v, _ = wiping
    lift = holding_efforts(model, contacts, q, v, [-5.0, -5.0])  # efforts that pull the tool off the table
    search = search_roles(model, contacts, q, v, tau=lift)
    assert search.best is None
    text = search.explain()
    assert "in 14 of 15, first-order stability condition 3 fails: tip_0 pulls (normal intensity -5 N)" in text
    assert "shoulder_lift_joint = -36.7" in text and "propose_efforts" in text
    assert text in search.summary()
    proposed = search_roles(model, contacts, q, v, tau=lift, propose_efforts=True)
    best = proposed.best
    assert best is not None and best.result.verify() and proposed.explain() == ""
    assert set(best.proposed_tau) == set(best.effort)
    analyzer = JamAnalyzer(model, contacts, best.roles)
    v_plan = {n: float(v[model.joints[model.getJointId(n)].idx_v]) for n in analyzer.position_labels}
    assert analyzer.analyze(q, v_plan, best.proposed_tau).verdict is Verdict.IMPOSSIBLE
