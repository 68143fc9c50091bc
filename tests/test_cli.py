"""The ``jampin`` command, run as a user runs it: ``python -m jampin ...`` in a subprocess.

Each subprocess costs about a second (Python, Pinocchio and coal start-up), so
the tests share runs where they can.
"""

from __future__ import annotations

import csv
import json
import os
import pty
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

from jampin.files.scene_file import bundled_files
from jampin.scenes import block_in_palm

BLOCK = bundled_files()["block_in_palm"]


def jampin(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """Run ``python -m jampin ARGS``; stdout and stderr captured as text (not a terminal).

    The default working directory is the system's temporary folder, not the
    repository, so ``-m jampin`` runs the installed package, as for a user.
    """
    return subprocess.run(
        [sys.executable, "-m", "jampin", *args],
        capture_output=True,
        text=True,
        cwd=cwd or tempfile.gettempdir(),
        check=False,
        timeout=300,
    )


def assert_fits_80_columns(text: str) -> None:
    long = [line for line in text.splitlines() if len(line) > 80]
    assert not long, long


# -- the main job ------------------------------------------------------------------


def test_no_arguments_runs_the_demo_on_every_bundled_scene(tmp_path):
    run = jampin(cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    # it says where its files are, and they are there: Figure 4, scene drawings, sweep CSVs
    assert f"written to\n  {(tmp_path / 'jampin-output').resolve()}:" in run.stdout
    for name in ("block_in_palm.png", "peg_in_hole_scene.png", "panda_peg_in_hole.png", "block_in_palm_sweep.csv"):
        assert f"  {name}\n" in run.stdout and (tmp_path / "jampin-output" / name).stat().st_size > 1000
    for name in bundled_files():
        assert f"scene       {name}\n" in run.stdout
    # the paper's jam at x = 3/4 is found on both block-in-palm files, and at 0.075 on the UR5
    assert (
        run.stdout.count("  x = 0.75: impossible -> not-stable (condition 3) (singular statics)")
        == 2
    )
    assert "  x = 0.0750000003: impossible -> not-stable (condition 3)" in run.stdout
    # the peg: impossible deep in the hole, possible at the start of insertion
    assert "  phi = 0.13621229" in run.stdout and "undetermined -> possible" in run.stdout
    assert_fits_80_columns(run.stdout.replace(str(tmp_path), "TMP"))  # all but the folder's path
    assert run.stderr == ""  # no progress bar when stderr is not a terminal


def test_console_script_is_installed():
    script = Path(sys.executable).parent / "jampin"
    assert script.is_file(), f"no console script at {script}"
    run = subprocess.run(
        [str(script), "--version"], capture_output=True, text=True, timeout=300, check=False
    )
    assert run.returncode == 0 and run.stdout.strip() == "jampin 0.1.0"


# -- analyze -----------------------------------------------------------------------


def test_analyze_prints_verdict_proof_and_numbers():
    run = jampin("analyze", "block_in_palm")
    assert run.returncode == 0, run.stderr
    out = run.stdout
    assert "verdict     impossible  (method rows, proof verified)" in out
    assert "left_palm:n 0.9167" in out and "right_palm:n 0.9722" in out and "finger:n 1.16" in out
    assert "finger_joint -1.211" in out
    assert "-2.42222      -2.42222      -1.85605" in out
    assert_fits_80_columns(out)


def test_analyze_json_has_the_full_result_and_the_exit_code():
    run = jampin("analyze", str(BLOCK), "--set", "x=0.5", "--json")
    assert run.returncode == 0, run.stderr
    data = json.loads(run.stdout)
    expected = block_in_palm().analyze(0.5)
    result = data["result"]
    assert data["exit_code"] == 0 and data["parameters"]["x"] == 0.5
    assert result["verdict"] == "impossible" and result["verified"] is True
    np.testing.assert_allclose(
        result["jamming_matrix"]["values"], expected.jamming_matrix.values, rtol=1e-12
    )
    assert result["jamming_matrix"]["columns"] == ["left_palm:z", "right_palm:z", "finger:z"]
    np.testing.assert_allclose(result["certificate"], expected.certificate)
    np.testing.assert_allclose(result["intensities"], [1.75, 1.25, 2.2361], atol=5e-5)
    assert result["position_labels"] == ["finger_joint"] and result["margin"] == 0.0
    assert result["jammed_joints"] == ["finger_joint"] and result["left_out"] == {}
    assert result["witness"] is None and result["failure"] is None


def test_analyze_not_stable_exits_5_and_says_why():
    run = jampin("analyze", "block_in_palm", "--set", "x=0.8", "--set", "mu=0.5")
    assert run.returncode == 5, run.stderr
    assert "verdict     not-stable" in run.stdout
    assert "first-order stability condition 3 at left_palm, right_palm, finger" in run.stdout
    assert "what next" in run.stdout


def test_analyze_exit_code_follows_the_verdict_on_a_3d_robot():
    """The Panda dragging a box (contacts from coal): exit code = the builder's verdict's code."""
    from jampin.scenes import panda_push

    expected = panda_push().analyze(0.0).verdict.value
    run = jampin("analyze", "panda_push")
    assert (
        run.returncode
        == {"impossible": 0, "possible": 3, "undetermined": 4, "not-stable": 5}[expected]
    )
    assert f"verdict     {expected}" in run.stdout
    assert_fits_80_columns(run.stdout)


# -- sweep -------------------------------------------------------------------------


def test_sweep_table_csv_and_exit_code(tmp_path):
    run = jampin("sweep", "block_in_palm", "--param", "x=0.05:1.5:30", "--out", str(tmp_path))
    assert "  x = 0.75: impossible -> not-stable (condition 3) (singular statics)" in run.stdout
    assert run.returncode == 5, run.stderr  # not first-order stable beyond x = 3/4
    out = run.stdout
    assert "impossible   0.05 <= x <= 0.7  (14 samples)" in out
    assert "not-stable   0.75 <= x <= 1.5  (16 samples)" in out
    assert "changes from impossible to not-stable between x = 0.7 and 0.75" in out
    assert_fits_80_columns(out)
    rows = list(csv.DictReader((tmp_path / "block_in_palm_sweep.csv").open()))
    assert (
        len(rows) == 30
        and rows[0]["verdict"] == "impossible"
        and rows[-1]["verdict"] == "not-stable"
    )
    assert float(rows[5]["XEJM:finger_joint:left_palm:z"]) == pytest.approx(-2.4222, abs=5e-5)
    assert f"wrote {tmp_path / 'block_in_palm_sweep.csv'}" in run.stderr
    assert (tmp_path / "block_in_palm_sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    picture = jampin("analyze", "block_in_palm", "--out", str(tmp_path))
    assert (
        picture.returncode == 0 and (tmp_path / "block_in_palm.png").read_bytes()[:4] == b"\x89PNG"
    )


def test_peg_in_hole_possible_exits_3_with_a_witness_and_boundaries(tmp_path):
    from jampin.scenes import peg_in_hole

    run = jampin("analyze", "peg_in_hole", "--set", "phi=0.3", "--json")
    assert run.returncode == 3, run.stderr
    result = json.loads(run.stdout)["result"]
    expected = peg_in_hole().analyze(0.3)
    assert result["verdict"] == "possible" and result["verified"] is True
    np.testing.assert_allclose(result["witness"], expected.witness, atol=1e-12)
    assert result["margin"] == pytest.approx(expected.margin, rel=1e-9) and result["margin"] > 0
    swept = jampin("sweep", "peg_in_hole", "--json", "--out", str(tmp_path))
    data = json.loads(swept.stdout)
    assert swept.returncode == data["exit_code"] == 3
    assert data["verdicts"][0] == "impossible" and data["verdicts"][-1] == "possible"
    assert [b["to"] for b in data["boundaries"]][-1] == "possible"
    assert all(b["hi"] - b["lo"] <= 1e-9 for b in data["boundaries"])
    for name in ("peg_in_hole_sweep.csv", "peg_in_hole_sweep.png"):
        assert (tmp_path / name).stat().st_size > 1000


def test_analyze_friction_gives_the_critical_friction_scale():
    from jampin.plan.friction import critical_friction
    from jampin.scenes import block_in_palm

    scene = block_in_palm()
    expected = critical_friction(scene.analyzer, scene.plan(0.3)).above
    run = jampin("analyze", "block_in_palm", "--friction")
    assert run.returncode == 0
    assert "critical friction scale k (every mu times k; nominal mu:" in run.stdout
    assert f"higher friction: {expected.right_state} for k > {expected.s:.9g}" in run.stdout


def test_sweep_over_friction_json():
    run = jampin("sweep", "block_in_palm", "--set", "x=0.3", "--param", "mu=0.1,0.5,1.0", "--json")
    data = json.loads(run.stdout)
    assert data["parameter"] == "mu" and data["values"] == [0.1, 0.5, 1.0]
    assert data["verdicts"] == [
        block_in_palm(mu=mu).analyze(0.3).verdict.value for mu in (0.1, 0.5, 1.0)
    ]
    assert run.returncode == data["exit_code"] == 5  # mu = 1 is not first-order stable
    assert len(data["results"]) == 3 and data["results"][0]["jamming_matrix"]["rows"] == [
        "finger_joint"
    ]


def test_sweep_progress_bar_only_on_a_terminal():
    controller, terminal = pty.openpty()
    run = subprocess.run(
        [sys.executable, "-m", "jampin", "sweep", "block_in_palm", "--param", "x=0.1:0.7:40"],
        cwd=tempfile.gettempdir(),
        stdout=subprocess.PIPE,
        stderr=terminal,
        text=True,
        timeout=300,
        check=False,
    )
    os.close(terminal)
    shown = os.read(controller, 65536).decode()
    os.close(controller)
    assert run.returncode == 0
    final = shown.replace("\r", "\n").strip().splitlines()[-1]
    assert final.startswith("sweep: 100%") and "40/40" in final  # tqdm: done, count
    assert "config/s]" in final  # and the rate
    assert "sweep:" not in run.stdout


# -- scenes ------------------------------------------------------------------------


def test_scenes_lists_and_prints_bundled_files(tmp_path):
    run = jampin("scenes")
    assert run.returncode == 0
    for name in bundled_files():
        assert f"  {name} " in run.stdout
    printed = jampin("scenes", "block_in_palm")
    assert printed.stdout == BLOCK.read_text()
    missing = jampin("scenes", "nope")
    assert (
        missing.returncode == 2
        and "no bundled scene 'nope'; bundled: block_in_palm" in missing.stderr
    )


def test_describe_shows_names_roles_and_places():
    run = jampin("describe", "ur5_forearm_push")
    assert run.returncode == 0, run.stderr
    out = run.stdout
    assert "  elbow_joint                 RY            position" in out
    assert "origin [0.425, 0.01615, 0.089159]" in out  # where the newcomer's support plane goes
    assert "  forearm_link_0              BVHModelOBBRSS  elbow_joint" in out
    assert "  forearm                     sliding  mu 0.5" in out
    assert_fits_80_columns(out)


# -- broken input: exit code 2 and a message naming file, key, value, choices ---------


@pytest.mark.parametrize(
    "replace, message",
    [
        (
            ('mode = "sliding"', 'mode = "slide"'),
            r"contacts[0].mode: is not a valid choice (got 'slide'); valid: rolling, sliding",
        ),
        (
            ('finger_joint = "position"', 'finger = "position"'),
            "roles.finger: no joint with velocity coordinates of this name (got 'finger'); valid: block_planar, finger_joint",
        ),
        (
            ("[plan]", "[plans]"),
            "plans: unknown key (did you mean 'plan'?); missing required 'plan'; "
            "valid: scene, parameters, robot",
        ),
    ],
)
def test_broken_scene_files_exit_2(tmp_path, replace, message):
    path = tmp_path / "broken.toml"
    path.write_text(BLOCK.read_text().replace(*replace, 1))
    run = jampin("analyze", str(path))
    assert run.returncode == 2
    assert run.stdout == ""
    assert run.stderr.strip() == f"jampin: error: {path}: {message}" or message in run.stderr, (
        run.stderr
    )
    assert f"{path}: " in run.stderr


def test_usage_errors_exit_2(tmp_path):
    run = jampin("sweep", "block_in_palm", "--param", "x=1:0.5")
    assert run.returncode == 2 and "expected x=LO:HI (50 samples)" in run.stderr
    run = jampin("analyze", "block_in_palm", "--set", "mu")
    assert run.returncode == 2 and "expected NAME=NUMBER" in run.stderr
    run = jampin("analyze", str(tmp_path / "absent.toml"))
    assert (
        run.returncode == 2
        and "no such scene file or bundled scene; valid: block_in_palm" in run.stderr
    )


# -- a newcomer's path: copy a bundled file, point it at another robot, get a verdict --


OLD_ROBOT = """bundled_urdf = "block_in_palm.urdf"   # or: urdf = "path/relative/to/this/file.urdf"
gravity = [0.0, -1.0, 0.0]            # [m/s^2], world frame; mass 1 kg in the URDF, so m g = 1 N
"""
NEW_ROBOT = """example_robot_data = "panda"

[robot.locked_joints]   # the joints that would leave the plane, and the fingers
panda_joint1 = 0.0
panda_joint3 = 0.0
panda_joint5 = 0.0
panda_joint7 = 0.0
panda_finger_joint1 = 0.0
panda_finger_joint2 = 0.0

[[workpieces]]
name = "block"
joint = "planar"
shape = "box"
size = ["beta", "alpha", 0.04]
mass = 0.5
placement = { xyz = [0.0, 0.0, "top"], rpy = ["pi / 2", 0, 0] }
"""
NEWCOMER_EDITS = [
    # the robot: the Panda of example-robot-data and a box workpiece instead of the bundled URDF
    (OLD_ROBOT, NEW_ROBOT),
    # the palm is the horizontal plane through the axis of panda_joint2 (z = 0.333 m)
    ("x = 0.3                 #", "top = 0.333\nx = 0.015               #"),
    ("alpha = 1.0 ", "alpha = 0.05 "),
    ("beta = 2.0 ", "beta = 0.1 "),
    # the block's frame is at its centre
    ("vertex = [0.0, 0.0, 0.0]", 'vertex = ["-beta / 2", "-alpha / 2", 0.0]'),
    ('vertex = ["beta", 0.0, 0.0]', 'vertex = ["beta / 2", "-alpha / 2", 0.0]'),
    ('vertex = [0.0, "alpha", 0.0]', 'vertex = ["-beta / 2", "alpha / 2", 0.0]'),
]


def test_newcomer_points_a_bundled_file_at_the_panda(tmp_path):
    """Copy ``jampin scenes block_in_palm``, swap in the Panda and a box workpiece, get a verdict.

    The Panda's joint 2 (an axis along world y at height 0.333 m) is the finger's
    axis: its link is the finger, the horizontal plane through the axis is the palm.
    Only names and numbers of the copied file change, as a newcomer would do.
    """
    text = jampin("scenes", "block_in_palm").stdout
    for old, new in NEWCOMER_EDITS:
        assert old in text, old
        text = text.replace(old, new)
    text = (
        text.replace(
            "face_normal = [0.0, 1.0, 0.0]\nface_point = [0.0, 0.0, 0.0]",
            'face_normal = [0.0, 0.0, 1.0]\nface_point = [0.0, 0.0, "top"]',
        )
        .replace(
            'face_body = "finger"\nface_normal = [0.0, -1.0, 0.0]',
            'face_body = "panda_joint2"\nface_normal = [1.0, 0.0, 0.0]',
        )
        .replace(
            'finger_joint = "position"',
            'panda_joint2 = "position"\npanda_joint4 = "position"\npanda_joint6 = "position"',
        )
        .replace('plane = "xy"', 'plane = "zx"')
        .replace(
            'q = ["x", 0.0, 1.0, 0.0, "atan2(alpha, x)"]',
            'q = { block_joint = ["x + beta / 2", "alpha / 2", 0], panda_joint2 = "pi / 2 - atan2(alpha, x)" }',
        )
        .replace(
            "v = { finger_joint = -1.0 }",
            "v = { panda_joint2 = 1.0, panda_joint4 = 0.0, panda_joint6 = 0.0 }",
        )
        .replace("range = [0.05, 1.5]", "range = [0.005, 0.15]")
    )
    path = tmp_path / "my_panda.toml"
    path.write_text(text)
    run = jampin("analyze", str(path))
    assert run.returncode == 0, run.stderr + run.stdout
    assert "verdict     impossible  (method rows, proof verified)" in run.stdout
    swept = jampin("sweep", str(path), "--json")
    data = json.loads(swept.stdout)
    assert swept.returncode == 5, swept.stderr
    # the same physics as the paper's block at 1/20 scale: impossible until x = alpha * 3/4
    expected = [
        block_in_palm(alpha=1.0, beta=2.0).analyze(20 * x).verdict.value for x in data["values"]
    ]
    assert data["verdicts"] == expected
