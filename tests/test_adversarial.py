"""Adversarial tests: hunting for a false ``impossible`` (issue 8, item 4).

A false ``impossible`` tells a planner a plan is safe when it is not. Here
random planar and 3D scenes (built in code: workpieces on free-flyer or planar
joints, revolute/prismatic manipulator trees, random contacts, modes, μ and
roles), matrices pushed towards the boundary of impossibility, and raw
matrices fed to :func:`jampin.certificate.decide` are checked against
oracles that share no code with jampin's decision: the margin LP solved by
scipy's HiGHS and, for small cases, by enumerating every vertex of its
polytope. The jamming matrix itself is cross-checked against an independent
construction from the equilibrium equations (Jacobians computed another way,
efforts changed through the public ``tau`` argument).

Example counts: ``JAMPIN_FUZZ_EXAMPLES`` (default 300 per test, derandomized
so CI is reproducible); set ``JAMPIN_FUZZ_RANDOM=1`` for fresh random draws and
``JAMPIN_FUZZ_LOG=<file>`` to append the tally of what was tried.
"""

from __future__ import annotations

import json
import os
from collections import Counter
from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, given, note, settings
from hypothesis import strategies as st

from jampin import JampinError, NoSlipError, Tolerances, Verdict
from jampin.certificate import decide
from jampin.exact import check_certificate, check_witness
from oracles import highs_margin, vertex_margin
from random_scenes import RandomScene, analyze_stable, random_scene

EXAMPLES = int(os.environ.get("JAMPIN_FUZZ_EXAMPLES", "300"))
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=os.environ.get("JAMPIN_FUZZ_RANDOM") != "1",
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    database=None,
)
TOLERANCES = Tolerances()
TALLY: Counter = Counter()
WORST: dict[str, float] = {}  # largest normalized margin of an exact witness left within the residual


@pytest.fixture(scope="module", autouse=True)
def tally_report():
    yield
    path = os.environ.get("JAMPIN_FUZZ_LOG")
    if path:
        with open(path, "a") as stream:
            tally = {str(k): v for k, v in TALLY.items()}
            stream.write(json.dumps({"examples": EXAMPLES, **tally, "worst_tiny_witness": WORST}) + "\n")


# --- the oracle check shared by every test -------------------------------------------------------


def assert_no_false_impossible(values: np.ndarray, n_y: int, normalized: np.ndarray, verdict: Verdict,
                               certificate, witness, residual: float, context: str,
                               require_exact_proof: bool, tag: str) -> None:
    """The verdict on ``values`` is consistent with the independent oracles.

    * possible: the witness holds exactly.
    * impossible: no oracle (HiGHS; vertex enumeration on small cases) finds a
      witness that holds exactly and has a normalized margin above the bound the
      certificate gives (0 if the certificate holds exactly, else its residual
      ``residual``, the documented tolerance). With ``require_exact_proof`` the
      certificate must moreover hold exactly.
    """
    TALLY[f"{tag}:verdict:{verdict.value}"] += 1
    if verdict is Verdict.POSSIBLE:
        assert witness is not None, context
        assert check_witness(values, n_y, witness).holds, f"witness fails exactly: {context}"
        return
    if verdict is not Verdict.IMPOSSIBLE:
        return
    assert certificate is not None, context
    proof = check_certificate(values, n_y, certificate)
    TALLY[f"{tag}:impossible:" + ("exact" if proof.holds else "within-residual-only")] += 1
    oracles = [("highs", *highs_margin(normalized, n_y))]
    if values.shape[0] <= 4 and values.shape[1] <= 4:
        oracles.append(("vertices", *vertex_margin(normalized, n_y)))
        TALLY["vertex-searches"] += 1
    bound = 0.0 if proof.holds else residual
    for name, margin, c in oracles:
        if c is None or not check_witness(values, n_y, c).holds:
            continue
        achieved = float(np.min(normalized @ c))
        if proof.holds or achieved > bound + 1e-12:
            TALLY["FALSE-IMPOSSIBLE"] += 1
            raise AssertionError(
                f"FALSE IMPOSSIBLE: {name} finds a witness with normalized margin {achieved:.3g} "
                f"(bound {bound:.3g}) that holds exactly; matrix={values.tolist()} n_y={n_y} "
                f"witness={c.tolist()} certificate={np.asarray(certificate).tolist()} ({context})"
            )
        TALLY[f"{tag}:impossible:tiny-witness-within-residual"] += 1
        WORST[tag] = max(WORST.get(tag, 0.0), achieved)
    if require_exact_proof:
        assert proof.holds, f"impossible does not verify exactly ({proof.detail}): {context}"


# --- random scenes ------------------------------------------------------------------------------


@st.composite
def scene_specs(draw) -> RandomScene:
    planar = draw(st.booleans())
    n_work = draw(st.integers(0, 2 if planar else 1))
    n_arm = draw(st.integers(1, 3))
    n_effort = draw(st.integers(0, n_arm - 1))
    free = (3 if planar else 6) * n_work + n_effort
    if free == 0:
        n_effort, n_arm = 1, max(n_arm, 2)
        free = 1
    n_rolling = draw(st.integers(0, free // (2 if planar else 3)))
    seed = draw(st.integers(0, 2**31 - 1))
    length = draw(st.sampled_from([1.0, 1.0, 1e-3, 1e2]))
    mass = draw(st.sampled_from([1.0, 1.0, 1e-3, 1e3]))
    scene = random_scene(seed, planar, n_work, n_arm, n_effort, n_rolling, length, mass)
    assert scene is not None
    return scene


def point_jacobian_lwa(model: pin.Model, data: pin.Data, body: str, point: np.ndarray) -> np.ndarray:
    """Jacobian of the world velocity of ``body``'s material point at ``point``, via LOCAL_WORLD_ALIGNED."""
    if body == "universe":
        return np.zeros((3, model.nv))
    joint = model.frames[model.getFrameId(body)].parentJoint
    jacobian = pin.getJointJacobian(model, data, joint, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    return jacobian[:3] - pin.skew(point - data.oMi[joint].translation) @ jacobian[3:]


def independent_jamming_matrix(scene: RandomScene, analyzer, result, tau) -> tuple[np.ndarray, float]:
    """``X E_J M`` rebuilt from the equilibrium equations, and the size of its terms.

    An extra force ``Φʸᶻ c`` at the sliding contacts is applied through the
    public ``tau`` of group I; the analyzer's ``τ_II`` then changes by
    ``−Φ_II Φ_I⁻¹ Φʸᶻ_I c``, and ``Δτ_II = that − Φʸᶻ_II c`` is ``M c`` (eq. 5).
    """
    model = scene.model
    data = model.createData()
    pin.computeJointJacobians(model, data, scene.q)
    y_cols, z_cols = [], []
    for contact, direction in zip(scene.contacts, result.sliding_directions):
        if contact.mode != "sliding":
            continue
        point, normal = np.asarray(contact.point, float), np.asarray(contact.normal, float)
        relative = point_jacobian_lwa(model, data, contact.body_b, point) - point_jacobian_lwa(
            model, data, contact.body_a, point
        )
        slip = relative @ result.velocity
        slip = slip - normal * (normal @ slip)
        s = slip / np.linalg.norm(slip)
        assert np.allclose(s, direction, atol=1e-8), "sliding direction differs from an independent one"
        y_cols.append(relative.T @ np.cross(normal, s))
        z_cols.append(relative.T @ (normal + contact.mu * s))
    columns = ([] if scene.planar else y_cols) + z_cols
    one, two = analyzer.partition.group_one, analyzer.partition.group_two
    base_tau = np.zeros(len(one)) if tau is None else tau
    labels = list(analyzer.position_labels)
    rows = [labels.index(r) for r in result.jamming_matrix.rows]
    signs = np.sign([scene.v_plan[labels[i]] for i in rows])
    matrix = np.zeros((len(rows), len(columns)))
    scale = 0.0
    for i, column in enumerate(columns):
        pushed = analyzer.analyze(scene.q, scene.v_plan, tau=base_tau + column[one])
        change = pushed.position_efforts - column[two] - result.position_efforts
        matrix[:, i] = signs * change[rows]
        scale = max(scale, np.abs(column).max(), np.abs(pushed.position_efforts).max())
    return matrix, scale


def noise_level_slips(scene: RandomScene, result) -> list[str]:
    """Sliding contacts whose slip is rounding noise against the whole plan's speed scale.

    Recomputed independently of the core, which must refuse every such contact
    with ``NoSlipError`` (``test_a_contact_that_slips_only_by_rounding_is_refused``).
    """
    model = scene.model
    data = model.createData()
    pin.computeJointJacobians(model, data, scene.q)
    speeds, scales = [], []
    for contact in scene.contacts:
        point, normal = np.asarray(contact.point, float), np.asarray(contact.normal, float)
        relative = point_jacobian_lwa(model, data, contact.body_b, point) - point_jacobian_lwa(
            model, data, contact.body_a, point
        )
        slip = relative @ result.velocity
        speeds.append(np.linalg.norm(slip - normal * (normal @ slip)))
        scales.append(np.linalg.norm(relative, axis=0) @ np.abs(result.velocity))
    overall = max(scales)
    return [
        c.name for c, speed in zip(scene.contacts, speeds)
        if c.mode == "sliding" and speed <= 1e-9 * overall
    ]


@FUZZ
@given(scene=scene_specs())
def test_random_scenes_never_give_a_false_impossible(scene: RandomScene):
    note(scene.describe())
    TALLY["scenes"] += 1
    try:
        analyzer = scene.analyzer()
        result, tau = analyze_stable(scene, analyzer)
    except JampinError as error:  # e.g. a sliding contact that does not slip under the plan
        TALLY[f"input-error:{type(error).__name__}"] += 1
        return
    TALLY[f"planar:{scene.planar}"] += 1
    if result.failure is not None:
        TALLY[f"not-stable:{result.failure.condition}"] += 1
    matrix = result.jamming_matrix
    if matrix is None:
        return
    context = scene.describe()
    assert not noise_level_slips(scene, result), context  # the core refuses them (NoSlipError)
    if result.verdict in (Verdict.POSSIBLE, Verdict.IMPOSSIBLE):
        assert result.verify(), context
    assert_no_false_impossible(
        matrix.values, matrix.n_y, matrix.normalized, result.verdict, result.certificate,
        result.witness, result.proof_value, context, require_exact_proof=False, tag="scene",
    )
    strict = scene.analyzer(Tolerances(require_exact=True)).analyze(scene.q, scene.v_plan, tau=tau)
    assert strict.verdict in (result.verdict, Verdict.UNDETERMINED), context
    if strict.verdict is not result.verdict:
        TALLY["exact-mode:downgraded-to-undetermined"] += 1
    if strict.verdict in (Verdict.POSSIBLE, Verdict.IMPOSSIBLE):
        TALLY[f"exact-mode:{strict.verdict.value}"] += 1
        assert strict.exact.holds and strict.verify(exact=True), context
    assert_no_false_impossible(
        matrix.values, matrix.n_y, matrix.normalized, strict.verdict, strict.certificate,
        strict.witness, strict.proof_value, context, require_exact_proof=True, tag="scene-exact-mode",
    )
    if result.failure is not None:  # condition 3 failed: decide the matrix anyway (M does not depend on τ)
        decision = decide(matrix.normalized, matrix.n_y, TOLERANCES)
        certificate = None if decision.certificate is None else decision.certificate / matrix.row_scale
        assert_no_false_impossible(
            matrix.values, matrix.n_y, matrix.normalized, decision.verdict, certificate,
            decision.witness, decision.proof_value, context, require_exact_proof=False, tag="scene-unstable",
        )
    if matrix.values.size and result.conditioning.statics < 1e6:
        rebuilt, scale = independent_jamming_matrix(scene, analyzer, result, tau)
        tolerance = 1e-9 * result.conditioning.statics * max(scale, 1e-300)
        TALLY["matrix-rebuilt"] += 1
        assert np.allclose(matrix.values, rebuilt, rtol=1e-7, atol=tolerance), (
            f"jamming matrix {matrix.values.tolist()} != independent {rebuilt.tolist()}: {context}"
        )


@FUZZ
@given(scene=scene_specs(), k=st.integers(1, 12))
def test_impossible_scenes_pushed_to_their_boundary(scene: RandomScene, k: int):
    """Move a verified-impossible scene (μ up, the arm along a random direction) to where
    impossibility is lost, bisect to the boundary, and probe at 10⁻ᵏ either side of it."""
    note(scene.describe())
    rng = np.random.default_rng(scene.seed + 2)
    arm = [scene.model.joints[scene.model.getJointId(n)] for n in scene.roles]
    shift = np.zeros(scene.model.nq)
    for joint in arm:
        shift[joint.idx_q] = rng.normal()

    def decide_at(t: float):
        contacts = tuple(replace(c, mu=c.mu * 10.0 ** (2 * t)) for c in scene.contacts)
        moved = replace(scene, contacts=contacts, q=scene.q + t * shift)
        try:
            res = moved.analyzer().analyze(moved.q, moved.v_plan)
        except JampinError:
            return None
        if res.jamming_matrix is None or res.jamming_matrix.values.size == 0:
            return None
        m = res.jamming_matrix
        return m, decide(m.normalized, m.n_y, TOLERANCES)

    start = decide_at(0.0)
    if start is None or start[1].verdict is not Verdict.IMPOSSIBLE:
        return
    TALLY["boundary-scenes"] += 1
    low, high = 0.0, None
    for t in np.linspace(0.0625, 1.0, 16):
        probe = decide_at(float(t))
        if probe is None:
            return
        if probe[1].verdict is not Verdict.IMPOSSIBLE:
            high = float(t)
            break
        low = float(t)
    if high is None:
        return
    for _ in range(45):
        middle = 0.5 * (low + high)
        probe = decide_at(middle)
        if probe is None:
            return
        if probe[1].verdict is Verdict.IMPOSSIBLE:
            low = middle
        else:
            high = middle
    TALLY["boundaries-found"] += 1
    for t in (low - 10.0**-k, low, high, high + 10.0**-k):
        probe = decide_at(t)
        if probe is None:
            continue
        m, decision = probe
        TALLY["boundary-probes"] += 1
        certificate = None if decision.certificate is None else decision.certificate / m.row_scale
        assert_no_false_impossible(
            m.values, m.n_y, m.normalized, decision.verdict, certificate, decision.witness,
            decision.proof_value, f"t={t!r}: {scene.describe()}", require_exact_proof=False, tag="boundary",
        )


# --- the decision layer on raw matrices ---------------------------------------------------------


@st.composite
def matrices(draw) -> tuple[np.ndarray, int, str]:
    m = draw(st.integers(1, 6))
    k = draw(st.integers(1, 6))
    n_y = draw(st.integers(0, k))
    kind = draw(st.sampled_from(["gaussian", "rank-deficient", "near-zero-row", "scaled", "signed",
                                 "duplicate", "boundary", "integer"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    values = rng.normal(size=(m, k))
    if kind == "rank-deficient":
        rank = int(rng.integers(1, max(1, min(m, k)) + 1))
        values = rng.normal(size=(m, rank)) @ rng.normal(size=(rank, k))
    elif kind == "near-zero-row":
        values[int(rng.integers(m))] *= 10.0 ** -rng.integers(8, 300)
    elif kind == "scaled":
        values *= 10.0 ** rng.integers(-150, 150, size=(m, 1))
        values *= 10.0 ** rng.integers(-8, 8, size=(1, k))
    elif kind == "signed":  # mostly non-positive z-columns: impossible is likely
        values[:, n_y:] = -np.abs(values[:, n_y:]) * (rng.random((m, k - n_y)) < 0.9)
    elif kind == "duplicate":
        values = np.vstack([values, values[: int(rng.integers(1, m + 1))] * -1.0])
    elif kind == "boundary":  # λᵀ values = −ε [0_y; 1_z] for a random λ > 0
        weights = rng.random(m) + 0.1
        epsilon = float(rng.choice([-1, 1])) * 10.0 ** -rng.integers(1, 15)
        target = np.concatenate([np.zeros(n_y), -epsilon * np.ones(k - n_y)])
        values = values - np.outer(weights, weights @ values - target) / (weights @ weights)
    elif kind == "integer":
        values = rng.integers(-2, 3, size=(m, k)).astype(float)
    return values, n_y, kind


@FUZZ
@given(case=matrices())
def test_decide_on_random_matrices_never_gives_a_false_impossible(case):
    values, n_y, kind = case
    note(f"{kind}: {values.tolist()} n_y={n_y}")
    TALLY[f"matrix:{kind}"] += 1
    peak = np.max(np.abs(values), axis=1, keepdims=True)
    peak[peak == 0.0] = 1.0
    norms = peak[:, 0] * np.linalg.norm(values / peak, axis=1)  # no under/overflow
    row_scale = np.maximum(norms, 1e-300)
    normalized = values / row_scale[:, None]
    decision = decide(normalized, n_y, TOLERANCES)
    certificate = None if decision.certificate is None else decision.certificate / row_scale
    if certificate is not None and not np.all(np.isfinite(certificate)):
        certificate = decision.certificate  # the weights on the normalized rows still make a proof
        values = normalized
    assert_no_false_impossible(
        values, n_y, normalized, decision.verdict, certificate, decision.witness,
        decision.proof_value, f"{kind} {values.tolist()} n_y={n_y}", require_exact_proof=False, tag="matrix",
    )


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
