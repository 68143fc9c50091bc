"""jampin.planners.ompl: the OMPL motion validator on the Panda push, with real OMPL.

The known verdicts come from ``jampin.sweep`` of ``panda_push(start=(0.28, 0))`` (hand pushed
along +x from x = 0.28 m): jamming is possible for s < 0.03 m and impossible from 0.035 m on.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("ompl")  # the optional extra jampin[ompl]; CI installs it with jampin[test]
from ompl import base as ob

import jampin
from jampin import Verdict
from jampin.exceptions import InputError, UnknownNameError
from jampin.planners.ompl import JamMotionValidator
from jampin.scenes.panda_push import RIGHT_FINGER, panda_push

ROOT = Path(__file__).resolve().parents[1]
GRIP = 10.0


@pytest.fixture(scope="module")
def push():
    """The push scene, a 1-D state space over s [m] and a validator using the scene's own IK."""
    scene = panda_push(start=(0.28, 0.0), grip=GRIP)
    space = ob.RealVectorStateSpace(1)
    bounds = ob.RealVectorBounds(1)
    bounds.setLow(-0.01)
    bounds.setHigh(0.1)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    validator = JamMotionValidator(
        si, scene.analyzer, lambda s: scene.plan(s[0]).q, step=0.005, tau={RIGHT_FINGER: -GRIP}
    )
    si.setMotionValidator(validator)

    def state(s: float) -> ob.State:
        out = space.allocState()
        out[0] = s
        return out

    return scene, si, validator, state


def test_sweep_confirms_the_known_verdicts(push):
    scene, *_ = push
    swept = jampin.sweep(scene.analyze, np.array([0.0, 0.01, 0.02, 0.05, 0.065, 0.08]))
    assert [v for v in swept.verdicts] == [Verdict.POSSIBLE] * 3 + [Verdict.IMPOSSIBLE] * 3


def test_accepts_an_impossible_motion_and_rejects_a_possible_one(push):
    _, _, validator, state = push
    assert validator.checkMotion(state(0.05), state(0.08))
    assert set(validator.last_report.verdicts) == {Verdict.IMPOSSIBLE}
    assert len(validator.last_report.verdicts) == 7  # 3 cm at 5 mm steps
    assert not validator.checkMotion(state(0.0), state(0.02))
    assert validator.last_report.verdicts[0] is Verdict.POSSIBLE


def test_the_same_motion_backwards_is_invalid(push):
    """Dragged along -x the table corner turns the box out of the grasp: not first-order stable."""
    _, _, validator, state = push
    assert validator.checkMotion(state(0.05), state(0.08))
    assert not validator.checkMotion(state(0.08), state(0.05))
    assert set(validator.last_report.verdicts) == {Verdict.NOT_STABLE}


def test_accept_widens_what_is_valid(push):
    scene, si, _, state = push
    lenient = JamMotionValidator(si, scene.analyzer, lambda s: scene.plan(s[0]).q,
                                 tau={RIGHT_FINGER: -GRIP}, accept=["impossible", "possible"])
    assert lenient.checkMotion(state(0.0), state(0.02))
    assert lenient.costs.motions == lenient.costs.valid == 1
    assert lenient.costs.samples == 5


def test_a_zero_length_motion_is_valid(push):
    _, _, validator, state = push
    assert validator.checkMotion(state(0.05), state(0.05))
    assert validator.last_report is None


def test_joint_space_states_are_configurations(push):
    scene, *_ = push
    nq = scene.analyzer.model.nq
    space = ob.RealVectorStateSpace(nq)
    bounds = ob.RealVectorBounds(nq)
    bounds.setLow(-4.0)
    bounds.setHigh(4.0)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    validator = JamMotionValidator(si, scene.analyzer)
    q = scene.plan(0.05).q
    state = space.allocState()
    for i, value in enumerate(q):
        state[i] = value
    assert np.array_equal(validator.configuration(state), q)


def test_bad_input_is_named(push):
    scene, si, _, _ = push
    with pytest.raises(InputError, match="step"):
        JamMotionValidator(si, scene.analyzer, lambda s: s, step=0.0)
    with pytest.raises(InputError, match="configuration.*dimension 1.*nq = 16"):
        JamMotionValidator(si, scene.analyzer)
    with pytest.raises(InputError, match="valid verdicts are: impossible, possible"):
        JamMotionValidator(si, scene.analyzer, lambda s: s, accept=["safe"])
    with pytest.raises(InputError, match="analyzer"):
        JamMotionValidator(si, scene, lambda s: s)
    wrong = JamMotionValidator(si, scene.analyzer, lambda s: np.zeros(3))
    state = si.allocState()
    state[0] = 0.05
    with pytest.raises(InputError, match=r"configuration.*shape \(16,\)"):
        wrong.configuration(state)


DIRECTED = textwrap.dedent("""
    from ompl import base as ob, geometric as og, util as ou
    ou.RNG.setSeed(1)
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2); bounds.setLow(0.0); bounds.setHigh(1.0); space.setBounds(bounds)

    class Forward(ob.MotionValidator):  # valid: towards +x, not through the wall x = 0.5, y < 0.8
        def __init__(self, si):
            super().__init__(si); self.valid = set()
        def checkMotion(self, s1, s2):
            u, v = (s1[0], s1[1]), (s2[0], s2[1])
            good = v[0] >= u[0] and not ((u[0] - 0.5) * (v[0] - 0.5) <= 0 and min(u[1], v[1]) < 0.8)
            if good: self.valid.add((u, v))
            return good

    for name in ("RRT", "RRTConnect", "RRTstar", "PRM"):
        si = ob.SpaceInformation(space)
        validator = Forward(si); si.setMotionValidator(validator); si.setStateValidityChecker(lambda s: True); si.setup()
        problem = ob.ProblemDefinition(si)
        a, b = space.allocState(), space.allocState(); a[0], a[1], b[0], b[1] = 0.1, 0.5, 0.9, 0.5
        problem.setStartAndGoalStates(a, b)
        planner = getattr(og, name)(si); planner.setProblemDefinition(problem); planner.setup()
        planner.solve(ob.plannerOrTerminationCondition(
            ob.exactSolnPlannerTerminationCondition(problem), ob.timedPlannerTerminationCondition(60.0)))
        path = problem.getSolutionPath()
        points = [(path.getState(i)[0], path.getState(i)[1]) for i in range(path.getStateCount())]
        print("edges", name, sum(edge not in validator.valid for edge in zip(points, points[1:])))
""")


def test_which_planners_respect_directed_motions():
    """RRT, RRTConnect (its goal tree checks new → tree) and RRT* only use a motion in the
    direction it was checked in; PRM checks an edge once and walks it both ways."""
    done = subprocess.run([sys.executable, "-c", DIRECTED], capture_output=True, text=True, timeout=120, check=False)
    counts = dict(line.split()[1:] for line in done.stdout.splitlines() if line.startswith("edges "))
    assert counts["RRT"] == counts["RRTConnect"] == counts["RRTstar"] == "0"
    assert int(counts["PRM"]) > 0


def test_import_jampin_does_not_import_ompl():
    code = "import sys, jampin, jampin.planners; assert 'ompl' not in sys.modules; print('ok')"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False,
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert done.stdout.strip() == "ok", done.stderr


def test_efforts_and_jammed_joints_are_read_once_when_the_validator_is_built(push):
    scene, si, _, _ = push
    with pytest.raises(UnknownNameError, match="tau"):
        JamMotionValidator(si, scene.analyzer, lambda s: s, tau={"no_such_joint": 1.0})
    with pytest.raises(UnknownNameError, match="jammed"):
        JamMotionValidator(si, scene.analyzer, lambda s: s, jammed=["no_such_joint"])
