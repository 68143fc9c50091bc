"""Non-finite data is never decided (NaN or infinite velocities, intensities, efforts, gravity, matrix).

Reproductions: finite but huge efforts (1.7e308) overflow the intensities to [nan, -inf, -inf],
which used to pass condition 3 and come out ``impossible``; a block of 1e308 kg under gravity
10 gave NaN intensities, ``impossible`` and ``verify()`` True; a model gravity of NaN or −inf gave
``impossible``. Now each is ``not-stable`` with the quantity named, in the single and the
batched paths alike, and ``verify()`` is False.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

from jampin import InputError, JamAnalyzer, Verdict
from jampin.analysis.stability import stacked_cones
from jampin.cli.exit_codes import EXIT_NOT_STABLE
from jampin.cli.main import main
from jampin.contacts.contact import Mode
from jampin.contacts.layout import ContactLayout
from jampin.files.scene_file import bundled_files
from jampin.scenes import block_in_palm
from jampin.scenes.block_in_palm import block_in_palm_contacts, block_in_palm_model

ROLES = {"finger_joint": "position"}


def assert_not_decided(result, quantity: str) -> None:
    assert result.verdict is Verdict.NOT_STABLE, result.verdict
    assert quantity in result.failure.detail, result.failure.detail
    assert not result.verify() and not result.verify(exact=True)
    assert result.witness is None and result.certificate is None


def test_huge_efforts_in_a_scene_file_are_not_stable(tmp_path, capsys):
    text = bundled_files()["block_in_palm"].read_text().replace(
        "v = { finger_joint = -1.0 }", "v = { finger_joint = -1.0 }\ntau = { block_planar = [0.0, 1.7e308, 1.7e308] }"
    )
    assert "1.7e308" in text
    path = tmp_path / "block_in_palm.toml"
    path.write_text(text)
    assert main(["analyze", str(path)]) == EXIT_NOT_STABLE
    out = capsys.readouterr().out
    assert "verdict     not-stable" in out and "non-finite contact intensities c" in out


def test_a_huge_mass_gives_non_finite_gravity_not_a_verdict():
    # 1e308 kg overflows the block's inertia: the model itself is refused, naming the joint
    with pytest.raises(InputError, match=r"model joint 'block_planar': its inertia .* NaN or infinite"):
        block_in_palm(mass=1e308, gravity=10)
    # a finite model whose gravity effort overflows at q: not decided
    scene = block_in_palm(mass=1e307, gravity=1e10)
    assert_not_decided(scene.analyze(0.3), "generalized gravity g(q)")
    batch = scene.analyze_batch([0.3, 0.5])
    assert batch.verdicts == (Verdict.NOT_STABLE,) * 2
    assert all("generalized gravity" in batch.failure(i).detail for i in range(2))


@pytest.mark.parametrize("value", [np.nan, -np.inf])
def test_a_non_finite_model_gravity(value):
    model = block_in_palm_model(1.0, 2.0, 1.0, 1.0)
    contacts = block_in_palm_contacts(0.5, 1.0, 2.0)
    analyzer = JamAnalyzer(model, contacts, ROLES, plane="xy")
    model.gravity = pin.Motion(np.array([0.0, value, 0.0]), np.zeros(3))
    point = block_in_palm().plan(0.3)
    assert_not_decided(analyzer.analyze(point.q, point.v_plan), "generalized gravity g(q)")
    batch = analyzer.analyze_batch(np.array([point.q, point.q]), np.array([[-1.0], [-1.0]]))
    assert batch.verdicts == (Verdict.NOT_STABLE,) * 2 and batch.failed.tolist() == [2, 2]
    assert analyzer.analyze_points([point]).verdicts == (Verdict.NOT_STABLE,)
    with pytest.raises(InputError, match=r"model\.gravity: must be finite"):
        JamAnalyzer(model, contacts, ROLES, plane="xy")


def test_huge_efforts_in_every_path():
    scene = block_in_palm()
    point = replace(scene.plan(0.3), tau={"block_planar": [0.0, 1.7e308, 1.7e308]})
    analyzer = scene.analyzer
    assert_not_decided(analyzer.analyze(point.q, point.v_plan, point.tau), "contact intensities c")
    points = analyzer.analyze_points([scene.plan(0.3), point, scene.plan(0.5)])
    assert points.verdicts == (Verdict.IMPOSSIBLE, Verdict.NOT_STABLE, Verdict.IMPOSSIBLE)
    taus = np.array([[0.0, 0.0, 0.0], [0.0, 1.7e308, 1.7e308]])
    batch = analyzer.analyze_batch(np.array([point.q, point.q]), np.array([-1.0]), taus)
    assert batch.verdicts == (Verdict.IMPOSSIBLE, Verdict.NOT_STABLE)
    assert not batch.result(1).verify() and batch.result(0).verify()


def test_an_overflowing_plan_velocity_is_not_decided():
    point = block_in_palm().plan(0.3)
    result = block_in_palm().analyzer.analyze(point.q, {"finger_joint": 1e308})
    assert_not_decided(result, "slip speed")


def test_condition_3_fails_on_nan_and_infinite_intensities():
    layout = ContactLayout.build((Mode.SLIDING, Mode.ROLLING), np.array([0.5, 0.5]), True)
    for bad in ([np.nan, 1.0, 0.1], [1.0, np.nan, 0.1], [1.0, 1.0, np.nan], [-np.inf, 1.0, 0.1], [1.0, np.inf, np.inf]):
        pulls, outside = stacked_cones(np.array([bad]), layout, 1e-9)
        assert (pulls | outside).any(), bad
    pulls, outside = stacked_cones(np.array([[1.0, 1.0, 0.1]]), layout, 1e-9)
    assert not (pulls | outside).any()


def test_verify_is_false_on_non_finite_data():
    result = block_in_palm().analyze(0.3)
    assert result.verify() and result.finite()
    for field in ("intensities", "position_efforts", "velocity"):
        broken = np.array(getattr(result, field), dtype=float)
        broken[0] = np.nan
        assert not replace(result, **{field: broken}).verify()
    matrix = replace(result.jamming_matrix, values=result.jamming_matrix.values * np.inf)
    assert not replace(result, jamming_matrix=matrix).verify(exact=True)


def test_the_decision_never_decides_a_non_finite_matrix():
    from jampin import Tolerances
    from jampin.decision.certificate import decide

    for matrix in ([[np.nan, -1.0]], [[-1.0, -1.0], [np.inf, 0.0]], [[-np.inf, -1.0], [-1.0, -1.0]]):
        decision = decide(np.array(matrix), 1, Tolerances())
        assert decision.verdict is Verdict.UNDETERMINED and decision.certificate is None and decision.witness is None
        assert "NaN or infinite" in decision.solver_status
