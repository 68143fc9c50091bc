"""Per-contact diagnosis (jampin.advice.diagnosis) on the stacked-boxes scene, cross-checked with HiGHS."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.optimize import linprog

from jampin import InputError, Tolerances, Verdict
from jampin.advice.diagnosis import diagnose, restricted_decision
from jampin.scenes import block_in_palm
from jampin.scenes.stacked_boxes import stacked_boxes

LOWER = ("lower_floor_left", "lower_floor_front", "lower_floor_back", "lower_fence_left", "lower_fence_right")
UPPER = ("upper_fence_left", "upper_fence_right")
BETWEEN = ("upper_on_lower_left", "upper_on_lower_front", "upper_on_lower_back")


def highs_margin(normalized: np.ndarray, n_y: int, columns: list[int]) -> float:
    """Independent margin LP (HiGHS): max t s.t. N_S c ≥ t, |c| ≤ 1, c_z ≥ 0."""
    sub = normalized[:, columns]
    k = sub.shape[1]
    n_y_sub = sum(1 for c in columns if c < n_y)
    bounds = [(-1, 1)] * n_y_sub + [(0, 1)] * (k - n_y_sub) + [(None, None)]
    a_ub = np.hstack([-sub, np.ones((sub.shape[0], 1))])
    result = linprog(np.r_[np.zeros(k), -1.0], A_ub=a_ub, b_ub=np.zeros(sub.shape[0]), bounds=bounds, method="highs")
    assert result.status == 0
    return -result.fun


@pytest.fixture(scope="module")
def scene():
    return stacked_boxes()


@pytest.fixture(scope="module")
def both(scene):
    """Both pushers jammed (the default E_J)."""
    result = scene.analyze(0.05)
    assert result.verdict is Verdict.POSSIBLE
    return result, diagnose(result)


def columns_of(result, subset):
    matrix = result.jamming_matrix
    return [matrix.columns.index(f"{n}:{d}") for d in ("y", "z") for n in subset]


def test_no_single_contact_jams_both_pushers(both):
    """A contact of one box sticking cannot load the other box's pusher against its error."""
    result, diagnosis = both
    assert diagnosis.stick_alone == ()
    for name in diagnosis.sliding:
        assert diagnosis.alone[name].verdict is Verdict.IMPOSSIBLE
        assert highs_margin(result.jamming_matrix.normalized, result.jamming_matrix.n_y, columns_of(result, [name])) <= 1e-9


def test_only_together_pairs(both):
    result, diagnosis = both
    together = {frozenset(s) for s in diagnosis.only_together}
    assert all(len(s) == 2 for s in together)
    # a lower-box contact with an upper-box contact (or a contact between the boxes) jams both
    assert frozenset({"lower_floor_left", "upper_fence_left"}) in together
    assert frozenset({"lower_pusher", "upper_pusher"}) in together
    # two contacts of the lower box alone never load the upper pusher
    assert not any(s <= set(LOWER) for s in together)
    assert len(together) == 45


def test_subset_verdicts_agree_with_highs_and_carry_proofs(both):
    result, diagnosis = both
    normalized, n_y = result.jamming_matrix.normalized, result.jamming_matrix.n_y
    tolerances = result.tolerances
    for subset, decision in diagnosis.decisions.items():
        columns = columns_of(result, subset)
        margin = highs_margin(normalized, n_y, columns)
        if decision.verdict is Verdict.POSSIBLE:
            sub = normalized[:, columns]
            assert np.min(sub @ decision.witness) >= tolerances.witness_margin
            assert decision.margin == pytest.approx(margin, abs=1e-6)
        else:
            assert decision.verdict is Verdict.IMPOSSIBLE
            assert margin <= 1e-9
            combined = normalized[:, columns].T @ decision.certificate
            half = len(columns) // 2
            assert np.abs(combined[:half]).sum() + np.maximum(combined[half:], 0).sum() <= tolerances.certificate_residual


def test_minimal_sets_are_minimal_and_fixes_work(both):
    result, diagnosis = both
    normalized, n_y = result.jamming_matrix.normalized, result.jamming_matrix.n_y
    for jamming in diagnosis.minimal_jamming_sets:
        for size in range(1, len(jamming)):
            for part in itertools.combinations(jamming, size):
                decision = restricted_decision(normalized, n_y, diagnosis.sliding, part, Tolerances())
                assert decision.verdict is Verdict.IMPOSSIBLE
    for fix in diagnosis.minimal_fixes:
        rest = tuple(n for n in diagnosis.sliding if n not in fix)
        decision = restricted_decision(normalized, n_y, diagnosis.sliding, rest, Tolerances())
        assert decision.verdict is Verdict.IMPOSSIBLE
        for member in fix:  # minimal: putting any member back makes jamming possible again
            back = tuple(n for n in diagnosis.sliding if n not in fix or n == member)
            decision = restricted_decision(normalized, n_y, diagnosis.sliding, back, Tolerances())
            assert decision.verdict is Verdict.POSSIBLE


def test_lower_pusher_alone(scene):
    """With only the lower pusher jammed, every contact can stick on its own."""
    point = scene.plan(0.05)
    result = scene.analyzer.analyze(point.q, point.v_plan, jammed=["pusher_lower_joint"])
    diagnosis = diagnose(result)
    assert set(diagnosis.stick_alone) == set(diagnosis.sliding)
    assert diagnosis.only_together == ()


def test_upper_pusher_alone(scene):
    """The upper pusher is loaded only by the upper box's contacts."""
    point = scene.plan(0.05)
    result = scene.analyzer.analyze(point.q, point.v_plan, jammed=["pusher_upper_joint"])
    diagnosis = diagnose(result)
    assert set(diagnosis.stick_alone) == set(UPPER + BETWEEN + ("upper_pusher",))
    assert diagnosis.minimal_fixes == (tuple(n for n in diagnosis.sliding if n in diagnosis.stick_alone),)


def test_refuses_impossible_results():
    result = block_in_palm().analyze(0.3)
    assert result.verdict is Verdict.IMPOSSIBLE
    with pytest.raises(InputError, match="verdict is impossible"):
        diagnose(result)


def test_caps_the_number_of_sliding_contacts(both):
    result, _ = both
    with pytest.raises(InputError, match="12 sliding contacts means up to 4095"):
        diagnose(result, max_sliding=10)


def test_peg_in_hole_the_corner_is_the_contact_to_fix():
    """Early in the Panda's two-point insertion only the hole's corner can stick and jam."""
    from jampin.scenes import panda_peg_in_hole

    scene = panda_peg_in_hole()
    for phi in (0.3, 0.2, 0.15):
        result = scene.analyze(phi)
        assert result.verdict is Verdict.POSSIBLE
        diagnosis = diagnose(result)
        assert diagnosis.stick_alone == ("corner",)
        assert diagnosis.alone["wall"].verdict is Verdict.IMPOSSIBLE
        assert diagnosis.minimal_fixes == (("corner",),)
        # the corner alone reaches the full margin: the wall adds nothing
        assert diagnosis.alone["corner"].margin == pytest.approx(result.margin, rel=1e-6)
