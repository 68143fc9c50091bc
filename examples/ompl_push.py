"""RRT plans a push of the Panda's grasped box that cannot jam, where the straight push may.

The scene is ``jampin.scenes.panda_push`` (the box between the fingertips, one corner sliding
on the table, the right finger squeezing with 10 N). The planning space is the hand's
position (x, y) on the table [m], fingers pointing down; pink's inverse kinematics turns a
state into the Panda's configuration (from one fixed seed, so a state has one configuration)
and ``jampin.planners.ompl.JamMotionValidator`` checks every motion the planner tries as a
trajectory, every 5 mm: valid when jamming is impossible at every sample.

What it shows:

* the straight push from (0.28, 0) to (0.36, 0) along +x is rejected: in the arm's vertical
  plane jamming is possible up to hand x ≈ 0.31 m (the example
  ``panda_push_trajectory.py`` finds 0.3124 m);
* validity is directed: moving the hand along +y is valid, the same motion back along −y is
  not first-order stable (the table corner's friction would turn the box out of the grasp);
* RRT (OMPL, fixed seed) finds a path off the plane whose every motion is valid; the whole
  path, checked again as one trajectory, is jam-free at every sample.

The possible region is thin (a push 10° off +x is already safe there), so RRT needs no
detour to speak of; what it does need is to move forward: motions with a backward
component are not-stable.

Run: ``python examples/ompl_push.py [SEED]``; prints the costs per motion check, with and
without the inverse kinematics.
"""

from __future__ import annotations

import sys
from itertools import pairwise

import numpy as np
import pink
import pinocchio as pin
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou
from pink.tasks import FrameTask

import jampin
from jampin.planners.ompl import JamMotionValidator
from jampin.scenes.panda_push import HAND, RIGHT_FINGER, Grasp, hand_height, panda_push, place_box

START, GOAL = (0.28, 0.0), (0.36, 0.0)  # hand (x, y) [m]
BOUNDS = ((0.27, 0.40), (-0.06, 0.06))  # planning box for (x, y) [m]
GRIP = 10.0  # [N], right finger
STEP = 0.005  # [m] between the samples of a motion
RANGE = 0.03  # [m] RRT's longest motion


class HandIK:
    """Hand (x, y) → the scene's configuration, by pink from one fixed seed (fingers down)."""

    def __init__(self, model: pin.Model, seed: np.ndarray, relative: pin.SE3, height: float) -> None:
        self.model, self.seed, self.relative, self.height = model, seed, relative, height
        self.task = FrameTask(HAND, position_cost=1.0, orientation_cost=1.0)
        self.down = pin.rpy.rpyToMatrix(np.pi, 0.0, 0.0)

    def __call__(self, x: float, y: float) -> np.ndarray:
        configuration = pink.Configuration(self.model, self.model.createData(), self.seed)
        self.task.set_target(pin.SE3(self.down, np.array([x, y, self.height])))
        for _ in range(50):  # full Gauss-Newton steps (dt = 1): 4 or 5 iterations here
            if np.linalg.norm(self.task.compute_error(configuration)) < 1e-12:
                q = configuration.q.copy()
                place_box(self.model, q, self.relative)
                return q
            velocity = pink.solve_ik(configuration, [self.task], 1.0, solver="quadprog")
            configuration.integrate_inplace(velocity, 1.0)
        raise RuntimeError(f"pink did not reach the hand position ({x}, {y})")


def state(space: ob.StateSpace, xy: tuple[float, float]) -> ob.State:
    s = space.allocState()
    s[0], s[1] = xy
    return s


def main(seed: int = 1) -> dict[str, object]:
    ou.RNG.setSeed(seed)  # before any OMPL sampling in this process
    grasp = Grasp()
    scene = panda_push(start=START, grip=GRIP, grasp=grasp)
    model = scene.analyzer.model
    relative = pin.SE3(pin.rpy.rpyToMatrix(*grasp.rpy), np.array(grasp.offset))
    ik = HandIK(model, scene.plan(0.0).q, relative, hand_height(grasp, relative))

    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    for axis, (low, high) in enumerate(BOUNDS):
        bounds.setLow(axis, low)
        bounds.setHigh(axis, high)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    validator = JamMotionValidator(
        si, scene.analyzer, lambda s: ik(s[0], s[1]), step=STEP, tau={RIGHT_FINGER: -GRIP}
    )
    si.setMotionValidator(validator)
    si.setStateValidityChecker(lambda s: True)  # the verdict needs a direction: motions decide
    si.setup()
    start, goal = state(space, START), state(space, GOAL)

    straight = validator.check(start, goal)
    print(f"straight push {START} -> {GOAL}:", ", ".join(map(str, straight.intervals)))
    side = validator.check(state(space, (0.30, 0.0)), state(space, (0.30, 0.04)))
    back = validator.check(state(space, (0.30, 0.04)), state(space, (0.30, 0.0)))
    print(f"along +y: {sorted({v.value for v in side.verdicts})}, back along -y: {sorted({v.value for v in back.verdicts})}")

    problem = ob.ProblemDefinition(si)
    problem.setStartAndGoalStates(start, goal, 1e-9)
    planner = og.RRT(si)
    planner.setRange(RANGE)
    planner.setProblemDefinition(problem)
    planner.setup()
    validator.costs = type(validator.costs)()  # count the planner's checks only
    status = planner.solve(ob.plannerOrTerminationCondition(
        ob.exactSolnPlannerTerminationCondition(problem), ob.timedPlannerTerminationCondition(300.0)))
    path = problem.getSolutionPath()
    points = np.array([[path.getState(i)[0], path.getState(i)[1]] for i in range(path.getStateCount())])
    costs = validator.costs
    print(f"RRT: {status}; {len(points)} states: " + " ".join(f"({x:.3f}, {y:.3f})" for x, y in points))
    with_ik, without_ik = costs.per_motion()
    print(f"{costs.motions} motions checked ({costs.valid} valid, {costs.samples} samples): "
          f"{1e3 * with_ik:.1f} ms per check with IK, {1e3 * without_ik:.1f} ms without "
          f"({1e3 * costs.configuration_seconds / costs.samples:.2f} ms IK per sample)")

    dense = np.concatenate([
        [a + (b - a) * u for u in np.linspace(0.0, 1.0, max(3, int(np.ceil(np.linalg.norm(b - a) / STEP)) + 1))][:-1]
        for a, b in pairwise(points)] + [points[-1:]])
    length = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    whole = jampin.check_trajectory(scene.analyzer, np.array([ik(x, y) for x, y in dense]),
                                    times=length, tau={RIGHT_FINGER: -GRIP})
    print("the whole path as one trajectory:", ", ".join(map(str, whole.intervals)))
    return {"straight": straight, "side": side, "back": back, "status": status,
            "points": points, "whole": whole, "costs": costs}


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1)
