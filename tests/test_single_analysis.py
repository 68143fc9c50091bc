"""The single analysis (``JamAnalyzer.analyze`` of rigid point contacts) equals the batch of one.

:class:`jampin.analysis.single_analysis.SingleAnalysis` answers the usual configuration
without a batch; the batched path (``analyze_points``, the same kernels and decision with a
batch's bookkeeping) is the reference here. Every field must be bit for bit the same: the
single path is a shortcut, not another analysis.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import jampin.scenes
from jampin import JampinError, Tolerances, Verdict
from jampin.plan.plan_point import PlanPoint

SCENES = [
    "block_in_palm", "block_in_palm_geometry", "peg_in_hole", "stacked_boxes", "allegro_ball", "panda_push",
    "panda_peg_in_hole",
]
ARRAYS = ("velocity", "sliding_directions", "intensities", "position_efforts", "witness", "certificate")
VALUES = ("verdict", "contact_names", "intensity_labels", "margin", "proof_value", "method", "solver_status",
          "conditioning", "tolerances", "exact", "undeclared_touching", "jammed_joints", "left_out")


def same_bits(a, b) -> bool:
    """Equal arrays, NaN where NaN, bit for bit (or both None)."""
    if a is None or b is None:
        return a is None and b is None
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def assert_same_result(single, batched) -> None:
    for name in ARRAYS:
        assert same_bits(getattr(single, name), getattr(batched, name)), name
    for name in VALUES:
        ours, theirs = getattr(single, name), getattr(batched, name)
        both_nan = isinstance(ours, float) and isinstance(theirs, float) and math.isnan(ours) and math.isnan(theirs)
        assert ours == theirs or both_nan, (name, ours, theirs)
    ours, theirs = single.jamming_matrix, batched.jamming_matrix
    assert (ours is None) == (theirs is None)
    if ours is not None:
        assert same_bits(ours.values, theirs.values) and same_bits(ours.row_scale, theirs.row_scale)
        assert (ours.rows, ours.columns, ours.n_y) == (theirs.rows, theirs.columns, theirs.n_y)
    assert repr(single.failure) == repr(batched.failure)
    assert single.explain() == batched.explain()
    assert single.verify() == batched.verify()


def points_of(scene, count: int = 24) -> list[PlanPoint]:
    lo, hi = scene.default_range
    return [scene.plan(float(s)) for s in np.linspace(lo, hi, count)]


def answered(analyzer, point: PlanPoint) -> bool:
    """Whether the single path itself answered ``point`` (not the batch of one behind it)."""
    import time

    inputs = analyzer._point(point.q, point.v_plan, point.tau, point.jammed)
    return analyzer._single.analyze(analyzer.setup, *inputs, time.perf_counter()) is not None


@pytest.mark.parametrize("name", SCENES)
def test_single_equals_batch_of_one(name):
    scene = getattr(jampin.scenes, name)()
    analyzer = scene.analyzer
    assert analyzer._single is not None, "a compiled analyzer has the single path"
    verdicts, handled = set(), 0
    for point in points_of(scene):
        try:
            batched = analyzer.analyze_points([point]).result(0)
        except JampinError as error:  # the same error either way
            with pytest.raises(type(error)):
                analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)
            continue
        single = analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)
        assert_same_result(single, batched)
        verdicts.add(single.verdict)
        handled += answered(analyzer, point)
    assert handled > 0, f"{name}: the single path answered no configuration"
    assert verdicts, f"{name}: no configuration analysed"


def test_block_in_palm_answers_impossible_and_cone_failures():
    """Both halves of the push (impossible, then condition 3 fails) come from the single path."""
    scene = jampin.scenes.block_in_palm()
    verdicts = set()
    for point in points_of(scene, 16):
        assert answered(scene.analyzer, point)
        verdicts.add(scene.analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed).verdict)
    assert verdicts == {Verdict.IMPOSSIBLE, Verdict.NOT_STABLE}


@pytest.mark.parametrize("jammed", [None, "each", "moving"])
def test_policies_and_named_joints(jammed):
    scene = jampin.scenes.peg_in_hole()
    analyzer = scene.analyzer
    for point in points_of(scene, 12):
        batched = analyzer.analyze_points([PlanPoint(point.q, point.v_plan, point.tau, jammed)]).result(0)
        assert_same_result(analyzer.analyze(point.q, point.v_plan, point.tau, jammed), batched)
    names = list(analyzer.partition.joints_with_role(jampin.Role.POSITION))
    for point in points_of(scene, 6):
        batched = analyzer.analyze_points([PlanPoint(point.q, point.v_plan, point.tau, names[:1])]).result(0)
        assert_same_result(analyzer.analyze(point.q, point.v_plan, point.tau, names[:1]), batched)


def test_still_joint_and_exact_check_fall_back_or_agree():
    """A joint that stands still (left out by the kernel) and ``require_exact`` (the rational check)."""
    scene = jampin.scenes.peg_in_hole()
    analyzer = scene.analyzer
    exact = analyzer.with_tolerances(Tolerances(require_exact=True))
    for point in points_of(scene, 8):
        v_plan = {name: value * (1e-12 if i else 1.0) for i, (name, value) in enumerate(point.v_plan.items())}
        for who in (analyzer, exact):
            try:
                batched = who.analyze_points([PlanPoint(point.q, v_plan, point.tau, None)]).result(0)
            except JampinError:
                continue
            assert_same_result(who.analyze(point.q, v_plan, point.tau, None), batched)


def test_results_do_not_share_the_buffers():
    """A result keeps its numbers after the analyzer's next calls (the single path reuses its buffers)."""
    scene = jampin.scenes.block_in_palm()
    analyzer = scene.analyzer
    first_point, *others = points_of(scene, 16)
    first = analyzer.analyze(first_point.q, first_point.v_plan)
    kept = {name: np.copy(getattr(first, name)) for name in ("velocity", "intensities", "position_efforts",
                                                             "certificate")}
    matrix = analyzer.analyze_points([first_point]).result(0).jamming_matrix.values
    for point in others:
        analyzer.analyze(point.q, point.v_plan)
    for name, value in kept.items():
        assert same_bits(getattr(first, name), value), name
    assert same_bits(first.jamming_matrix.values, matrix)  # made on first read, after the other calls
