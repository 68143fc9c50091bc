"""The planner examples in examples/ run, and their findings hold up against independent checks."""

from __future__ import annotations

import math
import runpy
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import jampin
from jampin import Verdict

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def example(name: str) -> dict:
    return runpy.run_path(str(EXAMPLES / f"{name}.py"), run_name=name)


@pytest.fixture(scope="module")
def push(tmp_path_factory):
    module = example("panda_push_trajectory")
    out = tmp_path_factory.mktemp("push")
    return module, module["main"](out), out


def test_panda_push_is_safe_away_from_the_base(push):
    module, report, out = push
    assert [i.verdict for i in report.intervals] == [Verdict.POSSIBLE, Verdict.IMPOSSIBLE]
    assert report.first_unsafe == 0.0
    assert report.intervals[1].start == pytest.approx(0.81)  # hand x = 0.3124 m (docstring)
    # the default E_J is joints 2, 4, 6 at every sample; the IK's noise-level joints stand still
    assert {jammed for jammed, _ in report.jammed_joints()} == {("panda_joint2", "panda_joint4", "panda_joint6")}
    assert all({"panda_joint1", "panda_joint3", "panda_joint5", "panda_joint7"} <= set(left) for _, left in report.jammed_joints())
    assert all(r.verify() for r in report.results)  # every verdict carries a proof
    assert (out / "panda_push_trajectory.png").stat().st_size > 10_000
    assert (out / "panda_push_trajectory.csv").read_text().startswith("t,phase,verdict")


def test_panda_push_verdicts_do_not_flip_with_a_microradian_turn_of_the_push(push):
    """Turning the push by 1e-6 rad gives joints 1, 3, 5, 7 rates of ~1e-6 of the others': they
    stand still (Tolerances.moving), so every sample keeps its verdict (with the old 1e-12 rule
    their signs entered X and the verdict flipped)."""
    module, report, _ = push
    scene = module["panda_push"](start=module["START"], grip=module["GRIP"])
    model = scene.analyzer.model
    grasp = module["Grasp"]()
    relative = pin.SE3(pin.rpy.rpyToMatrix(*grasp.rpy), np.array(grasp.offset))
    times, q = module["straight_line_ik"](model, scene.plan(0.0).q, relative, heading=1e-6)
    turned = jampin.check_trajectory(scene.analyzer, q, times=times, tau={module["RIGHT_FINGER"]: -module["GRIP"]})
    assert [r.verdict for r in turned.results] == [r.verdict for r in report.results]


def test_panda_push_path_is_the_planned_line(push):
    """The IK samples keep the hand on the line, and their verdicts match the scene's own plan."""
    module, report, _ = push
    scene = module["panda_push"](start=module["START"], grip=module["GRIP"])
    model = scene.analyzer.model
    data = model.createData()
    hand = model.getFrameId(module["HAND"])
    start = None
    for t, q in zip(report.times, report.configurations):
        pin.framesForwardKinematics(model, data, q)
        placement = data.oMf[hand]
        start = placement.copy() if start is None else start
        expected = start.translation + np.array([module["SPEED"] * t, 0.0, 0.0])
        assert np.linalg.norm(placement.translation - expected) < 1e-6
        assert np.linalg.norm(pin.log3(start.rotation.T @ placement.rotation)) < 1e-6
    # the scene's plan (its own IK and Jacobian velocities) at the same hand positions
    for k in (10, 60, 100, 300):
        s = module["SPEED"] * report.times[k]
        assert scene.analyze(s).verdict is report.verdicts[k]


def test_peg_compliance_centre(tmp_path):
    module = example("peg_compliance_centre")
    rows = module["main"](tmp_path)
    assert (tmp_path / "peg_compliance_centre.png").stat().st_size > 10_000
    assert len(rows) == len(module["MUS"]) * len(module["CLEARANCES"])
    for row in rows:
        d, D = 1.0 - row["clearance"], 1.0
        geometry = module["PegGeometry"](d, D, 0.0, 2.0)
        # the earliest safe depth is where the wall contact lies mu·D below the mouth (docs/plan.md)
        phi = geometry.tilt_at_depth(row["depth"])
        wall_depth = row["depth"] * math.cos(phi) - d * math.sin(phi)
        assert wall_depth == pytest.approx(row["mu"] * D, abs=1e-5)
        assert row["ratio"] > row["whitney_ratio"]  # the sufficient condition is the more cautious
        # below h_max the insertion is first-order stable and safe from the same depth; above, not
        for height, stable in ((0.5 * row["highest"], True), (row["highest"] + 0.02, False)):
            report, geometry = module["insertion"](row["mu"], row["clearance"], height, 1e-7)
            assert module["stable_throughout"](report) is stable
            if stable:
                assert module["safe_depth"](report, geometry) == pytest.approx(row["depth"], abs=1e-6)
    highest = {(r["mu"], r["clearance"]): r["highest"] for r in rows}
    assert highest[(0.1, 0.05)] > highest[(0.3, 0.05)]  # more friction: the centre must come lower


def test_ompl_push_plans_around_the_jamming_push():
    """examples/ompl_push.py as a user runs it: the straight push is rejected, the motion along
    +y is valid and back along -y not-stable, RRT finds a path that is jam-free throughout."""
    pytest.importorskip("ompl")
    import os
    import subprocess
    import sys

    root = EXAMPLES.parent
    done = subprocess.run([sys.executable, str(EXAMPLES / "ompl_push.py"), "1"], capture_output=True,
                          text=True, timeout=600, cwd=root, env=os.environ | {"PYTHONPATH": str(root)})
    assert done.returncode == 0, done.stderr[-2000:]
    lines = done.stdout.splitlines()
    straight = next(line for line in lines if line.startswith("straight push"))
    assert "s: possible, [" in straight and straight.endswith("s: impossible")
    assert "along +y: ['impossible'], back along -y: ['not-stable']" in lines
    assert any(line.startswith("RRT: Exact solution") for line in lines)
    assert any(line.startswith("the whole path as one trajectory:") and line.endswith("s: impossible")
               and "possible," not in line for line in lines)
    assert any("ms per check with IK" in line for line in lines)
