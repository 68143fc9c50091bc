"""A planner's straight-line push, checked for jamming along the way.

The Panda of example-robot-data holds a box between its fingertips and drags
it along a straight Cartesian line on a table (world +x, 4 cm/s for 5 s),
starting close to its base. The trajectory is what a planner would produce: a
differential inverse-kinematics loop by pink (``pip install 'jampin[ik]'``: a
frame task on the hand with feedback on the SE(3) error, 100 Hz), the box
riding in the grasp. ``jampin.check_trajectory`` then reads the joint
velocities off the samples and gives the verdict intervals.

Scene (``jampin.scenes.panda_push``): the fingertips roll on two side faces
of the box (coal finds the contacts), one bottom corner of the box slides on
the table; the right finger squeezes with a force-controlled 10 N, the arm
and the left finger are position-controlled. The jammed joints are jampin's
default: the joints that move, which are the arm joints of the arm's vertical
plane (2, 4 and 6); the IK leaves ~1e-9 rad/s on joints 1, 3, 5 and 7, and the
report lists them as standing still at every sample. A box lying flat
on the table would need face contacts; a box tilted in the grasp touches the
table with one corner, which point contacts model exactly.

Result: close to the base (t up to 0.8 s, hand x below 0.3124 m) jamming is
possible; from t = 0.81 s on it is impossible: that is where the push is safe.
(With ``jammed="each"`` it is possible throughout: joint 2 alone can jam.)

Run: ``python examples/panda_push_trajectory.py [OUT_DIR]`` (writes
``panda_push_trajectory.png`` and ``panda_push_trajectory.csv``).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pink
import pinocchio as pin
from pink.tasks import FrameTask

import jampin
from jampin.cli.trajectory_output import plot_trajectory, write_report_csv
from jampin.scenes.panda_push import (
    HAND,
    RIGHT_FINGER,
    Grasp,
    hand_height,
    panda_push,
    place_box,
)

START = (0.28, 0.0)  # hand (x, y) at t = 0 [m]
SPEED = 0.04  # [m/s] along world +x
DURATION = 5.0  # [s]
RATE = 100.0  # [Hz] of the differential-IK loop
GRIP = 10.0  # [N], right finger


def straight_line_ik(
    model: pin.Model, q0: np.ndarray, relative: pin.SE3, heading: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Samples of the push: times (T,) and configurations (T, nq) from pink's differential IK.

    The hand moves at SPEED along the world direction ``heading`` [rad] from +x, in the
    table's plane. Each step, pink solves for the velocity that brings the hand frame to the
    next target in one step (a frame task of gain 1: feedback on the SE(3) error), the
    configuration is integrated on the manifold over ``1 / RATE`` and the box placed in the grasp.
    """
    configuration = pink.Configuration(model, model.createData(), q0)
    start = configuration.get_transform_frame_to_world(HAND).copy()
    task = FrameTask(HAND, position_cost=1.0, orientation_cost=1.0)
    times = np.arange(int(DURATION * RATE) + 1) / RATE
    samples = []
    for t in times:
        samples.append(configuration.q.copy())
        along = SPEED * (t + 1.0 / RATE) * np.array([np.cos(heading), np.sin(heading), 0.0])
        task.set_target(pin.SE3(start.rotation, start.translation + along))
        velocity = pink.solve_ik(configuration, [task], 1.0 / RATE, solver="quadprog")
        q = pin.integrate(model, configuration.q, velocity / RATE)
        place_box(model, q, relative)
        configuration = pink.Configuration(model, configuration.data, q, copy_data=False)
    return times, np.array(samples)


def main(out: Path = Path(".")) -> jampin.TrajectoryReport:
    grasp = Grasp()
    scene = panda_push(start=START, grip=GRIP, grasp=grasp)  # the analyzer, and a first configuration
    model = scene.analyzer.model
    relative = pin.SE3(pin.rpy.rpyToMatrix(*grasp.rpy), np.array(grasp.offset))
    times, q = straight_line_ik(model, scene.plan(0.0).q, relative)
    report = jampin.check_trajectory(
        scene.analyzer, q, times=times, tau={RIGHT_FINGER: -GRIP},
    )
    data = model.createData()
    for interval in report.intervals:
        pin.framesForwardKinematics(model, data, q[np.searchsorted(times, interval.start)])
        x = data.oMf[model.getFrameId(HAND)].translation[0]
        print(f"{interval}  (hand x from {x:.4f} m, height {hand_height(grasp, relative):.4f} m)")
    print(f"first unsafe: t = {report.first_unsafe}")
    out.mkdir(parents=True, exist_ok=True)
    write_report_csv(report, out / "panda_push_trajectory.csv")
    print(f"picture: {plot_trajectory(report, out / 'panda_push_trajectory.png', 'Panda drags a box along +x')}")
    return report


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("."))
