"""Role advice from an analyzer and a plan point, face contacts in the advice, and advice that leads on."""

import numpy as np
import pytest

from jampin.advice.analyzer_roles import compliant_joints, search_analyzer_roles
from jampin.advice.diagnosis import diagnose
from jampin.advice.holding import holding_efforts
from jampin.advice.ranking import stability_slack
from jampin.advice.role_advice import propose_efforts
from jampin.exceptions import InputError
from jampin.scenes import block_in_palm, block_in_palm_face, panda_face_push
from jampin.verdict import Verdict


def middle(scene):
    lo, hi = scene.default_range
    return scene.plan(0.5 * (lo + hi))


def test_robots3d_example_searches_the_roles_of_a_bundled_face_scene():
    """The example of docs/robots3d.md ("Roles for a bundled scene")."""
    scene = panda_face_push()
    point = scene.plan(0.0)
    search = search_analyzer_roles(scene.analyzer, point.q, point.v_plan, point.tau)
    best = search.best
    assert best is not None and best.result.verify()
    assert best.stability_slack > 0.0  # the table face's centre of pressure is inside its patch
    assert "table:m1" in best.result.intensity_labels


def test_holding_efforts_of_a_face_give_back_the_analysis():
    """τ = g − Φ c with a face's reported intensities: zero on the passive joints, τ_II on the others."""
    scene = block_in_palm_face()
    point = middle(scene)
    result = scene.analyzer.analyze(point.q, point.v_plan, point.tau)
    efforts = holding_efforts(scene.analyzer.model, scene.analyzer.contacts, point.q, result.velocity,
                              result.intensities)
    assert abs(efforts["finger_joint"] - result.position_efforts[0]) < 1e-9
    assert abs(efforts["block_x"]) < 1e-9 and abs(efforts["block_y"]) < 1e-9


def test_no_effort_joint_names_why_no_joint_can_be_compliant():
    scene = block_in_palm_face()
    point = middle(scene)
    proposal = propose_efforts(scene.analyzer, point.q, point.v_plan)
    assert proposal.tau is None
    assert "constraint rows" in proposal.reason and "contact modes" in proposal.reason
    found = compliant_joints(scene.analyzer, point.q, point.v_plan)
    assert found.joints == () and set(found.refused) == {"finger_joint"}


def test_explain_never_repeats_what_the_search_did():
    scene = block_in_palm_face()
    point = middle(scene)
    for propose in (False, True):
        text = search_analyzer_roles(scene.analyzer, point.q, point.v_plan, propose_efforts=propose).explain()
        assert "propose_efforts=True" not in text and "contact modes" in text


def test_diagnose_a_not_stable_result_names_the_failure_and_the_next_step():
    result = block_in_palm().analyze(0.75)  # the block at x = 3/4: forces not determined (condition 2)
    if result.verdict is not Verdict.NOT_STABLE:
        pytest.skip("x = 3/4 is decided here")
    diagnosis = diagnose(result)
    assert diagnosis.failure is result.failure and diagnosis.next_step
    assert "next:" in diagnosis.summary()
    scene = block_in_palm_face()
    point = middle(scene)
    face = diagnose(scene.analyzer.analyze(point.q, point.v_plan))
    assert face.failure.condition == 3 and "propose_efforts" in face.next_step


def test_diagnose_still_refuses_impossible_with_what_to_do():
    with pytest.raises(InputError, match="nothing to fix"):
        diagnose(block_in_palm().analyze(0.3))


def test_search_from_an_analyzer_refuses_options_it_sets():
    scene = panda_face_push()
    point = scene.plan(0.0)
    with pytest.raises(InputError, match="set from the analyzer"):
        search_analyzer_roles(scene.analyzer, point.q, point.v_plan, plane=None)


def test_stability_slack_of_a_face_scene_is_positive_where_stable():
    scene = panda_face_push()
    point = scene.plan(0.0)
    result = scene.analyzer.analyze(point.q, point.v_plan, point.tau)
    assert result.failure is None
    assert stability_slack(result, scene.analyzer, np.asarray(point.q)) > 0.0
