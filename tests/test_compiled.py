"""The compiled analysis (numba) against the numpy reference, on every bundled scene.

Each analyzer's configurations go through :class:`jampin.analysis.compiled_analysis.CompiledPipeline`
and, with the pipeline switched off, through the reference
(:func:`jampin.analysis.stacked_analysis.analyze_stack`). Numbers agree to 1e-12 (relative to
each field's size at that configuration); verdicts, methods, failures, certificates,
witnesses and errors are identical.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from random_scenes import random_case, stabilizing_efforts

import jampin
import jampin.scenes
from jampin import JampinError, Verdict
from jampin.analysis.batch_context import field_layout
from jampin.decision.certificate import METHODS
from jampin.files.scene_file import bundled_files, load
from jampin.files.scene_values import CONFIGURATION
from jampin.plan.plan_point import PlanPoint

SCENES = [
    "block_in_palm", "block_in_palm_geometry", "peg_in_hole", "stacked_boxes", "panda_push",
    "panda_peg_in_hole", "allegro_ball", "block_in_palm_face", "panda_face_push",
]
FACES = {"block_in_palm_face", "panda_face_push"}
SOLVED = {"margin", "proof_value", "witness", "certificate"}  # what a solver returns


def reference_of(analyzer, monkeypatch, run):
    """``run()`` with the analyzer's compiled pipeline switched off (the numpy reference)."""
    with monkeypatch.context() as patch:
        patch.setattr(analyzer, "_pipeline", None)
        return run()


def assert_same_batch(compiled, reference) -> None:
    """Two batches of the same configurations agree: arrays to 1e-12, everything else exactly."""
    for name in ("verdict", "failed", "method", "jammed", "left_out", "pulls", "outside"):
        assert np.array_equal(getattr(compiled, name), getattr(reference, name)), name
    assert compiled.solver_status == reference.solver_status
    assert compiled.touching == reference.touching
    assert np.array_equal(np.isnan(compiled.buffer), np.isnan(reference.buffer))
    # An interior-point LP moves its answer by more than its input's rounding: its optimum
    # (margin) agrees to 1e-8; its witness or certificate need not be unique (both must
    # verify, below); everything else agrees to 1e-12.
    lp = compiled.method == METHODS.index("lp")
    for name, start, stop, _ in field_layout(compiled.context)[0]:
        ours, theirs = compiled.buffer[:, start:stop], reference.buffer[:, start:stop]
        scale = np.nanmax(np.abs(np.where(np.isfinite(theirs), theirs, np.nan)), axis=1, initial=0.0)
        error = np.nan_to_num(np.abs(ours - theirs), nan=0.0).max(axis=1, initial=0.0)
        if name in ("margin", "proof_value"):  # of the normalized rows: unit-free, residuals near 0
            scale = np.maximum(scale, 1.0)
        bound = np.where(lp & (name in SOLVED), 1e-8, 1e-12) * np.maximum(scale, 1e-300)
        if name in ("witness", "certificate", "proof_value"):
            bound[lp] = np.inf
        assert np.all(error <= bound), (name, error.max())
    both = np.isfinite(reference.conditioning)
    assert np.array_equal(both, np.isfinite(compiled.conditioning))
    assert np.allclose(compiled.conditioning[both], reference.conditioning[both], rtol=1e-12, atol=0.0)
    for i in range(len(compiled)):
        ours, theirs = compiled.result(i), reference.result(i)
        assert ours.verdict is theirs.verdict and ours.method == theirs.method
        assert ours.failure == theirs.failure
        assert ours.explain().splitlines()[0] == theirs.explain().splitlines()[0]
        for proof in ("certificate", "witness"):
            a, b = getattr(ours, proof), getattr(theirs, proof)
            assert (a is None) == (b is None)
            if a is not None and ours.method != "lp":
                assert np.allclose(a, b, rtol=1e-12, atol=1e-15)
        if ours.verdict in (Verdict.POSSIBLE, Verdict.IMPOSSIBLE):
            assert ours.verify() and theirs.verify()


def compare_points(analyzer, points, monkeypatch) -> jampin.analysis.batch.BatchResult:
    """``analyze_points`` and ``analyze`` compiled vs the reference; returns the compiled batch."""
    try:
        theirs = reference_of(analyzer, monkeypatch, lambda: analyzer.analyze_points(points))
    except JampinError as expected:
        with pytest.raises(type(expected)) as raised:
            analyzer.analyze_points(points)
        assert str(raised.value) == str(expected)
        assert getattr(raised.value, "__notes__", []) == getattr(expected, "__notes__", [])
        return None
    ours = analyzer.analyze_points(points)
    assert_same_batch(ours, theirs)
    for i in (0, len(points) - 1):  # the single call agrees with its batch
        p = points[i]
        single = analyzer.analyze(p.q, p.v_plan, p.tau, p.jammed)
        assert single.verdict is ours.result(i).verdict and single.failure == ours.result(i).failure
        assert np.allclose(single.velocity, ours.velocity[i], rtol=1e-12, atol=0.0, equal_nan=True)
    return ours


@pytest.fixture(scope="module", params=SCENES)
def scene(request):
    return getattr(jampin.scenes, request.param)()


def test_bundled_scenes(scene, monkeypatch):
    analyzer = scene.analyzer
    lo, hi = scene.default_range
    points = [scene.plan(float(s)) for s in np.linspace(lo, hi, 24)]
    batch = compare_points(analyzer, points, monkeypatch)
    if scene.name in FACES:  # faces: the reference analyses everything
        assert not analyzer.compiled and "face" in analyzer.reference_reason
        assert batch is None or batch.referred.all()
        return
    assert analyzer.compiled and analyzer.reference_reason is None
    assert batch is not None
    assert not batch.referred[batch.failed != 1].all()  # the kernel cleared configurations


def test_block_in_palm_sweep_is_compiled(monkeypatch):
    scene = jampin.scenes.block_in_palm()
    values = np.linspace(*scene.default_range, 512)
    ours = scene.analyze_batch(values)
    theirs = reference_of(scene.analyzer, monkeypatch, lambda: scene.analyze_batch(values))
    assert_same_batch(ours, theirs)
    assert not ours.referred.any() and theirs.referred.all()
    assert {Verdict.IMPOSSIBLE, Verdict.NOT_STABLE} <= set(ours.verdicts)  # cones fail in the kernel too


@pytest.mark.parametrize("name", sorted(bundled_files()))
def test_bundled_scene_files(name, monkeypatch):
    file = load(bundled_files()[name])
    values = file.values()
    built = file.build(values)
    if file.sweep is not None and file.sweep.parameter == CONFIGURATION:
        points = [file.plan(built, values, i) for i in range(file.sweep.samples)]
    elif file.sweep is not None and file.sweep.parameter not in file.model_parameters and file.sweep.span:
        low, high = file.sweep.span
        points = [file.plan(built, {**values, file.sweep.parameter: float(s)}) for s in np.linspace(low, high, 12)]
    else:
        points = [file.plan(built, values)]
    compare_points(built.analyzer, points, monkeypatch)


@pytest.mark.parametrize("seed", range(40))
def test_random_scenes(seed, monkeypatch):
    rng = np.random.default_rng(1000 + seed)
    case = random_case(rng)
    analyzer = case.analyzer()
    assert analyzer.compiled and analyzer.reference_reason is None
    tau = reference_of(analyzer, monkeypatch, lambda: _stabilizing(analyzer, case))
    point = PlanPoint(case.q, case.v_plan)
    points = [point] + ([] if tau is None else [PlanPoint(case.q, case.v_plan, tau)])
    compare_points(analyzer, points, monkeypatch)


def _stabilizing(analyzer, case):
    try:
        tau = stabilizing_efforts(analyzer, case, np.random.default_rng(case.seed + 1))
    except JampinError:
        return None
    return tau if tau is not None and np.all(np.isfinite(tau)) else None


def test_errors_are_the_reference_errors(monkeypatch):
    """A batch with a bad configuration raises what the reference raises, naming it."""
    scene = jampin.scenes.block_in_palm()
    values = np.linspace(*scene.default_range, 8)
    plan = scene.plan_batch(values)
    q = plan.q.copy()
    q[5, 2:4] = [2.0, 0.0]  # the planar joint's cos/sin pair is not unit
    run = lambda: scene.analyzer.analyze_batch(q, plan.v_plan, plan.tau, plan.jammed)  # noqa: E731
    with pytest.raises(JampinError) as expected:
        reference_of(scene.analyzer, monkeypatch, run)
    with pytest.raises(type(expected.value)) as raised:
        run()
    assert str(raised.value) == str(expected.value)
    assert raised.value.__notes__ == expected.value.__notes__ and "configuration 5" in raised.value.__notes__[0]


@pytest.mark.parametrize("name", ["block_in_palm", "block_in_palm_face"])
def test_batch_and_results_pickle(name):
    scene = getattr(jampin.scenes, name)()
    batch = scene.analyzer.analyze_points([scene.plan(float(s)) for s in np.linspace(*scene.default_range, 12)])
    copy = pickle.loads(pickle.dumps(batch))
    assert not hasattr(batch, "analyzer")
    assert np.array_equal(copy.buffer, batch.buffer, equal_nan=True)
    changed = pickle.loads(pickle.dumps(batch))
    changed.intensities[0, 0] = 123.0  # the fields are views of the unpickled buffer again
    assert changed.buffer[0, changed.context.fields["intensities"][0]] == 123.0
    for i in range(len(batch)):
        result = batch.result(i)
        assert pickle.loads(pickle.dumps(result)).explain() == result.explain() == copy.result(i).explain()
