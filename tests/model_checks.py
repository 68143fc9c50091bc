"""Model-layer checks of the hunt: perturbations of the model that must never change a verdict.

Shared by tests/test_sound_defaults.py and tools/hunt_false_impossible.py (``--kind model``).
On one random scene (docs/theory.md §4, §6):

* adding a position-controlled wheel that no contact touches changes no verdict;
* rates of 1e-2 · ``Tolerances.moving`` (measured at the contacts) on the joints the analysis
  found standing still change
  neither the verdict nor E_J (where the plan stays first-order stable: the rates do move the
  slip, so a contact at the edge of its cone may leave it);
* μ = 0 at every sliding contact gives ``impossible``, verified, wherever first-order stable;
* the ``each`` policy is ``impossible`` only where the default is, and only if every row of the
  jamming matrix is impossible on its own.

A check raises AssertionError with the scene's description; what it exercised goes to the tally.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import replace

import numpy as np
import pinocchio as pin
from random_scenes import RandomScene, analyze_stable

from jampin import JamAnalyzer, JampinError, Verdict
from jampin.analysis.stacked_analysis import configuration_view
from jampin.decision.certificate import row_margins

WHEEL = "wheel_spin"


def with_wheel(model: pin.Model) -> pin.Model:
    """``model`` with a wheel ``wheel_spin`` (about z, on the universe) that nothing touches."""
    wheel = model.copy()
    joint = wheel.addJoint(0, pin.JointModelRZ(), pin.SE3(np.eye(3), np.array([5.0, 5.0, 0.0])), WHEEL)
    wheel.appendBodyToJoint(joint, pin.Inertia.FromCylinder(1.0, 0.1, 0.05), pin.SE3.Identity())
    wheel.addBodyFrame("wheel", joint, pin.SE3.Identity(), wheel.addJointFrame(joint))
    return wheel


def wheeled(analyzer: JamAnalyzer) -> JamAnalyzer:
    """The same analysis with the decoupled wheel added and position-controlled."""
    roles = dict(analyzer.roles or {})
    roles[WHEEL] = "position"
    return JamAnalyzer(with_wheel(analyzer.model), analyzer.contacts, roles, analyzer.plane, analyzer.tolerances)


def standing_rates(analyzer: JamAnalyzer, scene: RandomScene, still: list[str], rng: np.random.Generator) -> dict:
    """Rates (random signs) giving each joint of ``still`` a speed at the contacts of 1e-2 ·
    ``Tolerances.moving`` of the fastest joint's, by the analysis' own measure, recomputed here."""
    view = configuration_view(analyzer.setup, scene.q)
    labels = list(analyzer.position_labels)
    lever = view.column_norms[0][:, analyzer.partition.group_two].max(axis=0)
    rates = np.array([scene.v_plan[label] for label in labels])
    top = np.max(np.abs(rates) * lever)
    size = 1e-2 * analyzer.tolerances.moving * top
    # a joint that moves no contact (lever 0, held in the plan) may take any rate: it stays free
    return {label: float(rng.choice([-1.0, 1.0])) * (size / lever[labels.index(label)] if lever[labels.index(label)] > 0
                                                      else 1e-3 * np.abs(rates).max()) for label in still}


def check_model(scene: RandomScene, tally: Counter) -> None:
    """The model-layer invariances on one random scene (see the module docstring)."""
    tally["model-scenes"] += 1
    analyzer = scene.analyzer()
    try:
        result, tau = analyze_stable(scene, analyzer)
    except JampinError as error:
        tally[f"model:input-error:{type(error).__name__}"] += 1
        return
    if result.failure is not None:
        tally["model:not-stable"] += 1
        return
    context = scene.describe()
    tally["model:decided"] += 1
    tally[f"model:verdict:{result.verdict.value}"] += 1
    rng = np.random.default_rng(scene.seed + 3)
    wheel = wheeled(analyzer).analyze(np.r_[scene.q, 0.3], {**scene.v_plan, WHEEL: float(rng.choice([-2.0, 0.5]))}, tau)
    assert wheel.verdict is result.verdict, f"a decoupled wheel changed the verdict: {context}"
    assert wheel.left_out.get(WHEEL) == "free" or not wheel.jamming_matrix.values.any(), context
    tally["model:wheel"] += 1
    still = [label for label, reason in result.left_out.items() if reason == "still"]
    if still:
        plan = {**scene.v_plan, **standing_rates(analyzer, scene, still, rng)}
        try:
            again = analyzer.analyze(scene.q, plan, tau)
        except JampinError as error:  # e.g. the new rate makes a slip of rounding size
            tally[f"model:perturbed-error:{type(error).__name__}"] += 1
        else:  # the rates move the slip, hence the intensities: condition 3 may flip at its boundary
            if again.failure is not None:
                tally["model:perturbed-not-stable"] += 1
            else:
                assert again.verdict is result.verdict, f"rates below Tolerances.moving changed the verdict: {context}"
                if result.jamming_matrix.values.any():  # (a zero matrix keeps every candidate as its proof)
                    assert again.jammed_joints == result.jammed_joints, context
                tally["model:perturbed"] += 1
    sliding_free = [replace(c, mu=0.0) if c.mode == "sliding" else c for c in scene.contacts]
    try:
        frictionless = JamAnalyzer(scene.model, sliding_free, scene.roles, analyzer.plane).analyze(
            scene.q, scene.v_plan, tau)
    except JampinError as error:
        tally[f"model:frictionless-error:{type(error).__name__}"] += 1
    else:
        if frictionless.failure is None:
            assert not frictionless.jamming_matrix.values.any(), context
            assert frictionless.verdict is Verdict.IMPOSSIBLE and frictionless.verify(), context
            tally["model:frictionless-impossible"] += 1
    each = analyzer.analyze(scene.q, scene.v_plan, tau, jammed="each")
    tally[f"model:each:{each.verdict.value}"] += 1
    if each.verdict is Verdict.IMPOSSIBLE:
        assert result.verdict is Verdict.IMPOSSIBLE and each.verify(), context
        rows = result.jamming_matrix
        alone = row_margins(rows.normalized, rows.n_y)
        assert np.all(alone <= analyzer.tolerances.certificate_residual), f"'each' certified a row that jams alone: {context}"
    elif each.verdict is Verdict.POSSIBLE:
        assert each.verify() and len(each.jammed_joints) == 1, context
