"""The batched analysis: equal to the single analysis, with proofs that verify."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from conftest import pushed_box

import jampin
from jampin import ContactError, InputError, JamAnalyzer, Verdict
from jampin.analysis.equilibration import condition_screen, equilibrated_condition
from jampin.decision.certificate import METHODS, MarginPrograms, decide_batch
from jampin.decision.margin_lp import decide_by_lp
from jampin.scenes import block_in_palm
from jampin.scenes.block_in_palm import (
    block_in_palm_contacts,
    block_in_palm_model,
    slider_finger_model,
)

GRID = np.concatenate([np.linspace(0.05, 1.5, 59), [0.75, 0.7499999, 0.7500001, 1.0]])


def assert_same(single, batched):
    """Two JamResults agree on every field (numbers to rounding)."""
    assert batched.verdict is single.verdict
    assert batched.method == single.method and batched.solver_status == single.solver_status
    assert (batched.failure is None) == (single.failure is None)
    if single.failure is not None:
        assert batched.failure.condition == single.failure.condition
        assert batched.failure.where == single.failure.where
        assert batched.failure.detail == single.failure.detail
    for name in ("velocity", "sliding_directions", "intensities", "position_efforts", "witness", "certificate"):
        a, b = getattr(single, name), getattr(batched, name)
        assert (a is None) == (b is None), name
        if a is not None:
            np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12, err_msg=name)
    assert (single.jamming_matrix is None) == (batched.jamming_matrix is None)
    if single.jamming_matrix is not None:
        np.testing.assert_allclose(batched.jamming_matrix.values, single.jamming_matrix.values, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(batched.jamming_matrix.row_scale, single.jamming_matrix.row_scale, rtol=1e-12)
        assert batched.jamming_matrix.rows == single.jamming_matrix.rows
        assert batched.jamming_matrix.columns == single.jamming_matrix.columns
    np.testing.assert_allclose(batched.margin, single.margin, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(batched.proof_value, single.proof_value, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(
        [batched.conditioning.kinematics, batched.conditioning.statics],
        [single.conditioning.kinematics, single.conditioning.statics],
        rtol=1e-9,
    )
    assert batched.verify() == single.verify()


@pytest.mark.parametrize("mu", [0.0, 0.2, 0.5])
def test_block_in_palm_batch_equals_single(mu):
    scene = block_in_palm(mu=mu)
    batch = scene.analyze_batch(GRID)
    assert len(batch) == len(GRID)
    verdicts = set()
    for i, x in enumerate(GRID):
        single, batched = scene.analyze(float(x)), batch.result(i)
        assert_same(single, batched)
        verdicts.add(batched.verdict)
        if batched.verdict in (Verdict.IMPOSSIBLE, Verdict.POSSIBLE):
            assert batched.verify()
    assert Verdict.NOT_STABLE in verdicts or Verdict.IMPOSSIBLE in verdicts
    if mu == 0.5:  # the paper's case: impossible before x = 3/4, not stable after
        assert Verdict.NOT_STABLE in verdicts and Verdict.IMPOSSIBLE in verdicts


def test_batch_reproduces_the_paper_at_x_0_3():
    batch = block_in_palm().analyze_batch([0.3, 0.5])
    first = batch.result(0)
    np.testing.assert_allclose(first.intensities, [0.9167, 0.9722, 1.1600], atol=1e-4)
    np.testing.assert_allclose(first.position_efforts, [-1.2111], atol=1e-4)
    np.testing.assert_allclose(first.jamming_matrix.values, [[-2.4222, -2.4222, -1.8561]], atol=1e-4)
    np.testing.assert_allclose(batch.intensities[1], [1.75, 1.25, 2.2361], atol=1e-4)


def test_plan_batch_equals_stacked_plan():
    scene = block_in_palm(alpha=0.7, beta=1.3)
    xs = np.linspace(0.1, 1.2, 7)
    batch = scene.plan_batch(xs)
    for i, x in enumerate(xs):
        point = scene.plan(float(x))
        np.testing.assert_allclose(batch.q[i], point.q, rtol=1e-15)
        assert batch.v_plan["finger_joint"][i] == point.v_plan["finger_joint"]
    by_points = scene.analyzer.analyze_points([scene.plan(float(x)) for x in xs])
    np.testing.assert_allclose(scene.analyze_batch(xs).intensities, by_points.intensities, rtol=1e-14, equal_nan=True)


def test_batched_sweep_equals_looped_sweep():
    scene = block_in_palm()
    xs = np.linspace(0.05, 1.5, 301)
    batched = jampin.sweep(scene.analyze, xs, chunk=64)
    looped = jampin.sweep(lambda x: scene.analyze(x), xs)
    assert batched.verdicts == looped.verdicts
    assert batched.matrix_rows == looped.matrix_rows and batched.matrix_columns == looped.matrix_columns
    for name in ("margins", "intensities", "position_efforts", "jamming_matrices", "statics_condition"):
        np.testing.assert_allclose(getattr(batched, name), getattr(looped, name), rtol=1e-12, equal_nan=True)
    np.testing.assert_array_equal(batched.failed_condition, looped.failed_condition)
    assert batched.changes() == looped.changes()
    np.testing.assert_array_equal(jampin.sweep(scene, xs).verdict_codes, batched.verdict_codes)


def slider_finger(mu: float = 0.5, alpha: float = 1.0, beta: float = 2.0):
    """Block-in-palm whose finger pivot rides a position-controlled slider along x.

    Two jammed coordinates (slider and finger), so the jamming matrix has two
    rows and the decision needs the LP where no row decides alone.
    """
    model = slider_finger_model(alpha, beta)
    roles = {"slider": "position", "finger_joint": "position"}
    analyzer = JamAnalyzer(model, block_in_palm_contacts(mu, alpha, beta), roles, plane="xy")

    def q_of(x: float, pivot: float) -> np.ndarray:
        return np.array([pivot, math.atan2(alpha, x - pivot), x, 0.0, 1.0, 0.0])

    return analyzer, q_of


def slider_grid():
    analyzer, q_of = slider_finger()
    rng = np.random.default_rng(7)
    qs, vs = [], []
    for x in np.linspace(0.2, 1.4, 13):
        for _ in range(6):
            qs.append(q_of(x, rng.uniform(-0.6, 0.1)))
            vs.append(rng.choice([-1.0, 1.0], 2) * rng.uniform(0.2, 2.0, 2))
    return analyzer, np.array(qs), np.array(vs)


def test_two_jammed_rows_use_the_lp_and_agree():
    analyzer, qs, vs = slider_grid()
    batch = analyzer.analyze_batch(qs, vs)
    fresh = JamAnalyzer(analyzer.model, block_in_palm_contacts(0.5, 1.0, 2.0),
                        {"slider": "position", "finger_joint": "position"}, plane="xy")
    methods = set()
    for i in range(len(qs)):
        single = fresh.analyze(qs[i], vs[i])
        batched = batch.result(i)
        assert_same(single, batched)
        methods.add(batched.method)
        if batched.verdict in (Verdict.IMPOSSIBLE, Verdict.POSSIBLE):
            assert batched.verify()
    # two-row systems no single row decides: certificates at vertices, before any LP
    assert "vertices" in methods and "rows" in methods


def test_vertex_certificates_decide_like_the_lp():
    """Where the vertex enumeration decided, the margin LP alone gives the same verdict."""
    analyzer, qs, vs = slider_grid()
    batch = analyzer.analyze_batch(qs, vs)
    decided = np.flatnonzero(batch.method == METHODS.index("vertices"))
    assert len(decided) >= 3
    programs = MarginPrograms()
    for i in decided:
        result = batch.result(int(i))
        assert result.verify()
        lp = decide_by_lp(result.jamming_matrix.normalized, result.jamming_matrix.n_y, analyzer.tolerances, programs)
        assert lp.verdict is result.verdict is Verdict.IMPOSSIBLE
    assert programs.updates == len(decided) - 1  # the LP setup was reused


def test_reused_lp_setup_decides_like_a_fresh_setup():
    analyzer, qs, vs = slider_grid()
    batch = analyzer.analyze_batch(qs, vs)
    lp = np.flatnonzero(np.isin(batch.method, [METHODS.index("lp"), METHODS.index("vertices")]))
    assert len(lp) >= 3
    programs = MarginPrograms()
    tolerances = analyzer.tolerances
    for i in lp:
        result = batch.result(int(i))
        normalized = result.jamming_matrix.normalized
        fresh = decide_by_lp(normalized, result.jamming_matrix.n_y, tolerances)
        reused = decide_by_lp(normalized, result.jamming_matrix.n_y, tolerances, programs)
        assert fresh.verdict is reused.verdict is result.verdict
        np.testing.assert_allclose(reused.margin, fresh.margin, atol=1e-7)
    assert programs.setups == 1 and programs.updates == len(lp) - 1


def test_decide_batch_masks_rows():
    """Rows outside a system's E_J do not take part in its decision."""
    tolerances = jampin.Tolerances()
    normalized = np.array([[[1.0, 0.0], [-1.0, -1.0]], [[1.0, 0.0], [-1.0, -1.0]]]) / np.array([1.0, math.sqrt(2)])[:, None]
    rows = np.array([[True, False], [True, True]])
    decision = decide_batch(normalized, rows, 0, tolerances)
    assert list(decision.verdict) == [1, 0]  # possible with row 0 alone; row 1 certifies otherwise
    assert decision.certificate[1, 1] == 1.0


def test_pushed_box_3d_batch_equals_single():
    analyzer, q = pushed_box()
    qs = np.array([q + np.r_[dx, 0, 0, 0, 0, 0, 0, dx / 0.9578262852211513] for dx in np.linspace(-0.2, 0.2, 5)])
    vs = np.array([[1.0], [0.5], [2.0], [1.0], [0.3]])
    batch = analyzer.analyze_batch(qs, {"pusher_joint": vs[:, 0]})
    for i in range(len(qs)):
        assert_same(analyzer.analyze(qs[i], {"pusher_joint": vs[i, 0]}), batch.result(i))


def test_condition_screen_decides_like_the_svd():
    rng = np.random.default_rng(3)
    matrices = rng.normal(size=(200, 3, 3))
    matrices[:50, :, 2] = matrices[:50, :, 0] * 2 + matrices[:50, :, 1] + rng.normal(size=(50, 3))[:, :] * np.logspace(-18, -6, 50)[:, None]
    matrices[50] = 0.0
    condition, singular = condition_screen(matrices, 1e12)
    exact = np.array([equilibrated_condition(m) for m in matrices])
    np.testing.assert_array_equal(singular, exact > 1e12)
    assert np.all((condition >= exact / 3.01) & (condition <= exact * 3.01) | np.isinf(exact))


def test_batch_errors_name_the_configuration():
    scene = block_in_palm()
    batch = scene.plan_batch(np.array([0.3, 0.4, 0.5]))
    q = batch.q.copy()
    q[1, 1] = 0.01  # the block is lifted off the palm
    with pytest.raises(ContactError, match="from the face") as raised:
        scene.analyzer.analyze_batch(q, batch.v_plan)
    assert "configuration 1" in str(raised.value.__notes__)
    with pytest.raises(InputError, match="expected shape"):
        scene.analyzer.analyze_batch(q[:, :3], batch.v_plan)
    with pytest.raises(InputError, match="nothing can jam") as raised:
        scene.analyzer.analyze_batch(batch.q, {"finger_joint": np.array([-1.0, 0.0, -1.0])})
    assert "configuration 1" in str(raised.value.__notes__)


def test_single_analysis_errors_are_unchanged(palm):
    q = palm.plan(0.3).q.copy()
    q[1] = 0.01
    with pytest.raises(ContactError, match="vertex is 0.01 m away from the face"):
        palm.analyzer.analyze(q, {"finger_joint": -1.0})


def test_vectorized_contact_placement_matches_locate():
    scene = block_in_palm()
    analyzer = scene.analyzer
    batch = scene.plan_batch(np.linspace(0.1, 1.4, 9))
    kinematics = analyzer.kinematics_plan.evaluate(analyzer.model, analyzer.data, batch.q)
    for i, q in enumerate(batch.q):
        pin.computeJointJacobians(analyzer.model, analyzer.data, q)
        located = [source.locate(analyzer.data) for source in analyzer.bound_contacts]
        np.testing.assert_allclose(kinematics.points[i], np.vstack([p for p, _ in located]), atol=1e-15)
        np.testing.assert_allclose(kinematics.normals[i], np.vstack([n for _, n in located]), atol=1e-15)
        for k, contacts in enumerate(analyzer.bound_contacts):
            p = kinematics.points[i, k]
            expected = np.zeros((3, analyzer.model.nv))
            for joint, sign in ((contacts.joint_b[0], 1.0), (contacts.joint_a[0], -1.0)):
                if joint:
                    J = pin.getJointJacobian(analyzer.model, analyzer.data, joint, pin.WORLD)
                    expected += sign * (J[:3] - pin.skew(p) @ J[3:])
            np.testing.assert_allclose(kinematics.jacobians[i, k], expected, atol=1e-14)
        np.testing.assert_allclose(
            kinematics.gravity[i], pin.computeGeneralizedGravity(analyzer.model, analyzer.data, q), atol=1e-14
        )


def test_custom_contact_source_falls_back_to_locate():
    """Bound contacts without a rigid placement have their locate() called per q; a source
    that passes on rigid bound contacts (whatever its type) is placed by the stacked path."""
    from dataclasses import replace

    class Wrapped:
        def __init__(self, inner, placed):
            self.inner, self.placed = inner, placed

        def bind(self, model):
            bound = self.inner.bind(model)
            return bound if self.placed else replace(bound, placements=())

    model = block_in_palm_model(1.0, 2.0, 1.0, 1.0)
    contacts = block_in_palm_contacts(0.5, 1.0, 2.0)
    plain = JamAnalyzer(model, contacts, {"finger_joint": "position"}, plane="xy")
    located = JamAnalyzer(model, [Wrapped(c, False) for c in contacts], {"finger_joint": "position"}, plane="xy")
    placed = JamAnalyzer(model, [Wrapped(c, True) for c in contacts], {"finger_joint": "position"}, plane="xy")
    assert len(located.kinematics_plan.generic) == 3 and not placed.kinematics_plan.generic
    xs = np.linspace(0.1, 1.4, 11)
    q = block_in_palm().plan_batch(xs).q
    a, b, c = (analyzer.analyze_batch(q, np.full((11, 1), -1.0)) for analyzer in (plain, located, placed))
    np.testing.assert_array_equal(a.verdict, b.verdict)
    np.testing.assert_allclose(a.intensities, b.intensities, rtol=1e-13, equal_nan=True)
    np.testing.assert_array_equal(a.intensities, c.intensities)
    np.testing.assert_array_equal(a.values, c.values)


def test_exact_mode_checks_each_batched_proof_once_and_the_arrays_agree():
    """With require_exact the rational check runs when the proof is decided, so the verdict
    arrays (read by sweeps and exit codes) and the results agree, and each result carries it."""
    from jampin import Tolerances

    analyzer = JamAnalyzer(
        block_in_palm_model(1.0, 2.0, 1.0, 1.0), block_in_palm_contacts(0.5, 1.0, 2.0),
        {"finger_joint": "position"}, plane="xy", tolerances=Tolerances(require_exact=True),
    )
    xs = np.linspace(0.1, 1.2, 12)
    qs = np.array([[x, 0.0, 1.0, 0.0, np.arctan2(1.0, x)] for x in xs])
    batch = analyzer.analyze_batch(qs, np.full((len(xs), 1), -1.0))
    results = [batch.result(i) for i in range(len(xs))]
    assert batch.verdicts == tuple(r.verdict for r in results)
    decided = [r for r in results if r.verdict is Verdict.IMPOSSIBLE]
    assert len(decided) == int(np.sum(xs < 0.75))
    assert all(r.exact is not None and r.exact.holds and r.verify(exact=True) for r in decided)
