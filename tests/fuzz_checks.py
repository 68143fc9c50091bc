"""The checks of the hunt for a false ``impossible``, shared by the tests and tools/hunt_false_impossible.py.

Each check takes one case (a random scene, a scene pushed to its boundary, a raw matrix),
an analyzer factory (so a test can hand in a deliberately broken analyzer) and a tally
(a :class:`collections.Counter`) in which it counts what it exercised: how many cases were
decided, with which verdict, how many boundaries were found. A check raises
AssertionError on a false ``impossible`` (an independent oracle, HiGHS or vertex enumeration,
finds a witness the certificate rules out) or on any proof that fails; a case that cannot be
analysed is counted, never silently skipped, and :func:`assert_minimums` fails a run that
decided too little to mean anything.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import replace

import numpy as np
import pinocchio as pin
from oracles import highs_margin, vertex_margin
from random_scenes import RandomScene, analyze_stable

from jampin import JamAnalyzer, JampinError, Tolerances, Verdict
from jampin.decision.certificate import decide
from jampin.decision.exact import check_certificate, check_witness

TOLERANCES = Tolerances()
AnalyzerFactory = Callable[[RandomScene, Tolerances], JamAnalyzer]


def real_analyzer(scene: RandomScene, tolerances: Tolerances) -> JamAnalyzer:
    """The analyzer under test: jampin's, on the scene's model, contacts and roles."""
    return scene.analyzer(tolerances)


# (tally key, minimum count per example) that a run must reach.
MINIMUMS = {
    "scenes": (("scene:decided", 0.15), ("scene:verdict:impossible", 0.03),
               ("scene:verdict:possible", 0.05), ("matrix-rebuilt", 0.05)),
    "boundaries": (("boundary-scenes", 0.03), ("boundaries-found", 0.01), ("boundary-probes", 0.03),
                   ("boundary:verdict:impossible", 0.005), ("boundary:verdict:possible", 0.005)),
    "matrices": (("matrix:decided", 0.5), ("matrix:verdict:impossible", 0.2), ("matrix:verdict:possible", 0.1)),
}


def assert_minimums(tally: Counter, kind: str, examples: int) -> None:
    """Fail unless the run of ``examples`` cases of ``kind`` reached every minimum of :data:`MINIMUMS`."""
    short = {key: tally[key] for key, share in MINIMUMS[kind] if tally[key] < max(1, int(share * examples))}
    assert not short, f"the {kind} fuzz exercised too little in {examples} examples: {short}; tally {dict(tally)}"


def assert_no_false_impossible(values: np.ndarray, n_y: int, normalized: np.ndarray, verdict: Verdict,
                               certificate, witness, residual: float, context: str,
                               require_exact_proof: bool, tag: str, tally: Counter,
                               worst: dict[str, float] | None = None) -> None:
    """The verdict on ``values`` is consistent with the independent oracles.

    * possible: the witness holds exactly.
    * impossible: no oracle (HiGHS; vertex enumeration on small cases) finds a
      witness that holds exactly and has a normalized margin above the bound the
      certificate gives (0 if the certificate holds exactly, else its residual
      ``residual``, the documented tolerance). With ``require_exact_proof`` the
      certificate must moreover hold exactly.
    """
    tally[f"{tag}:verdict:{verdict.value}"] += 1
    if verdict in (Verdict.POSSIBLE, Verdict.IMPOSSIBLE):
        tally[f"{tag}:decided"] += 1
    if verdict is Verdict.POSSIBLE:
        assert witness is not None, context
        assert check_witness(values, n_y, witness).holds, f"witness fails exactly: {context}"
        return
    if verdict is not Verdict.IMPOSSIBLE:
        return
    assert certificate is not None, context
    proof = check_certificate(values, n_y, certificate)
    tally[f"{tag}:impossible:" + ("exact" if proof.holds else "within-residual-only")] += 1
    oracles = [("highs", *highs_margin(normalized, n_y))]
    if values.shape[0] <= 4 and values.shape[1] <= 4:
        oracles.append(("vertices", *vertex_margin(normalized, n_y)))
        tally["vertex-searches"] += 1
    bound = 0.0 if proof.holds else residual
    for name, margin, c in oracles:
        if c is None or not check_witness(values, n_y, c).holds:
            continue
        achieved = float(np.min(normalized @ c))
        if proof.holds or achieved > bound + 1e-12:
            tally["FALSE-IMPOSSIBLE"] += 1
            raise AssertionError(
                f"FALSE IMPOSSIBLE: {name} finds a witness with normalized margin {achieved:.3g} "
                f"(bound {bound:.3g}) that holds exactly; matrix={values.tolist()} n_y={n_y} "
                f"witness={c.tolist()} certificate={np.asarray(certificate).tolist()} ({context})"
            )
        tally[f"{tag}:impossible:tiny-witness-within-residual"] += 1
        if worst is not None:
            worst[tag] = max(worst.get(tag, 0.0), achieved)
    if require_exact_proof:
        assert proof.holds, f"impossible does not verify exactly ({proof.detail}): {context}"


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
        # A frictionless contact's cone is its normal ray: converting to rolling adds no force off it.
        y_cols.append(relative.T @ np.cross(normal, s) * (contact.mu > 0.0))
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

    Recomputed independently of the core, which must refuse every such contact with
    ``NoSlipError``.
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


def check_scene(scene: RandomScene, tally: Counter, factory: AnalyzerFactory = real_analyzer,
                worst: dict[str, float] | None = None) -> None:
    """Analyse a random scene (with stabilizing efforts if needed) and hold every verdict to the oracles."""
    tally["scenes"] += 1
    try:
        analyzer = factory(scene, TOLERANCES)
        result, tau = analyze_stable(scene, analyzer)
    except JampinError as error:  # e.g. a sliding contact that does not slip under the plan
        tally[f"input-error:{type(error).__name__}"] += 1
        return
    tally[f"planar:{scene.planar}"] += 1
    if result.failure is not None:
        tally[f"not-stable:{result.failure.condition}"] += 1
    matrix = result.jamming_matrix
    if matrix is None:
        tally["no-matrix"] += 1
        return
    context = scene.describe()
    assert not noise_level_slips(scene, result), context  # the core refuses them (NoSlipError)
    if result.verdict in (Verdict.POSSIBLE, Verdict.IMPOSSIBLE):
        assert result.verify(), context
    check = dict(values=matrix.values, n_y=matrix.n_y, normalized=matrix.normalized, context=context,
                 tally=tally, worst=worst)
    assert_no_false_impossible(verdict=result.verdict, certificate=result.certificate, witness=result.witness,
                               residual=result.proof_value, require_exact_proof=False, tag="scene", **check)
    strict = factory(scene, Tolerances(require_exact=True)).analyze(scene.q, scene.v_plan, tau=tau)
    assert strict.verdict in (result.verdict, Verdict.UNDETERMINED), context
    if strict.verdict is not result.verdict:
        tally["exact-mode:downgraded-to-undetermined"] += 1
    if strict.verdict in (Verdict.POSSIBLE, Verdict.IMPOSSIBLE):
        tally[f"exact-mode:{strict.verdict.value}"] += 1
        assert strict.exact.holds and strict.verify(exact=True), context
    assert_no_false_impossible(verdict=strict.verdict, certificate=strict.certificate, witness=strict.witness,
                               residual=strict.proof_value, require_exact_proof=True, tag="scene-exact-mode",
                               **check)
    if result.failure is not None:  # condition 3 failed: decide the matrix anyway (M does not depend on τ)
        decision = decide(matrix.normalized, matrix.n_y, TOLERANCES)
        certificate = None if decision.certificate is None else decision.certificate / matrix.row_scale
        assert_no_false_impossible(verdict=decision.verdict, certificate=certificate, witness=decision.witness,
                                   residual=decision.proof_value, require_exact_proof=False,
                                   tag="scene-unstable", **check)
    if matrix.values.size and result.conditioning.statics < 1e6:
        rebuilt, scale = independent_jamming_matrix(scene, analyzer, result, tau)
        tolerance = 1e-9 * result.conditioning.statics * max(scale, 1e-300)
        tally["matrix-rebuilt"] += 1
        assert np.allclose(matrix.values, rebuilt, rtol=1e-7, atol=tolerance), (
            f"jamming matrix {matrix.values.tolist()} != independent {rebuilt.tolist()}: {context}"
        )


def check_boundary(scene: RandomScene, k: int, tally: Counter, factory: AnalyzerFactory = real_analyzer,
                   worst: dict[str, float] | None = None) -> None:
    """Move a verified-impossible scene (μ up, the arm along a random direction) to where
    impossibility is lost, bisect to the boundary, and probe at 10⁻ᵏ either side of it."""
    rng = np.random.default_rng(scene.seed + 2)
    arm = [scene.model.joints[scene.model.getJointId(n)] for n in scene.roles]
    shift = np.zeros(scene.model.nq)
    for joint in arm:
        shift[joint.idx_q] = rng.normal()

    def decide_at(t: float):
        contacts = tuple(replace(c, mu=c.mu * 10.0 ** (2 * t)) for c in scene.contacts)
        moved = replace(scene, contacts=contacts, q=scene.q + t * shift)
        try:
            res = factory(moved, TOLERANCES).analyze(moved.q, moved.v_plan)
        except JampinError as error:
            tally[f"boundary:input-error:{type(error).__name__}"] += 1
            return None
        if res.jamming_matrix is None or res.jamming_matrix.values.size == 0:
            tally["boundary:no-matrix"] += 1
            return None
        m = res.jamming_matrix
        return m, decide(m.normalized, m.n_y, TOLERANCES)

    tally["boundary:scenes-tried"] += 1
    start = decide_at(0.0)
    if start is None or start[1].verdict is not Verdict.IMPOSSIBLE:
        return
    tally["boundary-scenes"] += 1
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
        tally["boundary:stays-impossible"] += 1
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
    tally["boundaries-found"] += 1
    for t in (low - 10.0**-k, low, high, high + 10.0**-k):
        probe = decide_at(t)
        if probe is None:
            continue
        m, decision = probe
        tally["boundary-probes"] += 1
        certificate = None if decision.certificate is None else decision.certificate / m.row_scale
        assert_no_false_impossible(
            m.values, m.n_y, m.normalized, decision.verdict, certificate, decision.witness,
            decision.proof_value, f"t={t!r}: {scene.describe()}", False, "boundary", tally, worst,
        )


def check_matrix(values: np.ndarray, n_y: int, kind: str, tally: Counter,
                 decide_matrix: Callable = decide, worst: dict[str, float] | None = None) -> None:
    """Decide a raw matrix (rows scaled to unit norm without overflow) and hold it to the oracles."""
    tally[f"matrix:{kind}"] += 1
    peak = np.max(np.abs(values), axis=1, keepdims=True)
    peak[peak == 0.0] = 1.0
    norms = peak[:, 0] * np.linalg.norm(values / peak, axis=1)  # no under/overflow
    row_scale = np.maximum(norms, 1e-300)
    normalized = values / row_scale[:, None]
    decision = decide_matrix(normalized, n_y, TOLERANCES)
    certificate = None if decision.certificate is None else decision.certificate / row_scale
    if certificate is not None and not np.all(np.isfinite(certificate)):
        certificate = decision.certificate  # the weights on the normalized rows still make a proof
        values = normalized
    assert_no_false_impossible(
        values, n_y, normalized, decision.verdict, certificate, decision.witness,
        decision.proof_value, f"{kind} {values.tolist()} n_y={n_y}", False, "matrix", tally, worst,
    )
