"""Exact rational verification of proofs (jampin/decision/exact.py)."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from jampin import Tolerances, Verdict
from jampin.decision.certificate import decide
from jampin.decision.exact import (
    check_certificate,
    check_witness,
    exact_products,
    require_exact,
    verify_exact,
)
from jampin.decision.rational import solve_exact
from jampin.scenes import block_in_palm


def test_exact_products_match_fractions():
    rng = np.random.default_rng(1)
    values = rng.normal(size=(4, 5)) * 10.0 ** rng.integers(-20, 20, size=(4, 5))
    vector = rng.normal(size=5)
    expected = [sum(Fraction(a) * Fraction(b) for a, b in zip(row, vector)) for row in values]
    assert exact_products(values, vector) == expected


def test_witness_that_is_positive_only_after_rounding_is_rejected():
    # 0.1 + 0.2 - 0.3 rounds to 5.5e-17 > 0 in floats, but the exact value of the
    # three doubles is a different tiny number: compute it and compare signs.
    values = np.array([[0.1, 0.2, -0.3]])
    witness = np.array([1.0, 1.0, 1.0])
    exact = Fraction(0.1) + Fraction(0.2) - Fraction(0.3)
    proof = check_witness(values, 0, witness)
    assert proof.value == exact
    assert proof.holds == (exact > 0)


def test_witness_cancelling_exactly_is_rejected():
    values = np.array([[1.0, -1.0], [2.0, 1.0]])
    proof = check_witness(values, 0, np.array([1.0, 1.0]))
    assert not proof.holds
    assert proof.value == 0
    assert "row 0" in proof.detail


def test_witness_with_negative_cz_is_rejected():
    assert not check_witness(np.array([[-1.0]]), 0, np.array([-1.0])).holds
    assert check_witness(np.array([[-1.0]]), 1, np.array([-1.0])).holds  # a free c_y may be negative


def test_certificate_reconstructed_from_inexact_weights():
    # rows r1 = (1, -1) and r2 = (-3, -1) with n_y = 1: lambda = (3, 1)/4 cancels y exactly.
    values = np.array([[1.0, -1.0], [-3.0, -1.0]])
    approximate = np.array([0.75 + 1e-12, 0.25 - 1e-12])
    proof = check_certificate(values, 1, approximate)
    assert proof.holds
    assert proof.certificate == (Fraction(3, 4), Fraction(1, 4))
    assert proof.value == Fraction(-1)


def test_certificate_that_only_holds_up_to_a_residual_is_rejected():
    # Row 0 has a z-entry of 1e-12 > 0: within the float tolerance, but not exact.
    values = np.array([[-1.0, 1e-12]])
    assert decide(values, 0, Tolerances()).verdict is Verdict.IMPOSSIBLE
    proof = check_certificate(values, 0, np.array([1.0]))
    assert not proof.holds


def test_certificate_for_a_feasible_system_never_holds():
    rng = np.random.default_rng(7)
    for _ in range(50):
        values = np.abs(rng.normal(size=(3, 4))) + 0.1  # c = 1 is a witness
        assert not check_certificate(values, 2, rng.random(3)).holds


def test_solve_exact_inconsistent_and_free():
    one, zero = Fraction(1), Fraction(0)
    assert solve_exact([[one, one], [one, one]], [one, zero], [zero, zero]) is None
    assert solve_exact([[one, one]], [one], [Fraction(1, 3), Fraction(5)]) in (
        [Fraction(-4), Fraction(5)],
        [Fraction(1, 3), Fraction(2, 3)],
    )


def test_block_in_palm_proofs_verify_exactly():
    scene = block_in_palm()
    for x in (0.1, 0.3, 0.5, 0.74):
        result = scene.analyze(x)
        assert result.verdict is Verdict.IMPOSSIBLE
        proof = verify_exact(result)
        assert proof.holds and proof.kind == "certificate"
        assert proof.value < 0
        assert result.verify(exact=True)


def test_not_stable_has_nothing_to_verify():
    result = block_in_palm().analyze(1.0)
    assert result.verdict is Verdict.NOT_STABLE
    assert verify_exact(result).kind == "none"
    assert require_exact(result) is result


def test_require_exact_option_attaches_the_proof():
    exact = block_in_palm()
    analyzer = exact.analyzer
    strict = type(analyzer)(
        analyzer.model,
        [c for c in _contacts(mu=0.5)],
        roles={"finger_joint": "position"},
        plane="xy",
        tolerances=Tolerances(require_exact=True),
    )
    point = exact.plan(0.3)
    result = strict.analyze(point.q, point.v_plan)
    assert result.verdict is Verdict.IMPOSSIBLE
    assert result.exact is not None and result.exact.holds
    assert "exact check: holds" in result.explain()
    assert analyzer.analyze(point.q, point.v_plan).exact is None


def test_require_exact_turns_an_inexact_proof_into_undetermined():
    from dataclasses import replace

    result = block_in_palm().analyze(0.3)
    matrix = replace(result.jamming_matrix, values=np.array([[-1.0, -1.0, 1e-13]]))
    doctored = replace(result, jamming_matrix=matrix)
    enforced = require_exact(doctored)
    assert enforced.verdict is Verdict.UNDETERMINED
    assert enforced.certificate is None
    assert not enforced.exact.holds
    assert "FAILS" in enforced.explain()


@pytest.mark.parametrize("seed", range(5))
def test_random_lp_certificates_verify_exactly(seed):
    rng = np.random.default_rng(seed)
    checked = 0
    for _ in range(40):
        m, k = rng.integers(2, 7), rng.integers(2, 7)
        n_y = int(rng.integers(0, k))
        values = rng.normal(size=(m, k))
        values[:, n_y:] -= 1.2 * np.abs(values[:, n_y:])
        normalized = values / np.linalg.norm(values, axis=1)[:, None]
        decision = decide(normalized, n_y, Tolerances())
        if decision.verdict is Verdict.IMPOSSIBLE:
            assert check_certificate(normalized, n_y, decision.certificate).holds
            checked += 1
        elif decision.verdict is Verdict.POSSIBLE:
            assert check_witness(normalized, n_y, decision.witness).holds
    assert checked > 0


def _contacts(mu):
    from jampin.scenes.block_in_palm import block_in_palm_contacts

    return block_in_palm_contacts(mu, 1.0, 2.0)
