"""Robots from the example-robot-data package (data only, no Python module).

example-robot-data 6 installs its robots under
``<prefix>/share/example-robot-data/robots/<name>_description/``; mesh paths are
``package://example-robot-data/...``, so the package directory to give
Pinocchio is the ``share`` folder (see NOTES-stack.md).
"""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

import pinocchio as pin

PACKAGE_XML = "share/example-robot-data/package.xml"


def example_robot_data_share() -> Path:
    """The ``share`` folder that holds ``example-robot-data/``.

    Raises:
        FileNotFoundError: the package is installed without its package.xml.
    """
    distribution = importlib.metadata.distribution("example-robot-data")
    for file in distribution.files or ():
        if str(file).replace("\\", "/").endswith(PACKAGE_XML):
            return Path(distribution.locate_file(file)).parent.parent
    raise FileNotFoundError(f"example-robot-data is installed but has no {PACKAGE_XML}")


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
