"""Kinematic models of example-robot-data URDFs (jampin.scenes.robot_data)."""

from __future__ import annotations

import pytest

from jampin.scenes.robot_data import example_robot_urdf, load_example_robot


def test_loads_the_robots_the_scenes_use():
    assert load_example_robot("allegro_hand_description/urdf/allegro_right_hand.urdf").nq == 16
    assert load_example_robot("panda_description/urdf/panda.urdf").nq == 9
    assert load_example_robot("ur_description/urdf/ur5_robot.urdf").nq == 6


def test_a_missing_file_lists_the_robot_folders():
    with pytest.raises(FileNotFoundError, match="panda_description"):
        example_robot_urdf("panda_description/urdf/no_such.urdf")
