"""The model of a scene file: ``[robot]``, ``[[workpieces]]`` and ``[[environment]]``.

The robot comes from a URDF (paths relative to the scene file), a URDF bundled
with jampin or example-robot-data; workpieces (shapes or URDFs on free-flyer
or planar joints) and fixed obstacles are composed onto it
(:func:`jampin.robots.models.compose_scene`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import coal
import numpy as np
import pinocchio as pin

from jampin.exceptions import JampinError
from jampin.files.scene_reader import Reader
from jampin.files.scene_values import configuration_vector
from jampin.robots import models as robots
from jampin.robots.bundled_urdf import urdf_folder, urdf_path
from jampin.robots.models import (
    JOINT_TYPES,
    Obstacle,
    Primitive,
    Robot,
    Workpiece,
    compose_scene,
    load_robot,
    load_urdf,
)

SHAPES = {
    "box": "size = [lx, ly, lz]",
    "cylinder": "size = [radius, length]",
    "sphere": "size = [radius]",
}
ENVIRONMENT_SHAPES = tuple(SHAPES) + ("halfspace",)
MODEL_SOURCES = ("urdf", "bundled_urdf", "example_robot_data")


def read_robot(top: Reader, name: str) -> Robot:
    """The composed model of the document ``top``: robot, workpieces, environment.

    Args:
        top: reader of the whole document.
        name: the scene's name (the composed model's name).
    """
    robot_reader = top.child("robot")
    robot = read_model(robot_reader)
    workpieces = [read_workpiece(entry) for entry in top.children("workpieces")]
    environment = [read_obstacle(entry) for entry in top.children("environment")]
    placement = (
        placement_value(robot_reader, "placement") if "placement" in robot_reader.table else None
    )
    if workpieces or environment or placement is not None:
        base = robot if placement is None else (robot, placement)
        try:
            robot = compose_scene([base], workpieces, environment, name)
        except JampinError as error:
            raise top.error("workpieces", str(error)) from None
    if "locked_joints" in robot_reader.table:
        robot = lock_joints(robot, robot_reader)
    if "gravity" in robot_reader.table:
        robot.model.gravity = pin.Motion(robot_reader.numbers("gravity", 3), np.zeros(3))
    return robot


def read_model(robot: Reader) -> Robot:
    """The robot of ``[robot]``: exactly one of ``urdf``, ``bundled_urdf``, ``example_robot_data``."""
    robot.check_keys(
        MODEL_SOURCES
        + ("package_dirs", "srdf", "root_joint", "placement", "locked_joints", "gravity")
    )
    given = [s for s in MODEL_SOURCES if s in robot.table]
    if len(given) != 1:
        raise robot.error(
            "", f"give exactly one of {', '.join(MODEL_SOURCES)}", given or None, MODEL_SOURCES
        )
    root_joint = robot.string("root_joint", list(JOINT_TYPES), None)
    source = given[0]
    if source == "example_robot_data":
        for key in ("package_dirs", "srdf"):
            if key in robot.table:
                raise robot.error(
                    key, "only for urdf = ...: example-robot-data robots come with theirs"
                )
        name = robot.string("example_robot_data")
        try:
            return load_robot(name, root_joint)
        except JampinError as error:
            valid = getattr(error, "valid", None)
            raise robot.error(
                "example_robot_data", "no such example-robot-data robot", name, valid
            ) from None
    if source == "urdf":
        path = scene_path(robot, "urdf")
    else:
        name = robot.string("bundled_urdf")
        try:
            path = urdf_path(name)
        except FileNotFoundError:
            bundled = sorted(p.name for p in urdf_folder().glob("*.urdf"))
            raise robot.error("bundled_urdf", "no such bundled URDF", name, bundled) from None
    dirs = [
        scene_folder(robot, f"package_dirs[{i}]", d)
        for i, d in enumerate(robot.raw("package_dirs", []))
    ]
    srdf = scene_path(robot, "srdf") if "srdf" in robot.table else None
    try:
        return load_urdf(path, dirs, root_joint, srdf)
    except (RuntimeError, ValueError, FileNotFoundError) as cause:
        raise robot.error(source, f"cannot be loaded: {cause}", robot.raw(source)) from None


def scene_path(reader: Reader, key: str) -> Path:
    """An existing file named at ``key``, relative to the scene file's folder."""
    path = Path(reader.file).parent / reader.string(key)
    if not path.is_file():
        raise reader.error(
            key,
            f"no such file {str(path)!r} (paths are relative to the scene file)",
            reader.raw(key),
        )
    return path


def scene_folder(reader: Reader, key: str, value: Any) -> Path:
    """An existing folder ``value`` (given at ``key``), relative to the scene file's folder."""
    if not isinstance(value, str):
        raise reader.error(key, "must be a folder path string", value)
    path = Path(reader.file).parent / value
    if not path.is_dir():
        raise reader.error(
            key, f"no such folder {str(path)!r} (paths are relative to the scene file)", value
        )
    return path


def read_workpiece(entry: Reader) -> Workpiece:
    """One ``[[workpieces]]`` entry: a shape (size [m], mass [kg]) or a URDF on a joint."""
    entry.check_keys(
        ("name", "joint", "placement", "shape", "size", "mass", "urdf", "package_dirs"),
        required=("name",),
    )
    name = entry.string("name")
    joint = entry.string("joint", list(JOINT_TYPES), "free-flyer")
    placement = (
        placement_value(entry, "placement") if "placement" in entry.table else pin.SE3.Identity()
    )
    if ("urdf" in entry.table) == ("shape" in entry.table):
        raise entry.error(
            "",
            "give either shape (+ size, mass) or urdf",
            sorted(entry.table),
            ["shape", "urdf"],
        )
    if "urdf" in entry.table:
        for key in ("size", "mass"):
            if key in entry.table:
                raise entry.error(key, "a URDF workpiece takes its size and mass from the URDF")
        dirs = [
            scene_folder(entry, f"package_dirs[{i}]", d)
            for i, d in enumerate(entry.raw("package_dirs", []))
        ]
        return Workpiece(name, scene_path(entry, "urdf"), joint, placement, dirs)
    return Workpiece(name, primitive(entry), joint, placement)


def read_obstacle(entry: Reader) -> Obstacle:
    """One ``[[environment]]`` entry: a box, cylinder, sphere or halfspace fixed in the world."""
    entry.check_keys(
        ("name", "shape", "size", "normal", "offset", "placement"), required=("name", "shape")
    )
    shape = entry.string("shape", ENVIRONMENT_SHAPES)
    placement = (
        placement_value(entry, "placement") if "placement" in entry.table else pin.SE3.Identity()
    )
    if shape == "halfspace":
        for key in ("size",):
            if key in entry.table:
                raise entry.error(key, "a halfspace has normal and offset, not size")
        geometry = coal.Halfspace(entry.unit("normal"), entry.number("offset", 0.0))
    else:
        for key in ("normal", "offset"):
            if key in entry.table:
                raise entry.error(
                    key, f"only for shape = 'halfspace'; a {shape} has {SHAPES[shape]}"
                )
        size = entry.numbers("size")
        geometry = primitive_geometry(entry, shape, size)
    return Obstacle(entry.string("name"), geometry, placement)


def lock_joints(robot: Robot, reader: Reader) -> Robot:
    """The robot with the joints of ``locked_joints`` fixed at the given values (``pin.buildReducedModel``).

    ``locked_joints`` is a table by joint name of values in natural coordinates
    (as in ``plan.q``); the other joints keep their names and order.
    """
    table = reader.child("locked_joints")
    model = robot.model
    q = configuration_vector(reader, "locked_joints", dict(table.table), model, robot.neutral())
    return robots.lock_joints(robot, list(table.table), q)


def placement_value(reader: Reader, key: str) -> pin.SE3:
    """A placement ``{ xyz = [x, y, z], rpy = [roll, pitch, yaw] }`` [m], [rad] (both optional)."""
    table = reader.child(key)
    table.check_keys(("xyz", "rpy"))
    xyz = table.numbers("xyz", 3, np.zeros(3))
    rpy = table.numbers("rpy", 3, np.zeros(3))
    return pin.SE3(pin.rpy.rpyToMatrix(*rpy), np.asarray(xyz, dtype=float))


def primitive(entry: Reader) -> Primitive:
    """A workpiece primitive from ``shape``, ``size`` [m] and ``mass`` [kg]."""
    shape = entry.string("shape", list(SHAPES))
    size = entry.numbers("size")
    primitive_geometry(entry, shape, size)
    mass = entry.number("mass")
    if not mass > 0:
        raise entry.number_error("mass", "must be > 0 [kg]", mass)
    return Primitive(shape, tuple(size), mass)


def primitive_geometry(entry: Reader, shape: str, size: np.ndarray) -> coal.CollisionGeometry:
    """The coal shape of a box, cylinder or sphere, after checking ``size``."""
    counts = {"box": 3, "cylinder": 2, "sphere": 1}
    if len(size) != counts[shape] or not np.all(size > 0):
        raise entry.error(
            "size", f"a {shape} takes {SHAPES[shape]}, all > 0 [m]", entry.raw("size")
        )
    if shape == "box":
        return coal.Box(*size)
    if shape == "cylinder":
        return coal.Cylinder(*size)
    return coal.Sphere(size[0])
