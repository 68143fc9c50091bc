"""The browser view: its precomputed frames, and the page in a real headless Chromium.

The browser tests need Debian's ``chromium`` (``/usr/bin/chromium``, installed
by ``.ci/run``) driven by playwright's Python client; without it they fail and
say so, they never skip.
"""

from __future__ import annotations

import io
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from chromium_page import VIEWPORT, launch_chromium, wait_for
from PIL import Image

import jampin
from jampin.browser.frames import scene_frames
from jampin.browser.panel import VERDICT_RGB
from jampin.browser.serve import view
from jampin.files.scene_file import SceneFileError, load, resolve
from jampin.verdict import Verdict

PANEL_LEFT = 590  # the control panel covers x > PANEL_LEFT at this width


# -- frames (no browser) -----------------------------------------------------------------------


def test_frames_are_the_per_point_analysis():
    """The batched frames give the verdicts, contacts and failures of analysing each point alone."""
    file = load(resolve("ur5_forearm_push"))
    frames, built = scene_frames(file)
    assert len(frames) == 30 and frames.parameter == "x" and frames.even
    assert {Verdict.IMPOSSIBLE, Verdict.NOT_STABLE} <= set(frames.verdicts)
    data = built.analyzer.model.createData()
    import pinocchio as pin

    for i, x in enumerate(frames.values):
        alone = file.analyze({"x": float(x)})
        assert frames.verdicts[i] is alone.verdict
        assert frames.result(i).verdict is alone.verdict
        if alone.failure is not None:
            named = {n for n, bad in zip(frames.contact_names, frames.at_fault[i]) if bad}
            assert named == set(alone.failure.where) & set(frames.contact_names)
            assert named, "a condition-3 failure names the contacts that pull"
        pin.forwardKinematics(built.analyzer.model, data, frames.q[i])
        located = [bound.locate(data) for bound in built.analyzer.bound_contacts]
        np.testing.assert_allclose(frames.points[i], np.vstack([p for p, _ in located]), atol=1e-12)
        np.testing.assert_allclose(frames.normals[i], np.vstack([n for _, n in located]), atol=1e-12)
        if alone.sliding_directions is not None:
            np.testing.assert_allclose(frames.slides[i], alone.sliding_directions, atol=1e-9)
    assert frames.position(frames.values[7] + 1e-4) == 7
    assert frames.changes() == [int(np.argmax([v is Verdict.NOT_STABLE for v in frames.verdicts]))]


def test_frames_along_friction_rebuild_the_scene():
    """μ changes the analyzer: each position is built again, and agrees with analysing it alone."""
    file = load(resolve("block_in_palm"))
    mu = np.linspace(0.1, 1.0, 7)
    frames, _ = scene_frames(file, "mu", mu, {"x": 0.5})
    expected = [file.analyze({"x": 0.5, "mu": float(m)}).verdict for m in mu]
    assert list(frames.verdicts) == expected and len(set(expected)) > 1
    np.testing.assert_allclose(frames.mu, 0.1)


def test_frames_of_a_configuration_list_and_of_uneven_values():
    frames, _ = scene_frames(load(resolve("panda_push")))
    assert frames.parameter == "configuration" and len(frames) == 5 and frames.even
    assert frames.position(3.2) == 3 and frames.slider_value(3) == 3.0
    uneven, _ = scene_frames(load(resolve("block_in_palm")), "x", [0.1, 0.2, 0.8])
    assert not uneven.even and uneven.position(1.2) == 1 and uneven.slider_value(2) == 2
    assert uneven.verdicts == (Verdict.IMPOSSIBLE, Verdict.IMPOSSIBLE, Verdict.NOT_STABLE)


def test_bad_parameter_names_the_file_and_choices():
    with pytest.raises(SceneFileError, match="no such parameter to view.*'nope'.*valid: .*mu"):
        scene_frames(load(resolve("block_in_palm")), "nope", [1.0, 2.0])


# -- the page in Chromium ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def chromium():
    """Debian's Chromium through playwright; fails (never skips) when it cannot be had."""
    yield from launch_chromium()


def screenshot(page) -> np.ndarray:
    """The page as RGB, shape (H, W, 3), uint8."""
    return np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB"))


def scene_region(image: np.ndarray) -> np.ndarray:
    """The canvas without the control panel, the notices and the axes gizmo (bottom left), as int."""
    return image[160:-80, :PANEL_LEFT].astype(int)


def hue_pixels(region: np.ndarray, rgb: tuple[int, int, int]) -> int:
    """How many pixels have the hue of ``rgb`` (a verdict colour, shaded or seen through a cone)."""
    r, g, b = (region[..., c] for c in range(3))
    if rgb == VERDICT_RGB[Verdict.IMPOSSIBLE]:
        return int(np.sum((g > r + 25) & (g > b + 20)))
    if rgb == VERDICT_RGB[Verdict.NOT_STABLE]:
        return int(np.sum((r > g + 25) & (b > g + 25)))
    raise ValueError(rgb)


def test_page_shows_the_robot_and_the_slider_recolours_the_contacts(chromium):
    """The page draws the UR5 and the contacts; moving its slider to the end turns them not-stable."""
    viewer = view("ur5_forearm_push", port=0)
    try:
        assert viewer.url.startswith("http://127.0.0.1:")
        page = chromium.new_page(viewport=VIEWPORT)
        page.goto(viewer.url)
        page.wait_for_selector("canvas", timeout=20_000)
        wait_for(lambda: len(viewer.server.get_clients()) > 0, 20, "the page to connect")
        green = VERDICT_RGB[Verdict.IMPOSSIBLE]

        def drawn():
            region = scene_region(screenshot(page))
            return region if hue_pixels(region, green) > 150 else None

        before = wait_for(drawn, 60, "the scene to be drawn (green contacts)")
        background = before[0, 0]
        assert np.all(background > 230), f"background is light, got {background}"
        painted = np.any(np.abs(before - background) > 30, axis=2)
        assert painted.mean() > 0.08, f"only {painted.mean():.1%} of the canvas is drawn"
        grey = np.all(np.abs(before - before.mean(axis=2, keepdims=True)) < 12, axis=2) & (
            before.mean(axis=2) < 200
        )
        assert grey.sum() > 20_000, f"the grey robot covers {grey.sum()} pixels"
        assert np.array_equal(viewer.shown_colours(), [green] * 3)
        violet = VERDICT_RGB[Verdict.NOT_STABLE]
        assert hue_pixels(before, violet) < 50

        page.get_by_role("slider").first.press("End")  # the keyboard moves the slider to its end
        wait_for(lambda: viewer.index == len(viewer.frames) - 1, 20, "the slider to reach x = 0.15")
        assert viewer.frames.verdicts[viewer.index] is Verdict.NOT_STABLE
        assert np.array_equal(viewer.shown_colours(), [violet] * 3)

        def recoloured():
            region = scene_region(screenshot(page))
            return region if hue_pixels(region, violet) > 150 else None

        after = wait_for(recoloured, 30, "the contacts to turn violet (not-stable) on the page")
        assert hue_pixels(after, green) < hue_pixels(before, green) / 3
        assert "not-stable" in page.inner_text("body")
        page.close()
    finally:
        viewer.close()


def test_command_prints_the_url_and_serves_until_interrupted(chromium, tmp_path):
    """``jampin view SCENE`` prints the address, the page connects, Ctrl-C ends it with code 0."""
    process = subprocess.Popen(
        [sys.executable, "-m", "jampin", "view", "block_in_palm", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = process.stdout.readline()
        assert "http://127.0.0.1:" in line, (line, process.stderr.read() if process.poll() else "")
        assert line.startswith("jampin view: block_in_palm at http://127.0.0.1:")
        url = line[line.index("http://") :].split()[0]
        assert re.fullmatch(r"http://127\.0\.0\.1:\d+/[\w-]{24}/", url), url  # the session's token
        page = chromium.new_page(viewport=VIEWPORT)
        page.goto(url)
        wait_for(lambda: "impossible" in page.inner_text("body"), 30, "the panel's verdict")
        assert "block_in_palm" in page.inner_text("body")
        page.close()
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=20) == 0
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()


def test_command_refuses_an_unknown_scene():
    result = subprocess.run(
        [sys.executable, "-m", "jampin", "view", "no_such_scene"],
        capture_output=True, text=True, check=False,
    )
    assert result.returncode == 2
    assert "no_such_scene" in result.stderr and "Traceback" not in result.stderr


def test_view_is_exported():
    assert jampin.view is view


def test_view_doc_example_runs(capsys):
    """The Python example of docs/view.md runs as written and prints what it says."""
    from pathlib import Path

    doc = Path(__file__).resolve().parents[1] / "docs" / "view.md"
    (block,) = re.findall(r"```python\n(.*?)```", doc.read_text(), flags=re.DOTALL)
    exec(compile(block, str(doc), "exec"), {})
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("http://127.0.0.1:")
    assert lines[1] == "30 x not-stable"
    assert lines[2] == "[142  68 173]"


@pytest.mark.parametrize(
    ("option", "match"),
    [({"port": 70000}, "port: must be an integer in 0..65535"),
     ({"fps": 0.0}, "fps: must be a positive number"),
     ({"lighting": "disco"}, "'disco' is not one of")],
)
def test_bad_options_are_refused_before_any_analysis(option, match):
    with pytest.raises(jampin.InputError, match=match):
        view("no_such_scene", **option)  # the options are checked before the scene is read


def test_play_steps_through_the_positions_and_pauses():
    viewer = view("block_in_palm", port=0, fps=50.0)
    try:
        viewer._toggle_play()
        wait_for(lambda: viewer.index >= 3, 10, "play to advance three positions")
        viewer._toggle_play()
        time.sleep(0.2)
        paused = viewer.index
        time.sleep(0.3)
        assert viewer.index == paused and viewer.play.label == "play"
        assert viewer.slider.value == pytest.approx(viewer.frames.values[paused])
        assert np.array_equal(viewer.shown_colours(), viewer.contact_colours(paused))
    finally:
        viewer.close()


def test_view_along_a_trajectory_file(tmp_path):
    """``trajectory=``: one position per sample, the verdicts of ``check_trajectory``."""
    from jampin.browser.trajectory import trajectory_frames
    from jampin.files.trajectory_files import write_trajectory
    from jampin.scenes import block_in_palm

    t = np.linspace(0.0, 1.0, 15)
    x = 0.3 + 0.7 * t  # the finger pushes the block from x = 0.3 to 1.0: impossible, then not
    q = np.column_stack([x, 0 * x, 1 + 0 * x, 0 * x, np.arctan2(1.0, x)])
    path = write_trajectory(tmp_path / "push.csv", block_in_palm().analyzer.model, t, q)
    file = load(resolve("block_in_palm"))
    frames, built = trajectory_frames(file, path)
    report = jampin.check_trajectory(built.analyzer, q, times=t)
    assert frames.parameter == "t [s]" and frames.even
    np.testing.assert_allclose(frames.values, t)
    assert frames.verdicts == report.verdicts
    assert {Verdict.IMPOSSIBLE, Verdict.NOT_STABLE} <= set(frames.verdicts)
    np.testing.assert_allclose(frames.q, q)
    viewer = view(file, trajectory=path, port=0)
    try:
        assert len(viewer.frames) == 15 and viewer.slider.value == 0.0
        viewer.show(14)
        assert np.array_equal(viewer.shown_colours(), viewer.contact_colours(14))
    finally:
        viewer.close()
    with pytest.raises(jampin.InputError, match="a trajectory or a parameter"):
        view(file, trajectory=path, parameter="x")
