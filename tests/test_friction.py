"""Critical friction scale and verdicts over friction intervals."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from jampin import Verdict
from jampin.exceptions import InputError, UnknownNameError
from jampin.plan.friction import (
    analyze_point,
    critical_friction,
    friction_dependence,
    with_friction,
)
from jampin.plan.friction_box import verdict_over_intervals
from jampin.scenes import block_in_palm, peg_in_hole


@pytest.fixture(scope="module")
def block():
    return block_in_palm()


@pytest.fixture(scope="module")
def peg():
    return peg_in_hole(mu=0.3)


def test_with_friction_matches_a_scene_built_with_that_friction(block):
    rebuilt = analyze_point(with_friction(block.analyzer, 0.3), block.plan(0.4))
    direct = block_in_palm(mu=0.3).analyze(0.4)
    np.testing.assert_allclose(rebuilt.intensities, direct.intensities, rtol=1e-12)
    np.testing.assert_allclose(
        rebuilt.jamming_matrix.values, direct.jamming_matrix.values, rtol=1e-12
    )
    assert block.analyzer.mu.tolist() == [0.5, 0.5, 0.5]  # the original is untouched
    by_name = with_friction(block.analyzer, {"finger": 0.1})
    assert by_name.mu.tolist() == [0.5, 0.5, 0.1]


def test_with_friction_rejects_bad_coefficients(block):
    with pytest.raises(UnknownNameError, match="left_palm"):
        with_friction(block.analyzer, {"thumb": 0.2})
    with pytest.raises(InputError, match="finite and >= 0"):
        with_friction(block.analyzer, [0.1, -0.2, 0.3])
    with pytest.raises(InputError, match="expected one coefficient or 3"):
        with_friction(block.analyzer, [0.1, 0.2])


def test_friction_dependence_reproduces_the_analyzer_and_is_multi_affine(block):
    point = block.plan(0.3)
    dependence = friction_dependence(block.analyzer, point, analyze_point(block.analyzer, point))
    rng = np.random.default_rng(1)
    for mu in rng.uniform(0.05, 0.9, (4, 3)):
        values = dependence.evaluate(mu[None])
        reference = analyze_point(with_friction(block.analyzer, mu), point)
        np.testing.assert_allclose(values["intensities"][0], reference.intensities, rtol=1e-10)
        np.testing.assert_allclose(values["matrix"][0], reference.jamming_matrix.values, rtol=1e-10)
    # det Phi_I and det * (jamming-matrix element) are affine in each mu_k separately.
    base = np.array([0.2, 0.4, 0.6])
    for k in range(3):
        ends = np.repeat(base[None], 3, axis=0)
        ends[:, k] = [0.1, 0.5, 0.9]
        values = dependence.evaluate(ends)
        for quantity in (values["det"], values["matrix"][:, 0, 0] * values["det"]):
            assert quantity[1] == pytest.approx(0.5 * (quantity[0] + quantity[2]), rel=1e-10)


def test_block_critical_friction_is_where_the_papers_q_i_is_singular(block):
    found = critical_friction(block.analyzer, block.plan(0.3))
    assert found.nominal is Verdict.IMPOSSIBLE and found.below is None
    x, alpha, beta = 0.3, 1.0, 2.0
    theta, gamma = math.atan2(alpha, x), math.hypot(x, alpha)

    def det_q_i(mu):  # eq. (15) of the paper
        return np.linalg.det(
            np.array(
                [
                    [-mu, -mu, math.sin(theta) - mu * math.cos(theta)],
                    [1.0, 1.0, -math.cos(theta) - mu * math.sin(theta)],
                    [x, x + beta, -gamma],
                ]
            )
        )

    expected = brentq(det_q_i, 0.5, 1.0) / 0.5
    assert abs(found.above.s - expected) <= 1e-8
    assert found.above.left is Verdict.IMPOSSIBLE and found.above.right is Verdict.NOT_STABLE
    assert any(abs(r - expected) < 1e-6 for r in found.roots)


@pytest.mark.parametrize("phi", [0.06, 0.1])
def test_peg_critical_friction_is_the_wedging_line(peg, phi):
    found = critical_friction(peg.analyzer, peg.plan(phi), k_range=(0.05, 6.0))
    assert found.nominal is Verdict.IMPOSSIBLE
    d, D = 0.95, 1.0
    expected = (D * math.cos(phi) - d) / math.sin(phi) / (0.3 * D)
    assert found.above.left is Verdict.IMPOSSIBLE
    assert abs(found.above.s - expected) <= 1e-8


def test_interval_impossible_is_proven_and_agrees_with_samples(peg):
    point = peg.plan(0.13)  # wedging needs mu_wall >= (D cos phi - d) / (D sin phi) = 0.3216
    found = verdict_over_intervals(peg.analyzer, point, [0.0, 0.0], [0.31, 0.8])
    assert found.verdict is Verdict.IMPOSSIBLE and found.stable_on_box
    assert found.certificate is not None and found.certificate.sum() == pytest.approx(1.0)
    rng = np.random.default_rng(2)
    for mu in rng.uniform([0.01, 0.0], [0.31, 0.8], (20, 2)):
        assert analyze_point(with_friction(peg.analyzer, mu), point).verdict is Verdict.IMPOSSIBLE


def test_interval_straddling_the_critical_friction_is_never_impossible(peg):
    point = peg.plan(0.13)
    found = verdict_over_intervals(peg.analyzer, point, [0.1, 0.2], [0.35, 0.5])
    assert found.verdict is Verdict.POSSIBLE and not found.everywhere
    assert found.example_mu[0] > 0.3216
    assert analyze_point(with_friction(peg.analyzer, found.example_mu), point).verify()


def test_interval_possible_everywhere(peg):
    found = verdict_over_intervals(peg.analyzer, peg.plan(0.25), [0.2, 0.2], [0.4, 0.4])
    assert found.verdict is Verdict.POSSIBLE and found.everywhere and found.witness is not None


def test_interval_through_a_singular_phi_i_is_not_stable(block):
    found = verdict_over_intervals(block.analyzer, block.plan(0.3), 0.0, 2.0)
    assert found.verdict is Verdict.NOT_STABLE
    assert "det Phi_I changes sign" in found.proof


def test_interval_arguments(block):
    with pytest.raises(InputError, match="lower ends exceed upper ends"):
        verdict_over_intervals(block.analyzer, block.plan(0.3), 0.5, 0.4)


def test_box_certificate_combines_rows_when_no_single_row_works():
    # Two jammed rows, two vertices (pure linear algebra on the vertex values; no scene has two
    # jammed joints yet). Neither row is nonpositive, their average is, at both vertices.
    from jampin.plan.friction_box import _box_certificate

    matrix = np.array([[[1.0, -2.0], [-2.0, 1.0]], [[0.5, -3.0], [-3.0, 0.5]]])
    values = dict(matrix=matrix, det=np.array([2.0, 1.0]), scale=np.ones((2, 2)))
    certificate = _box_certificate(values, 0, 1e-9)
    assert certificate is not None and certificate.sum() == pytest.approx(1.0)
    assert np.all(np.einsum("vjc,j->vc", matrix, certificate) <= 1e-12)
    # with a free (y) column the combination must cancel it exactly at every vertex
    values_3d = dict(
        matrix=np.array([[[1.0, -1.0], [-1.0, -1.0]], [[2.0, -1.0], [-2.0, 0.5]]]),
        det=np.ones(2),
        scale=np.ones((2, 2)),
    )
    found = _box_certificate(values_3d, 1, 1e-9)
    assert found is not None
    combination = np.einsum("vjc,j->vc", values_3d["matrix"], found)
    assert np.all(np.abs(combination[:, 0]) <= 1e-9) and np.all(combination[:, 1] <= 1e-9)
    values_3d["matrix"][1, 1, 0] = -1.0  # now no lambda cancels the y column at both vertices
    assert _box_certificate(values_3d, 1, 1e-9) is None


def test_stability_on_box_uses_the_inner_pyramid_for_3d_rolling_contacts():
    from types import SimpleNamespace

    from jampin.plan.friction_box import _stable_on_box

    dependence = SimpleNamespace(rolling=(None, (1, 2, 3)))
    vertices = np.array([[0.3, 0.5], [0.3, 0.9]])  # mu of the rolling contact: 0.5 and 0.9
    inside = dict(
        intensities=np.array([[1.0, 1.0, 0.2, 0.2], [1.0, 1.0, 0.2, 0.2]]), det=np.ones(2)
    )
    assert _stable_on_box(dependence, inside, vertices, 1e-9)
    # |c_t| = 0.42 < 0.5 c_n but |c_t1| + |c_t2| = 0.6 > 0.5: not proven (sufficient test only)
    edge = dict(intensities=np.array([[1.0, 1.0, 0.3, 0.3], [1.0, 1.0, 0.3, 0.3]]), det=-np.ones(2))
    assert not _stable_on_box(dependence, edge, vertices, 1e-9)


def test_3d_friction_dependence_and_critical_friction():
    # The core tests' 3D scene: a pusher slides a free box along a fence (6 sliding contacts,
    # 6 free y columns). The independent mu-affine rebuild must match the analyzer exactly.
    from conftest import pushed_box

    from jampin.plan.plan_point import PlanPoint

    analyzer, q = pushed_box()
    point = PlanPoint(q, {"pusher_joint": 1.0})
    nominal = analyze_point(analyzer, point)
    dependence = friction_dependence(analyzer, point, nominal)
    assert dependence.n_y == 6
    for mu in np.random.default_rng(3).uniform(0.05, 0.8, (3, 6)):
        values = dependence.evaluate(mu[None])
        reference = analyze_point(with_friction(analyzer, mu), point)
        np.testing.assert_allclose(values["matrix"][0], reference.jamming_matrix.values, atol=1e-12)
        np.testing.assert_allclose(values["intensities"][0], reference.intensities, atol=1e-12)
    found = critical_friction(analyzer, point, k_range=(0.05, 3.0))
    assert found.nominal is Verdict.POSSIBLE
    assert found.above.right is Verdict.NOT_STABLE and found.above.cause == "intensity"
    assert found.above.signals == ("floor_back",)
    assert any(abs(r - found.above.s) < 1e-6 for r in found.roots)  # a seeded polynomial root
    # fence_right carries only 0.06 N: a +-10 % box already has a vertex where it pulls
    wide = verdict_over_intervals(analyzer, point, 0.9 * analyzer.mu, 1.1 * analyzer.mu)
    assert wide.verdict is Verdict.NOT_STABLE
    box = verdict_over_intervals(analyzer, point, 0.95 * analyzer.mu, 1.05 * analyzer.mu)
    assert box.verdict is Verdict.POSSIBLE and box.everywhere and box.witness is not None


@pytest.mark.parametrize("seed", range(6))
def test_box_certificate_and_witness_agree_with_highs(seed):
    """On random vertex stacks, a box certificate is found exactly where HiGHS finds one λ
    for every vertex, and a box witness exactly where HiGHS finds c with positive margin."""
    from scipy.optimize import linprog

    from jampin.plan.friction_box import _box_certificate, _box_witness

    rng = np.random.default_rng(seed)
    agreements = 0
    for _ in range(20):
        V, J, C = 2, int(rng.integers(2, 4)), int(rng.integers(2, 4))
        n_y = int(rng.integers(0, 2))
        matrix = rng.normal(size=(V, J, C))
        if rng.random() < 0.5:  # build a common certificate in
            weights = rng.uniform(0.2, 1.0, J)
            target = np.zeros(C)
            target[n_y:] = -rng.uniform(0.0, 1.0, C - n_y)
            matrix[:, 0] += (target - np.einsum("j,vjc->vc", weights, matrix)) / weights[0]
        values = dict(matrix=matrix, det=rng.uniform(0.5, 2.0, V) * rng.choice([-1, 1]), scale=np.ones((V, J)))
        scaled = matrix * (np.abs(values["det"]) / np.abs(values["det"]).max())[:, None, None]
        a_eq = np.vstack([scaled[v, :, :n_y].T for v in range(V)] + [np.ones((1, J))])
        a_ub = np.vstack([scaled[v, :, n_y:].T for v in range(V)])
        # HiGHS: the largest s with λᵀN_z(v) ≤ −s at every vertex (s ≥ 0 iff a certificate exists)
        oracle = linprog(np.r_[np.zeros(J), -1.0], A_ub=np.hstack([a_ub, np.ones((len(a_ub), 1))]),
                         b_ub=np.zeros(len(a_ub)), A_eq=np.hstack([a_eq, np.zeros((len(a_eq), 1))]),
                         b_eq=np.r_[np.zeros(len(a_eq) - 1), 1.0], bounds=[(0, None)] * J + [(None, 1.0)],
                         method="highs")
        certificate = _box_certificate(values, n_y, 1e-12)
        if oracle.status == 2 or (oracle.status == 0 and -oracle.fun < -1e-7):
            assert certificate is None
            agreements += 1
        elif oracle.status == 0 and -oracle.fun > 1e-7:
            assert certificate is not None
            combination = np.einsum("vjc,j->vc", scaled, certificate)
            assert np.all(np.abs(combination[:, :n_y]) <= 1e-12) and np.all(combination[:, n_y:] <= 1e-12)
            assert _box_witness(values, n_y, 1e-8) is None  # no problem has both proofs
            agreements += 1
        witness = _box_witness(values, n_y, 1e-8)
        if witness is not None:
            assert certificate is None
            assert np.all(np.einsum("vjc,c->vj", scaled, witness) > 0)
    assert agreements >= 15
