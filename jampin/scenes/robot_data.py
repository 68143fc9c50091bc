"""Kinematic models of example-robot-data URDFs, without loading their meshes.

:func:`jampin.robots.models.load_robot` loads a robot with its collision geometry;
the scenes here bring their own contact geometry and need only the kinematic
model, which loads in milliseconds.
"""

from __future__ import annotations

from pathlib import Path

import pinocchio as pin

from jampin.robots.models import example_robot_data_share


def example_robot_urdf(relative: str) -> Path:
    """Path of a URDF given relative to ``example-robot-data/robots/``.

    Example: ``example_robot_urdf("allegro_hand_description/urdf/allegro_right_hand.urdf")``.

    Raises:
        FileNotFoundError: listing the robot folders that exist.
    """
    robots = example_robot_data_share() / "example-robot-data" / "robots"
    path = robots / relative
    if not path.is_file():
        available = sorted(p.name for p in robots.iterdir() if p.is_dir())
        raise FileNotFoundError(f"no {relative!r} in {robots}; robot folders: {available}")
    return path


def load_example_robot(relative: str) -> pin.Model:
    """The kinematic model of an example-robot-data URDF (no geometry)."""
    return pin.buildModelFromUrdf(str(example_robot_urdf(relative)))
