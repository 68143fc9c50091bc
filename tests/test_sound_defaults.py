"""Sound defaults of the model: which joints are jammed, and what a frictionless contact can do.

The reproductions of docs/theory.md §4 and §6 (noise-level joint rates, a joint no contact
loads, frictionless sliding contacts), each on the real stack, plus the invariances that must
hold for every bundled scene and for random scenes: adding a decoupled moving joint, or
perturbing the rates of standing joints below ``Tolerances.moving``, never changes a verdict;
μ = 0 at every sliding contact gives ``impossible`` (verified) wherever first-order stable.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest
from model_checks import check_model, wheeled, with_wheel
from random_scenes import RandomScene, analyze_stable, random_case, random_scene

import jampin
from jampin import InputError, JamAnalyzer, Tolerances, Verdict, VertexFaceContact
from jampin.plan.friction import with_friction
from jampin.scenes.block_in_palm import (
    FINGER_SPEED,
    block_in_palm,
    block_in_palm_contacts,
    slider_finger_model,
)
from jampin.scenes.peg_in_hole import (
    PegGeometry,
    peg_in_hole,
    peg_in_hole_contacts,
    peg_in_hole_model,
)

BUNDLED = ["block_in_palm", "peg_in_hole", "stacked_boxes", "panda_push", "allegro_ball", "block_in_palm_face"]


# -- 1. noise-level rates do not decide the jammed set ------------------------------------


def test_ik_noise_rates_are_left_out_as_standing_still():
    """The Panda push's own IK leaves rates of ~1e-9 rad/s on joints 1, 3, 5, 7: by default they
    stand still, so E_J is joints 2, 4, 6, the scene's own choice, and the verdict is the same."""
    scene = jampin.scenes.panda_push(start=(0.28, 0.0))
    for s in np.linspace(0.0, 0.03, 4):
        point = scene.plan(float(s))
        named = scene.analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)
        default = scene.analyzer.analyze(point.q, point.v_plan, point.tau)
        assert named.verdict is default.verdict is Verdict.POSSIBLE and default.verify()
        assert default.jammed_joints == ("panda_joint2", "panda_joint4", "panda_joint6")
        assert {"panda_joint1", "panda_joint3", "panda_joint5", "panda_joint7"} <= set(default.left_out)
        assert set(default.left_out.values()) == {"still"}
        text = default.explain()
        assert "jammed joints (E_J): panda_joint2, panda_joint4, panda_joint6" in text
        assert "left out of E_J: panda_joint1, stands still" in text


def test_the_moving_tolerance_is_scale_free_and_settable():
    """A joint is still relative to the plan, not in absolute terms: scaling every rate keeps
    the same E_J; a smaller tolerance lets the IK noise back in (and refuses an unsafe one)."""
    scene = jampin.scenes.panda_push(start=(0.28, 0.0))
    point = scene.plan(0.0)
    base = scene.analyzer.analyze(point.q, point.v_plan, point.tau)
    scaled = {n: 1e3 * np.asarray(v) for n, v in point.v_plan.items()}
    assert scene.analyzer.analyze(point.q, scaled, point.tau).jammed_joints == base.jammed_joints
    strict = scene.analyzer.with_tolerances(Tolerances(moving=1e-6))
    assert strict.analyze(point.q, point.v_plan, point.tau).jammed_joints == base.jammed_joints  # ~1e-8
    with pytest.raises(InputError, match=r"Tolerances.moving: 1e-09 is outside its safe range \[1e-06, 0.1\]"):
        Tolerances(moving=1e-9)


def test_perturbing_standing_rates_below_the_tolerance_never_changes_a_verdict():
    """Every bundled scene: rates of 1e-7 of the plan's fastest (random signs) added to every
    joint the analysis found standing still change neither the verdict nor E_J."""
    rng = np.random.default_rng(7)
    for name in BUNDLED:
        scene = getattr(jampin.scenes, name)()
        analyzer = scene.analyzer
        for s in np.linspace(*scene.default_range, 5):
            point = scene.plan(float(s))
            result = analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)
            still = [label for label, reason in result.left_out.items() if reason == "still"]
            if not still or point.jammed is not None:
                continue
            fastest = max(float(np.max(np.abs(v))) for v in point.v_plan.values())
            plan = dict(point.v_plan)
            for label in still:
                plan[label] = np.asarray(plan[label]) + 1e-7 * fastest * rng.choice([-1.0, 1.0])
            again = analyzer.analyze(point.q, plan, point.tau)
            assert again.verdict is result.verdict, (name, s)
            assert again.jammed_joints == result.jammed_joints, (name, s)


# -- 2. a joint no contact can load is not jammed -----------------------------------------


def test_a_wheel_no_contact_touches_is_free_of_the_jam():
    """The peg in the hole with a spinning wheel: its row of X E_J M is zero, which alone would
    "prove" impossible; it is left out as free, and the verdicts are the peg's own."""
    peg = peg_in_hole(mu=0.3)
    geometry = PegGeometry(0.95, 1.0, 0.25, 2.0)
    model = with_wheel(peg_in_hole_model(geometry, 0.0, 9.81))
    roles = {"peg_x": "effort", "peg_y": "position", "peg_rotation": "effort", "wheel_spin": "position"}
    analyzer = JamAnalyzer(model, peg_in_hole_contacts(geometry, 0.3, 0.3), roles, plane="xy")
    for phi in (0.2, 0.25):
        point = peg.plan(phi)
        alone = peg.analyze(phi)
        result = analyzer.analyze(np.r_[point.q, 0.3], {**point.v_plan, "wheel_spin": 1.0}, point.tau)
        assert alone.verdict is Verdict.POSSIBLE
        assert result.verdict is Verdict.POSSIBLE and result.verify(), phi
        assert result.left_out == {"wheel_spin": "free"} and result.jammed_joints == ("peg_y",)
        named = analyzer.analyze(np.r_[point.q, 0.3], {**point.v_plan, "wheel_spin": 1.0}, point.tau,
                                 jammed=["peg_y", "wheel_spin"])
        assert named.verdict is Verdict.POSSIBLE and named.left_out == {"wheel_spin": "free"}


@pytest.mark.parametrize("name", BUNDLED)
def test_adding_a_decoupled_moving_joint_never_changes_a_verdict(name):
    scene = getattr(jampin.scenes, name)()
    analyzer = wheeled(scene.analyzer)
    for s in np.linspace(*scene.default_range, 6):
        point = scene.plan(float(s))
        alone = scene.analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)
        jammed = None if point.jammed is None else [*point.jammed, "wheel_spin"]
        plan = {**point.v_plan, "wheel_spin": -2.0}
        result = analyzer.analyze(np.r_[point.q, 0.3], plan, point.tau, jammed)
        assert result.verdict is alone.verdict, (name, s)
        if alone.failure is None:
            assert result.left_out.get("wheel_spin") == "free"
            assert result.jammed_joints == alone.jammed_joints


# -- 3. frictionless sliding contacts cannot stick ----------------------------------------

WALL = 0.1  # the block's back face is WALL [m] behind the plane of the paper's problem


def block_in_palm_3d(mu: float = 0.5, mu_wall: float = 0.0) -> JamAnalyzer:
    """The paper's block in the palm in 3D: the block on a free-flyer, held against a side wall
    (the plane z = −WALL) by a gravity component along −z, at three points of its back face."""
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0.0, -1.0, -1.0]), np.zeros(3))
    finger = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "finger_joint")
    model.appendBodyToJoint(finger, pin.Inertia.Zero(), pin.SE3.Identity())
    model.addBodyFrame("finger", finger, pin.SE3.Identity(), model.addJointFrame(finger))
    block = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "block_joint")
    inertia = pin.Inertia.FromBox(1.0, 2.0, 1.0, 2 * WALL).se3Action(pin.SE3(np.eye(3), np.array([1.0, 0.5, 0.0])))
    model.appendBodyToJoint(block, inertia, pin.SE3.Identity())
    model.addBodyFrame("block", block, pin.SE3.Identity(), model.addJointFrame(block))
    palm = dict(face_body="universe", face_normal=(0.0, 1.0, 0.0), face_point=(0.0, 0.0, 0.0), mode="sliding", mu=mu)
    wall = dict(face_body="universe", face_normal=(0.0, 0.0, 1.0), face_point=(0.0, 0.0, -WALL), mode="sliding", mu=mu_wall)
    contacts = [
        VertexFaceContact("left_palm", "block", (0.0, 0.0, 0.0), **palm),
        VertexFaceContact("right_palm", "block", (2.0, 0.0, 0.0), **palm),
        VertexFaceContact("finger", "block", (0.0, 1.0, 0.0), face_body="finger", face_normal=(0.0, -1.0, 0.0),
                          face_point=(0.0, 0.0, 0.0), mode="sliding", mu=mu),
        *(VertexFaceContact(f"wall_{k}", "block", (x, y, -WALL), **wall)
          for k, (x, y) in enumerate(((0.2, 0.2), (1.8, 0.2), (1.0, 0.8)))),
    ]
    return JamAnalyzer(model, contacts, {"finger_joint": "position"})


def block_q(x: float) -> np.ndarray:
    return np.array([math.atan2(1.0, x), x, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])


def test_block_in_palm_in_3d_with_a_frictionless_wall_gives_the_planar_verdict():
    """Out of the plane the wall is frictionless: it cannot stick, so its conversion columns are
    zero (its y column was free, with an entry of −2.5, and made the 3D verdict `possible`)."""
    analyzer, planar = block_in_palm_3d(), block_in_palm()
    for x in (0.1, 0.3, 0.5, 0.7):
        result = analyzer.analyze(block_q(x), {"finger_joint": FINGER_SPEED})
        flat = planar.analyze(x)
        assert flat.verdict is Verdict.IMPOSSIBLE
        assert result.verdict is Verdict.IMPOSSIBLE and result.verify() and result.verify(exact=True), x
        matrix = result.jamming_matrix
        columns = list(matrix.columns)
        for k in range(3):
            assert matrix.values[0, columns.index(f"wall_{k}:y")] == 0.0
            assert matrix.values[0, columns.index(f"wall_{k}:z")] == 0.0
        z = [matrix.values[0, columns.index(f"{name}:z")] for name in ("left_palm", "right_palm", "finger")]
        np.testing.assert_allclose(z, flat.jamming_matrix.values[0], rtol=1e-9)
        in_plane_y = [matrix.values[0, columns.index(f"{name}:y")] for name in ("left_palm", "right_palm", "finger")]
        np.testing.assert_allclose(in_plane_y, 0.0, atol=1e-12)
    np.testing.assert_allclose(
        analyzer.analyze(block_q(0.3), {"finger_joint": FINGER_SPEED}).jamming_matrix.values[0, 6:9],
        [-2.4222, -2.4222, -1.8561], atol=5e-5,  # the paper's eq. (20), DESIGN reference numbers
    )


def test_a_wall_with_friction_keeps_its_y_column():
    """For μ > 0 the free y column is the exact first-order cone tangent: it stays."""
    result = block_in_palm_3d(mu_wall=0.2).analyze(block_q(0.3), {"finger_joint": FINGER_SPEED})
    columns = list(result.jamming_matrix.columns)
    assert np.abs(result.jamming_matrix.values[0, columns.index("wall_0:y")]) > 1e-3


def frictionless(scene: RandomScene) -> RandomScene:
    """``scene`` (a random scene) with μ = 0 at every contact."""
    return dataclasses.replace(scene, contacts=tuple(dataclasses.replace(c, mu=0.0) for c in scene.contacts))


def test_random_3d_scenes_without_friction_are_impossible_wherever_stable():
    """μ = 0 everywhere: M = 0, so every first-order-stable scene is `impossible`, verified."""
    rng = np.random.default_rng(813)
    stable = 0
    for seed in range(400):
        n_work = int(rng.integers(1, 2))
        n_arm = int(rng.integers(1, 4))
        n_effort = int(rng.integers(0, n_arm))
        free = 6 * n_work + n_effort
        scene = random_scene(seed, False, n_work, n_arm, n_effort, 0)
        if scene is None:
            continue
        scene = frictionless(scene)
        try:
            result, _ = analyze_stable(scene, scene.analyzer())
        except jampin.JampinError:
            continue
        if result.failure is not None:
            continue
        stable += 1
        assert not result.jamming_matrix.values.any(), scene.describe()
        assert result.verdict is Verdict.IMPOSSIBLE and result.verify(), scene.describe()
        assert free == len(scene.analyzer().partition.group_one)
    assert stable >= 30


def test_bundled_scenes_without_friction_at_sliding_contacts_are_impossible_wherever_stable():
    """μ = 0 at every sliding contact (rolling ones keep theirs): `impossible`, verified, at every
    first-order-stable point of every bundled point-contact scene."""
    decided = {}
    for name in ("block_in_palm", "peg_in_hole", "stacked_boxes", "panda_push", "allegro_ball"):
        scene = getattr(jampin.scenes, name)()
        sliding = np.array([m is jampin.Mode.SLIDING for m in scene.analyzer.modes])
        analyzer = with_friction(scene.analyzer, np.where(sliding, 0.0, scene.analyzer.mu))
        decided[name] = 0
        for s in np.linspace(*scene.default_range, 8):
            point = scene.plan(float(s))
            result = analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)
            if result.failure is None:
                decided[name] += 1
                assert not result.jamming_matrix.values.any(), (name, s)
                assert result.verdict is Verdict.IMPOSSIBLE and result.verify(), (name, s)
    assert sum(decided.values()) >= 8, decided


def test_model_checks_on_random_scenes():
    """The hunt's model-layer checks (tests/model_checks.py) on a short run of random scenes."""
    from collections import Counter

    tally: Counter = Counter()
    rng = np.random.default_rng(19)
    for _ in range(250):
        check_model(random_case(rng), tally)
    assert tally["model:decided"] >= 30 and tally["model:wheel"] == tally["model:decided"], tally
    assert tally["model:perturbed"] >= 5 and tally["model:frictionless-impossible"] >= 5, tally


# -- the policies -------------------------------------------------------------------------


def stable_random_scenes(seed: int, count: int):
    """``(scene, analyzer, result, tau)`` of the first-order-stable ones among ``count`` random scenes."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        scene = random_case(rng)
        analyzer = scene.analyzer()
        try:
            result, tau = analyze_stable(scene, analyzer)
        except jampin.JampinError:
            continue
        if result.failure is None:
            yield scene, analyzer, result, tau


def test_policy_each_is_impossible_only_if_every_single_joint_is():
    """On random scenes with several jammed joints, ``each`` agrees with deciding one named joint
    at a time, and is never `impossible` where the default is not (monotonicity)."""
    checked = 0
    for scene, analyzer, default, tau in stable_random_scenes(99, 700):
        if len(default.jammed_joints) < 2:
            continue
        each = analyzer.analyze(scene.q, scene.v_plan, tau, jammed="each")
        singles = [analyzer.analyze(scene.q, scene.v_plan, tau, jammed=[j]).verdict for j in default.jammed_joints]
        if each.verdict is Verdict.IMPOSSIBLE:
            assert all(v is Verdict.IMPOSSIBLE for v in singles), scene.describe()
            assert default.verdict is Verdict.IMPOSSIBLE and each.verify()
        if each.verdict is Verdict.POSSIBLE:
            assert Verdict.POSSIBLE in singles and each.verify()
            assert len(each.jammed_joints) == 1 and set(each.left_out.values()) <= {"alone", "still", "free"}
        if all(v is Verdict.IMPOSSIBLE for v in singles):
            assert each.verdict is Verdict.IMPOSSIBLE
        checked += 1
    assert checked >= 20, checked


def test_policy_names():
    scene = block_in_palm()
    point = scene.plan(0.3)
    for policy in ("moving", jampin.JamPolicy.MOVING, "each", None):
        assert scene.analyzer.analyze(point.q, point.v_plan, jammed=policy).verdict is Verdict.IMPOSSIBLE
    with pytest.raises(InputError, match=r"a policy \('moving', 'each'\), got the string 'robust'"):
        scene.analyzer.analyze(point.q, point.v_plan, jammed="robust")


# -- where the settings are given: scene files and check_trajectory ------------------------


def test_scene_files_take_the_policy_and_the_moving_tolerance(tmp_path):
    from jampin.files.scene_file import SceneFileError, bundled_files, load

    text = bundled_files()["peg_in_hole"].read_text()
    text = text.replace('[analysis]\nplane = "xy"', '[analysis]\nplane = "xy"\ntolerances = { moving = 1e-3 }')
    text = text.replace("v = { peg_y = -1.0 }", 'v = { peg_y = -1.0 }\njammed = "each"')
    path = tmp_path / "peg.toml"
    path.write_text(text)
    file = load(path)
    built = file.build(file.values())
    assert built.analyzer.tolerances.moving == 1e-3
    point = file.plan(built, file.values())
    assert point.jammed == "each"
    result = built.analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)
    assert result.verdict is peg_in_hole().analyze(0.1).verdict
    path.write_text(text.replace('jammed = "each"', 'jammed = "robust"'))
    with pytest.raises(SceneFileError, match=r"jammed.*array of joint names or a policy \('moving' or 'each'\)"):
        file = load(path)
        file.plan(file.build(file.values()), file.values())
    path.write_text(text.replace("moving = 1e-3", "moving = 1e-9"))
    with pytest.raises(SceneFileError, match=r"moving.*safe range"):
        file = load(path)
        file.build(file.values())


def test_check_trajectory_takes_the_moving_tolerance():
    """The finger pivot of the block in the palm on a slider that creeps at 3 µm/s while the
    finger turns at ~0.5 rad/s: the slider stands still at the default tolerance (its speed at
    the contacts is ~6e-6 of the finger's) and is jammed once ``moving`` is set below that."""
    model = slider_finger_model(1.0, 2.0)
    analyzer = JamAnalyzer(model, block_in_palm_contacts(0.5, 1.0, 2.0),
                           {"slider": "position", "finger_joint": "position"}, plane="xy")
    times = np.linspace(0.0, 0.2, 9)
    x, pivot = 0.3 + 0.5 * times, -0.1 + 3e-6 * times
    q = np.stack([pivot, np.arctan2(1.0, x - pivot), x, 0 * x, 1 + 0 * x, 0 * x], axis=1)
    default = jampin.check_trajectory(analyzer, q, times=times)
    assert all(j == ("finger_joint",) and left == {"slider": "still"} for j, left in default.jammed_joints())
    strict = jampin.check_trajectory(analyzer, q, times=times, moving=1e-6)
    assert all(j == ("slider", "finger_joint") and not left for j, left in strict.jammed_joints())
    with pytest.raises(InputError, match=r"Tolerances.moving: 0.5 is outside its safe range"):
        jampin.check_trajectory(analyzer, q, times=times, moving=0.5)
    # named as the only jammed joint, the creeping slider is an input error: its sign is noise
    for pipeline in (analyzer._pipeline, None):  # compiled, then the numpy reference
        analyzer._pipeline = pipeline
        with pytest.raises(InputError, match=r"jammed: the jammed joints \['slider'\] stand still"):
            analyzer.analyze(q[0], {"slider": 3e-6, "finger_joint": -0.46}, jammed=["slider"])


def test_a_frictionless_face_has_no_conversion_columns():
    """The 3D block in the palm with face contacts (palm face, finger edge) at μ = 0: every face
    vertex's y and z columns are zero, so M = 0 (computed also where condition 3 fails, since M
    does not depend on the efforts) and the verdict is `impossible` wherever stable."""
    scene = jampin.scenes.block_in_palm_face(mu=0.0)
    computed = 0
    for x in np.linspace(*scene.default_range, 6):
        result = scene.analyze(float(x))
        if result.jamming_matrix is None:
            continue
        computed += 1
        assert not result.jamming_matrix.values.any() and len(result.jamming_matrix.columns) > 0, x
        if result.failure is None:
            assert result.verdict is Verdict.IMPOSSIBLE and result.verify(), x
    assert computed > 0
    assert jampin.scenes.block_in_palm_face(mu=0.5).analyze(0.3).jamming_matrix.values.any()
