"""The robots of example-robot-data: found through the installed distribution's files.

example-robot-data 6 ships only files (no Python module): URDFs, SRDFs and meshes
under ``<prefix>/share/example-robot-data/robots/<name>_description/``. Its
``package://example-robot-data/...`` mesh paths resolve against the ``share``
folder (:func:`example_robot_data_share`).
"""

from __future__ import annotations

import functools
import importlib.metadata
from pathlib import Path


@functools.cache
def example_robot_data_share() -> Path:
    """The ``share`` folder of example-robot-data (it holds ``example-robot-data/``).

    This is the ``package_dirs`` entry that resolves its ``package://`` paths.

    Raises:
        FileNotFoundError: example-robot-data is not installed.
    """
    try:
        distribution = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise FileNotFoundError(
            "example-robot-data is not installed (pip install example-robot-data)"
        ) from None
    for file in distribution.files or ():
        if str(file).replace("\\", "/").endswith("share/example-robot-data/package.xml"):
            return Path(str(distribution.locate_file(file))).parent.parent
    raise FileNotFoundError(
        "example-robot-data is installed but has no share/example-robot-data/package.xml"
    )


@functools.cache
def robot_files() -> dict[str, tuple[Path, Path | None]]:
    """Every robot of example-robot-data: name -> (URDF, SRDF or None).

    A robot's name is its URDF file stem (``panda``, ``ur5_robot``, ...); a stem
    ending in ``_robot`` is also known without it (``ur5``). A stem found in two
    description folders is known only as ``<folder>/<stem>``.
    """
    robots = example_robot_data_share() / "example-robot-data" / "robots"
    urdfs = sorted(robots.glob("*/*/*.urdf"))
    stems = [urdf.stem for urdf in urdfs]
    found: dict[str, tuple[Path, Path | None]] = {}
    for urdf in urdfs:
        description = urdf.parent.parent
        entry = (urdf, find_srdf(description, urdf.stem))
        if stems.count(urdf.stem) > 1:
            found[f"{description.name.removesuffix('_description')}/{urdf.stem}"] = entry
            continue
        found[urdf.stem] = entry
        alias = urdf.stem.removesuffix("_robot")
        if alias != urdf.stem and alias not in stems:
            found[alias] = entry
    return found


def find_srdf(description: Path, stem: str) -> Path | None:
    """The SRDF of a URDF: same stem, or the stem without ``_robot``, in ``srdf/``."""
    for candidate in (stem, stem.removesuffix("_robot")):
        path = description / "srdf" / f"{candidate}.srdf"
        if path.is_file():
            return path
    return None


def available_robots() -> tuple[str, ...]:
    """Names accepted by :func:`jampin.robots.models.load_robot`, sorted."""
    return tuple(sorted(robot_files()))
