"""check_trajectory on the paper's block-in-palm push (§4.1): the block from x = 0.3 to 1.0 in 1 s.

The finger stays on the block's top-left corner, so its angle is atan2(α, x); the
paper's analysis gives jamming impossible for x < 3/4, where Φ_I becomes singular,
and a contact pulls beyond it: the verdict changes at t* = 0.45/0.7 s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import jampin
from jampin import InputError, Verdict, check_trajectory
from jampin.scenes import block_in_palm
from jampin.scenes.block_in_palm import block_in_palm_contacts, slider_finger_model
from jampin.trajectory.check import Phase

T_STAR = 0.45 / 0.7  # x(t*) = 3/4


def block_x(t):
    return 0.3 + 0.7 * np.asarray(t, dtype=float)


def push(t: float) -> np.ndarray:
    x = 0.3 + 0.7 * t
    return np.array([x, 0.0, 1.0, 0.0, math.atan2(1.0, x)])


def push_samples(t: np.ndarray) -> np.ndarray:
    return np.array([push(float(value)) for value in t])


@pytest.fixture(scope="module")
def analyzer():
    return block_in_palm().analyzer


@pytest.fixture(scope="module")
def uneven_times():
    rng = np.random.default_rng(7)
    return np.concatenate([[0.0], np.sort(rng.uniform(0.0, 1.0, 60)), [1.0]])


def test_callable_path_finds_the_change_to_1e_7(analyzer):
    report = check_trajectory(analyzer, push, t_range=(0.0, 1.0))
    assert report.source == "path"
    assert abs(report.first_unsafe - T_STAR) < 1e-7
    assert [i.verdict for i in report.intervals] == [Verdict.IMPOSSIBLE, Verdict.NOT_STABLE]
    first, second = report.intervals
    assert first.start == 0.0 and second.end == 1.0
    assert first.end < T_STAR <= second.start and second.start - first.end <= 1e-9
    x = block_x(report.times)
    verdicts = np.array([v.value for v in report.verdicts])
    assert np.all(verdicts[x < 0.75 - 1e-9] == "impossible")
    assert np.all(verdicts[x > 0.75 + 1e-9] == "not-stable")
    assert all(r.verify() for r, v in zip(report.results, report.verdicts) if v is Verdict.IMPOSSIBLE)


def test_velocities_come_from_the_path(analyzer):
    report = check_trajectory(analyzer, push, t_range=(0.0, 1.0), times=np.linspace(0.0, 1.0, 11))
    x = block_x(report.times)
    finger = analyzer.model.joints[analyzer.model.getJointId("finger_joint")].idx_v
    np.testing.assert_allclose(report.velocities[:, finger], -0.7 / (1.0 + x**2), rtol=1e-8)
    np.testing.assert_allclose(report.velocities[:, 0], 0.7, rtol=1e-8)  # block x, body-local, no rotation
    np.testing.assert_allclose(report.velocities[:, 1:3], 0.0, atol=1e-8)
    np.testing.assert_allclose(report.configurations, push_samples(report.times))


def test_uneven_samples_bracket_the_change(analyzer, uneven_times):
    report = check_trajectory(analyzer, push_samples(uneven_times), times=uneven_times)
    assert report.source == "samples"
    np.testing.assert_array_equal(report.times, uneven_times)
    k = int(np.searchsorted(uneven_times, T_STAR))  # first sample at or after t*
    assert report.first_unsafe == uneven_times[k]
    assert uneven_times[k - 1] < T_STAR <= report.first_unsafe
    expected = [Verdict.IMPOSSIBLE if t < T_STAR else Verdict.NOT_STABLE for t in uneven_times]
    assert list(report.verdicts) == expected
    assert report.intervals[0].end == uneven_times[k - 1] and report.intervals[1].start == uneven_times[k]
    # the sampled velocities agree with the path's derivative to second order in the spacing
    finger = analyzer.model.joints[analyzer.model.getJointId("finger_joint")].idx_v
    x = block_x(uneven_times)
    np.testing.assert_allclose(report.velocities[:, finger], -0.7 / (1.0 + x**2), rtol=2e-2)


def test_samples_played_backwards_follow_the_reversed_velocities(analyzer, uneven_times):
    forward = check_trajectory(analyzer, push_samples(uneven_times), times=uneven_times)
    backward_times = 1.0 - uneven_times[::-1]
    backward = check_trajectory(analyzer, push_samples(uneven_times)[::-1], times=backward_times)
    np.testing.assert_allclose(backward.velocities, -forward.velocities[::-1], rtol=1e-9, atol=1e-12)
    # the verdicts are those of the reversed plan: the finger turning counterclockwise
    x = block_x(uneven_times)[::-1]
    q = push_samples(uneven_times)[::-1]
    reversed_plan = analyzer.analyze_batch(q, (0.7 / (1.0 + x**2))[:, None])
    assert backward.verdicts == reversed_plan.verdicts
    assert backward.verdicts != forward.verdicts[::-1]  # reversing the motion matters here


def test_samples_by_joint_name_equal_the_array(analyzer):
    t = np.linspace(0.0, 1.0, 9)
    q = push_samples(t)
    by_name = {"block_planar": q[:, :4], "finger_joint": q[:, 4]}
    a = check_trajectory(analyzer, q, times=t)
    b = check_trajectory(analyzer, by_name, times=t)
    assert a.verdicts == b.verdicts
    np.testing.assert_array_equal(a.velocities, b.velocities)


def test_a_batch_per_phase_not_a_loop(analyzer, monkeypatch):
    calls = []
    original = jampin.JamAnalyzer.analyze_batch

    def counted(self, *args, **kwargs):
        calls.append(len(args[0]))
        return original(self, *args, **kwargs)

    monkeypatch.setattr(jampin.JamAnalyzer, "analyze_batch", counted)
    monkeypatch.setattr(jampin.JamAnalyzer, "analyze", lambda *a, **k: pytest.fail("single analyze call"))
    t = np.linspace(0.0, 1.0, 200)
    check_trajectory(analyzer, push_samples(t), times=t)
    assert calls == [200]


def test_phases_use_their_own_analyzer(analyzer):
    slippery = block_in_palm(mu=0.2).analyzer
    t = np.linspace(0.0, 1.0, 41)
    q = push_samples(t)
    report = check_trajectory(analyzer, q, times=t, phases=[Phase(0.0), Phase(0.5, analyzer=slippery)])
    late = t >= 0.5
    np.testing.assert_array_equal(report.phases, late.astype(int))
    v_finger = (-0.7 / (1.0 + block_x(t) ** 2))[:, None]
    own = [analyzer.analyze_batch(q, v_finger).verdicts, slippery.analyze_batch(q, v_finger).verdicts]
    expected = tuple(own[int(k)][i] for i, k in enumerate(late))
    assert report.verdicts == expected
    assert own[0] != own[1]  # the phases differ, so the check can fail


def test_phase_boundary_of_a_callable_is_exact(analyzer):
    slippery = block_in_palm(mu=0.2).analyzer  # impossible all along this push
    report = check_trajectory(
        slippery, push, t_range=(0.0, 1.0), phases=[Phase(0.0), Phase(0.8, analyzer=analyzer)], tol=1e-9
    )
    assert [i.verdict for i in report.intervals] == [Verdict.IMPOSSIBLE, Verdict.NOT_STABLE]
    assert report.first_unsafe == 0.8 and report.intervals[0].end == 0.8 - 0.5e-9


def test_a_joint_standing_still_is_not_jammed():
    model = slider_finger_model()
    contacts = block_in_palm_contacts(0.5, 1.0, 2.0)
    analyzer = jampin.JamAnalyzer(
        model, contacts, roles={"slider": "position", "finger_joint": "position"}, plane="xy"
    )
    t = np.linspace(0.0, 1.0, 11)
    x = block_x(t)
    slider = np.where(t < 0.5, 0.0, 0.2 * (t - 0.5))  # the slider waits, then moves
    q = np.column_stack([slider, np.arctan2(1.0, x - slider), x, 0 * x, 1 + 0 * x, 0 * x])
    report = check_trajectory(analyzer, q, times=t, jammed=["slider", "finger_joint"])
    rows = [r.jamming_matrix.rows for r in report.results if r.jamming_matrix is not None]
    assert ("finger_joint",) in rows and ("slider", "finger_joint") in rows


def test_bad_input_is_named(analyzer):
    t = np.linspace(0.0, 1.0, 5)
    q = push_samples(t)
    with pytest.raises(InputError, match="strictly increasing"):
        check_trajectory(analyzer, q, times=t[::-1])
    with pytest.raises(InputError, match="t_range"):
        check_trajectory(analyzer, push)
    with pytest.raises(InputError, match=r"shape \(T, 5\)"):
        check_trajectory(analyzer, q[:, :4], times=t)
    bad = q.copy()
    bad[2, 2] = 2.0
    with pytest.raises(InputError, match="t = 0.5.*not normalized"):
        check_trajectory(analyzer, lambda s: bad[2] if s == 0.5 else push(s), t_range=(0.0, 1.0), times=t)
    still = q.copy()
    still[1:4] = q[1]  # a dwell: the middle sample stands still
    with pytest.raises(InputError, match="no position-controlled joint moves"):
        check_trajectory(analyzer, still, times=t)
    with pytest.raises(InputError, match="tol"):
        check_trajectory(analyzer, push, t_range=(0.0, 1.0), tol=0.0)
    with pytest.raises(InputError, match="phases"):
        check_trajectory(analyzer, q, times=t, phases=[Phase(0.5)])


def test_explain_names_the_first_unsafe_point(analyzer):
    report = check_trajectory(analyzer, push, t_range=(0.0, 1.0), tol=1e-6)
    text = report.explain()
    assert "impossible" in text and "not-stable" in text
    assert f"first unsafe at t = {report.first_unsafe:.9g} s" in text
    entries = report.matrix_entries()
    assert set(entries) == {"finger_joint/left_palm:z", "finger_joint/right_palm:z", "finger_joint/finger:z"}
    x03 = int(np.argmin(np.abs(block_x(report.times) - 0.3)))
    assert entries["finger_joint/left_palm:z"][x03] == pytest.approx(-2.4222, abs=1e-4)  # eq. (21)


def test_efforts_are_constant_within_a_phase(analyzer):
    t = np.linspace(0.0, 1.0, 5)
    with pytest.raises(InputError, match="tau: efforts are constant within a phase"):
        check_trajectory(analyzer, push_samples(t), times=t, tau=np.zeros((5, 3)))
    with pytest.raises(InputError, match=r"phases\[1\].tau: efforts are constant"):
        check_trajectory(
            analyzer, push_samples(t), times=t, phases=[Phase(0.0), Phase(0.5, tau={"block_planar": np.zeros((5, 3))})]
        )
    moved = check_trajectory(analyzer, push_samples(t), times=t, tau={"block_planar": [0.0, 0.0, 0.0]})
    assert moved.verdicts == check_trajectory(analyzer, push_samples(t), times=t).verdicts
