"""The touch tolerance is a parameter, and a refusal names the parameter that sets it.

A planner's differential IK (pink with its default QP tolerances) leaves the hand about
6e-7 m off the planned line. The Panda scenes hold their own configurations (IK to 1e-13) to
1e-7 m, so such a configuration is refused; the error names the knob to turn, and with
1e-6 m (coal's GJK tolerance, the library default) it is analysed.
"""

from __future__ import annotations

import re

import numpy as np
import pinocchio as pin
import pytest

from jampin import Verdict
from jampin.cli.exit_codes import EXIT_USAGE
from jampin.cli.main import main
from jampin.exceptions import NotTouchingError, SceneFileError
from jampin.files.scene_file import bundled_files, load
from jampin.geometry.geometry_contacts import ContactPair, GeometryContacts
from jampin.scenes import panda_push
from jampin.scenes.panda_push import HAND, Grasp, hand_ik, place_box, panda_push_world

OFF_LINE = 6e-7  # [m] the hand above its planned line: the table corner lifts by as much


@pytest.fixture(scope="module")
def scene():
    return panda_push()


@pytest.fixture(scope="module")
def off_line(scene):
    """The plan point at s = 0 with the hand (and the grasped box) 6e-7 m above the line."""
    model, point = scene.analyzer.model, scene.plan(0.0)
    data = model.createData()
    pin.framesForwardKinematics(model, data, point.q)
    hand = data.oMf[model.getFrameId(HAND)]
    q = hand_ik(model, point.q, pin.SE3(hand.rotation, hand.translation + np.array([0.0, 0.0, OFF_LINE])))
    grasp = Grasp()
    place_box(model, q, pin.SE3(pin.rpy.rpyToMatrix(*grasp.rpy), np.array(grasp.offset)))
    return q, point


def test_the_builder_refuses_the_tracking_error_and_names_its_keyword(scene, off_line):
    q, point = off_line
    with pytest.raises(NotTouchingError) as caught:
        scene.analyzer.analyze(q, point.v_plan, point.tau, point.jammed)
    error = caught.value
    assert error.contact == "table" and error.tolerance == 1e-7
    assert error.distance == pytest.approx(OFF_LINE, rel=1e-3)
    assert re.search(
        r"'table'.* are apart: signed distance 6(\.\d+)?e-07 m exceeds the touching tolerance 1e-07 m at this "
        r"configuration \(set by panda_push\(touch_tolerance=\.\.\.\); for this pair alone: touch_tolerance "
        r"of contact pair 'table'\)", str(error),
    ), str(error)


def test_the_builder_takes_coal_s_tolerance(off_line):
    q, point = off_line
    result = panda_push(touch_tolerance=1e-6).analyzer.analyze(q, point.v_plan, point.tau, point.jammed)
    assert result.verdict is Verdict.IMPOSSIBLE and result.verify()


def test_geometry_contacts_and_a_pair_s_own_tolerance(scene, off_line):
    """Without an origin the message names GeometryContacts; a pair's own tolerance wins for that pair."""
    q, point = off_line
    world = panda_push_world()

    def analyze(table_tolerance: float | None):
        pairs = [
            ContactPair("left_tip", "panda_leftfinger_3", "box", 1.0, "rolling"),
            ContactPair("right_tip", "panda_rightfinger_3", "box", 1.0, "rolling"),
            ContactPair("table", "table", "box", 0.3, "sliding", touch_tolerance=table_tolerance),
        ]
        contacts = GeometryContacts(world.geometry, pairs, touch_tolerance=1e-7)
        analyzer = type(scene.analyzer)(world.model, [contacts], roles=scene.analyzer.roles)
        return analyzer.analyze(q, point.v_plan, point.tau, point.jammed)

    with pytest.raises(NotTouchingError, match=r"\(set by GeometryContacts\(touch_tolerance=\.\.\.\); for this pair "
                                               r"alone: touch_tolerance of contact pair 'table'\)"):
        analyze(None)
    with pytest.raises(NotTouchingError, match=r"tolerance 5e-07 m at this configuration \(set by touch_tolerance of "
                                               r"contact pair 'table'\)$"):
        analyze(5e-7)
    assert analyze(1e-6).verdict is Verdict.IMPOSSIBLE
    with pytest.raises(Exception, match=r"contact 'table': touch_tolerance must be a finite length > 0 \[m\], got -1"):
        analyze(-1.0)


def scene_file(tmp_path, q: np.ndarray, analysis: str, table: str = "") -> str:
    """The bundled panda_push.toml with [plan] q replaced, ``[analysis] touch_tolerance`` set to
    ``analysis`` (a TOML value, or "" to drop the key) and ``table`` added to the table pair."""
    text = bundled_files()["panda_push"].read_text()
    text, plans = re.subn(r"(?m)^q = \[.*\]$", "q = [" + ", ".join(repr(float(v)) for v in q) + "]", text)
    assert plans == 1
    replacement = f"touch_tolerance = {analysis}" if analysis else ""
    text = text.replace("[analysis]\ntouch_tolerance = 1e-7", f"[analysis]\n{replacement}")
    text = text.replace('mu = "mu_table"\nmode = "sliding"', f'mu = "mu_table"\nmode = "sliding"\n{table}')
    path = tmp_path / "my_push.toml"
    path.write_text(text)
    return str(path)


def test_a_scene_file_names_its_analysis_key(tmp_path, off_line, capsys):
    q, _ = off_line
    path = scene_file(tmp_path, q, "1e-7")
    with pytest.raises(SceneFileError, match=r"tolerance 1e-07 m at this configuration \(set by \[analysis\] "
                                               r"touch_tolerance of my_push\.toml; for this pair alone: touch_tolerance "
                                               r"of contact pair 'table'\)"):
        load(path).analyze()
    assert main(["analyze", path]) == EXIT_USAGE
    assert "[analysis] touch_tolerance of my_push.toml" in capsys.readouterr().err
    assert load(scene_file(tmp_path, q, "1e-6")).analyze().verdict is Verdict.IMPOSSIBLE


def test_a_scene_file_without_the_key_says_the_default(tmp_path, off_line):
    """Absent, [analysis] touch_tolerance is 1e-6 m, which takes the tracking error; 2e-6 m off is refused."""
    q, _ = off_line
    assert load(scene_file(tmp_path, q, "")).analyze().verdict is Verdict.IMPOSSIBLE
    model = load(scene_file(tmp_path, q, "")).build().analyzer.model
    box = model.joints[model.getJointId("box_joint")].idx_q
    lifted = q.copy()
    lifted[box + 2] += 2e-6
    with pytest.raises(SceneFileError, match=r"exceeds the touching tolerance 1e-06 m at this configuration \(set by "
                                               r"\[analysis\] touch_tolerance of my_push\.toml \(absent: the default "
                                               r"1e-06 m\); for this pair alone"):
        load(scene_file(tmp_path, lifted, "")).analyze()


def test_a_scene_file_pair_s_own_tolerance(tmp_path, off_line):
    q, _ = off_line
    assert load(scene_file(tmp_path, q, "1e-7", "touch_tolerance = 1e-6")).analyze().verdict is Verdict.IMPOSSIBLE
    with pytest.raises(SceneFileError, match=r"\(set by touch_tolerance of contact pair 'table'\)$"):
        load(scene_file(tmp_path, q, "1e-6", "touch_tolerance = 5e-7")).analyze()
    for bad in ("0", "-1e-6"):
        with pytest.raises(SceneFileError, match=r"contact_pairs\[2\]\.touch_tolerance.*must be a length > 0 \[m\]"):
            load(scene_file(tmp_path, q, "1e-7", f"touch_tolerance = {bad}")).build()
    with pytest.raises(SceneFileError, match=r"analysis\.touch_tolerance.*must be a length > 0 \[m\]"):
        load(scene_file(tmp_path, q, "0")).build()
