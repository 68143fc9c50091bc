"""Adversarial tests: hunting for a false ``impossible``.

A false ``impossible`` tells a planner a plan is safe when it is not. Here
random planar and 3D scenes (built in code: workpieces on free-flyer or planar
joints, revolute/prismatic manipulator trees, random contacts, modes, μ and
roles), scenes pushed to the boundary of impossibility, and raw matrices fed
to :func:`jampin.decision.certificate.decide` are checked against oracles that share no
code with jampin's decision (:mod:`fuzz_checks`, :mod:`oracles`). Every run
counts what it exercised and must reach minimums (decided cases, both
verdicts, boundaries found), and the same checks fail on deliberately broken
analyzers, so none of them can pass by doing nothing.

Example counts: ``JAMPIN_FUZZ_EXAMPLES`` (default 300 per test, derandomized
so CI is reproducible); set ``JAMPIN_FUZZ_RANDOM=1`` for fresh random draws and
``JAMPIN_FUZZ_LOG=<file>`` to append the tally of what was tried. The long hunt
(≥ 100,000 cases) is tools/hunt_false_impossible.py.
"""

from __future__ import annotations

import json
import os
from collections import Counter
from dataclasses import replace

import fuzz_checks
import numpy as np
import pytest
from fuzz_checks import (
    TOLERANCES,
    assert_minimums,
    check_boundary,
    check_matrix,
    check_scene,
    real_analyzer,
)
from hypothesis import HealthCheck, Phase, given, note, settings
from hypothesis import strategies as st
from random_scenes import random_case, random_matrix, random_scene

from jampin import InputError, JamAnalyzer, Verdict
from jampin.decision.certificate import decide
from jampin.decision.exact import check_certificate, check_witness
from jampin.exceptions import NoSlipError

EXAMPLES = int(os.environ.get("JAMPIN_FUZZ_EXAMPLES", "300"))


def fuzz_settings(examples: int, shrink: bool = True):
    return settings(
        max_examples=examples,
        deadline=None,
        derandomize=os.environ.get("JAMPIN_FUZZ_RANDOM") != "1",
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
        database=None,
        phases=tuple(Phase) if shrink else (Phase.generate,),
    )


SEEDS = st.integers(0, 2**63 - 1)


def log_tally(kind: str, tally: Counter, examples: int) -> None:
    path = os.environ.get("JAMPIN_FUZZ_LOG")
    if path:
        with open(path, "a") as stream:
            stream.write(json.dumps({"kind": kind, "examples": examples, **tally}) + "\n")


def run_scenes(factory=real_analyzer, examples: int = EXAMPLES, shrink: bool = True) -> Counter:
    """The random-scene fuzz: ``examples`` scenes through :func:`fuzz_checks.check_scene`."""
    tally: Counter = Counter()

    @fuzz_settings(examples, shrink)
    @given(seed=SEEDS)
    def one(seed: int) -> None:
        scene = random_case(np.random.default_rng(seed))
        note(scene.describe())
        check_scene(scene, tally, factory)

    one()
    return tally


def run_boundaries(factory=real_analyzer, examples: int = EXAMPLES, shrink: bool = True) -> Counter:
    """The boundary fuzz: ``examples`` scenes through :func:`fuzz_checks.check_boundary`."""
    tally: Counter = Counter()

    @fuzz_settings(examples, shrink)
    @given(seed=SEEDS, k=st.integers(1, 12))
    def one(seed: int, k: int) -> None:
        scene = random_case(np.random.default_rng(seed))
        note(scene.describe())
        check_boundary(scene, k, tally, factory)

    one()
    return tally


def run_matrices(decide_matrix=decide, examples: int = EXAMPLES, shrink: bool = True) -> Counter:
    """The raw-matrix fuzz: ``examples`` matrices through :func:`fuzz_checks.check_matrix`."""
    tally: Counter = Counter()

    @fuzz_settings(examples, shrink)
    @given(seed=SEEDS)
    def one(seed: int) -> None:
        values, n_y, kind = random_matrix(np.random.default_rng(seed))
        note(f"{kind}: {values.tolist()} n_y={n_y}")
        check_matrix(values, n_y, kind, tally, decide_matrix)

    one()
    return tally


def test_random_scenes_never_give_a_false_impossible():
    tally = run_scenes()
    log_tally("scenes", tally, EXAMPLES)
    assert_minimums(tally, "scenes", EXAMPLES)


def test_impossible_scenes_pushed_to_their_boundary():
    tally = run_boundaries()
    log_tally("boundaries", tally, EXAMPLES)
    assert_minimums(tally, "boundaries", EXAMPLES)


def test_decide_on_random_matrices_never_gives_a_false_impossible():
    tally = run_matrices()
    log_tally("matrices", tally, EXAMPLES)
    assert_minimums(tally, "matrices", EXAMPLES)


# --- the checks fail on broken analyzers ---------------------------------------------------------


class RaisingAnalyzer(JamAnalyzer):
    """Refuses every analysis with a jampin error."""

    def analyze(self, *args, **kwargs):
        raise InputError("q", "broken on purpose")


class MatrixlessAnalyzer(JamAnalyzer):
    """Returns results without a jamming matrix."""

    def analyze(self, *args, **kwargs):
        return replace(super().analyze(*args, **kwargs), jamming_matrix=None)


class AlwaysImpossibleAnalyzer(JamAnalyzer):
    """Turns every decided verdict into ``impossible`` with a uniform "certificate"."""

    def analyze(self, *args, **kwargs):
        result = super().analyze(*args, **kwargs)
        if result.verdict is not Verdict.POSSIBLE:
            return result
        rows = len(result.jamming_matrix.rows)
        return replace(result, verdict=Verdict.IMPOSSIBLE, witness=None, certificate=np.full(rows, 1.0 / rows),
                       margin=0.0, proof_value=0.0)


def broken(cls):
    def factory(scene, tolerances):
        return cls(scene.model, list(scene.contacts), scene.roles, plane="xy" if scene.planar else None,
                   tolerances=tolerances)
    return factory


def always_impossible(normalized, n_y, tolerances):
    """A broken decision: every verdict ``impossible``, with a uniform "certificate"."""
    decision = decide(normalized, n_y, tolerances)
    weights = np.full(len(normalized), 1.0 / len(normalized))
    return replace(decision, verdict=Verdict.IMPOSSIBLE, certificate=weights, witness=None)


@pytest.mark.parametrize("cls", [RaisingAnalyzer, MatrixlessAnalyzer, AlwaysImpossibleAnalyzer])
def test_the_scene_check_fails_on_a_broken_analyzer(cls):
    """The same derandomized examples that pass with jampin's analyzer (see the short run
    below) fail with a broken one: by a failed check or by too little exercised."""
    with pytest.raises(AssertionError):
        assert_minimums(run_scenes(broken(cls), 40, shrink=False), "scenes", 40)


@pytest.mark.parametrize("cls", [RaisingAnalyzer, MatrixlessAnalyzer])
def test_the_boundary_check_fails_on_a_broken_analyzer(cls):
    with pytest.raises(AssertionError):
        assert_minimums(run_boundaries(broken(cls), EXAMPLES, shrink=False), "boundaries", EXAMPLES)


def test_the_boundary_and_matrix_checks_fail_on_a_broken_decision(monkeypatch):
    def raising(normalized, n_y, tolerances):
        raise InputError("matrix", "broken on purpose")

    with pytest.raises(AssertionError, match="FALSE IMPOSSIBLE"):
        run_matrices(always_impossible, 40, shrink=False)
    with pytest.raises(InputError):
        run_matrices(raising, 5, shrink=False)
    monkeypatch.setattr(fuzz_checks, "decide", always_impossible)  # the boundary check decides with it
    with pytest.raises(AssertionError):
        assert_minimums(run_boundaries(examples=EXAMPLES, shrink=False), "boundaries", EXAMPLES)


def test_a_real_analyzer_reaches_the_minimums_in_a_short_run():
    """The minimums scale with the examples: 40 scenes are enough for them (so the tests above
    fail for the broken analyzers' sake, not for the short run's)."""
    assert_minimums(run_scenes(examples=40), "scenes", 40)


def test_decide_on_a_hand_made_boundary_case():
    # Rows (1, -1) and (-1, -1) with n_y = 1: λ = (1/2, 1/2) gives (0, -1), impossible, and the
    # same rows with the z-entries made +1e-13 are feasible (c = (0, 1)) with a tiny margin.
    values = np.array([[1.0, -1.0], [-1.0, -1.0]])
    decision = decide(values / np.sqrt(2.0), 1, TOLERANCES)
    assert decision.verdict is Verdict.IMPOSSIBLE
    assert check_certificate(values, 1, decision.certificate).holds
    feasible = np.array([[1.0, 1e-13], [-1.0, 1e-13]])
    decision = decide(feasible / np.linalg.norm(feasible, axis=1)[:, None], 1, TOLERANCES)
    assert decision.verdict is not Verdict.POSSIBLE or check_witness(feasible, 1, decision.witness).holds
    if decision.verdict is Verdict.IMPOSSIBLE:  # within tolerance only: the exact check must refuse it
        assert not check_certificate(feasible, 1, decision.certificate).holds


def test_a_contact_that_slips_only_by_rounding_is_refused():
    # Planar: arm0 (RZ, position) carries arm1 (PX, effort); arm2 (PY, effort) is on the world.
    # Contact c1 is between link0 and link1, which only arm1 moves apart, and the plan gives
    # arm1 a velocity of 0 (6.6e-19 after rounding): c1 does not slip. Its slip speed is
    # compared with the plan's speed scale, not its own (rounding-level) one, so it is refused
    # instead of getting a sliding direction made of rounding noise.
    scene = random_scene(5153, True, 0, 3, 2, 0)
    analyzer = scene.analyzer()
    with pytest.raises(NoSlipError, match="c1"):
        analyzer.analyze(scene.q, scene.v_plan)
