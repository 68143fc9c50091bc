"""Robots and scenes: URDF models with their collision geometry, composed into one system.

* :func:`load_urdf` loads a URDF into a ``pin.Model`` and a collision
  ``pin.GeometryModel``, after checking it (:mod:`jampin.robots.urdf_check`: sizes
  bounded, numbers finite, axes nonzero) and resolving its mesh paths
  (``package://`` through ``package_dirs``, relative ones from the URDF's
  folder); collision objects are named after the URDF's
  ``<collision name=...>`` where given, else Pinocchio's ``<link>_<k>``.
* :func:`load_robot` loads a robot of example-robot-data by name (``"panda"``,
  ``"ur5"``, ``"allegro_right_hand"``, ...; :func:`available_robots` lists them).
  example-robot-data 6 ships only files: they are found through the installed
  distribution's file list, never through a Python module.
* :func:`compose_scene` puts robots, workpieces (a URDF, or a coal primitive
  with mass and inertia) on free-flyer or planar joints, and fixed environment
  geometry into one model: everything that moves in one ``pin.Model``, the
  surroundings on the universe. Inputs are copied, never modified.
* :func:`lock_joints` fixes some joints at given coordinates (also the
  ``locked_joints`` argument of :func:`load_urdf`, :func:`load_robot` and
  :func:`compose_scene`).

All placements are ``pin.SE3`` in [m]; masses in [kg].
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from jampin.contacts.contact import finite_vector
from jampin.exceptions import InputError, UnknownNameError
from jampin.robots.example_robots import available_robots, example_robot_data_share, robot_files  # noqa: F401 (re-exported)
from jampin.robots.primitive import Primitive
from jampin.robots.urdf_check import UrdfLimits, check_urdf
from jampin.tolerances import NORMALIZED_Q

JOINT_TYPES = ("free-flyer", "planar")


@dataclass(frozen=True)
class Robot:
    """A model with its collision geometry.

    Attributes:
        name: robot or scene name.
        model: the kinematic and inertial model.
        geometry: collision geometry; object parent joints index ``model``.
        reference_configurations: named configurations from the SRDF
            (e.g. ``"default"``), each shape (nq,).
        urdf: path of the URDF it came from, if any.
    """

    name: str
    model: pin.Model
    geometry: pin.GeometryModel
    reference_configurations: dict[str, np.ndarray] = field(default_factory=dict)
    urdf: Path | None = None

    def neutral(self) -> np.ndarray:
        """The SRDF ``"default"`` configuration if there is one, else ``pin.neutral``."""
        if "default" in self.reference_configurations:
            return self.reference_configurations["default"].copy()
        return pin.neutral(self.model)


def load_urdf(
    path: str | Path,
    package_dirs: Sequence[str | Path] = (),
    root_joint: str | None = None,
    srdf: str | Path | None = None,
    name: str | None = None,
    locked_joints: Mapping[str, float | Sequence[float]] | None = None,
    limits: UrdfLimits = UrdfLimits(),
) -> Robot:
    """Load a URDF with its collision geometry, after :func:`jampin.robots.urdf_check.check_urdf`.

    Args:
        path: the URDF file.
        package_dirs: folders that contain the packages of ``package://`` mesh
            paths (the parent of each package folder). Plain relative mesh
            paths are taken from the URDF's folder.
        root_joint: None (the URDF root is fixed to the world), ``"free-flyer"``
            or ``"planar"`` (the root link moves on that joint).
        srdf: optional SRDF; its disabled collision pairs are ignored here, its
            reference configurations are kept.
        name: robot name (default: the file stem).
        locked_joints: joints fixed at given coordinates (see :func:`lock_joints`).
        limits: the sizes of URDF accepted (:class:`jampin.robots.urdf_check.UrdfLimits`).

    Raises:
        FileNotFoundError: the URDF or SRDF does not exist.
        UrdfError: the URDF fails a check (too large, a NaN mass, a zero axis,
            a missing or too large collision mesh, ...).
        InputError: an unknown ``root_joint``.
    """
    joint = root_joint_model(root_joint)
    checked = check_urdf(path, package_dirs, limits)
    path = checked.path
    dirs = [str(Path(d)) for d in package_dirs]
    model = pin.buildModelFromXML(checked.xml) if joint is None else pin.buildModelFromXML(checked.xml, joint)
    geometry = pin.buildGeomFromUrdfString(model, checked.xml, pin.GeometryType.COLLISION, None, dirs)
    name_collisions(geometry, checked.collision_names())
    references: dict[str, np.ndarray] = {}
    if srdf is not None:
        if not Path(srdf).is_file():
            raise FileNotFoundError(f"SRDF {str(srdf)!r} does not exist")
        pin.loadReferenceConfigurations(model, str(srdf), False)
        configurations = model.referenceConfigurations
        references = {str(e.key()): np.array(e.data(), dtype=float) for e in configurations}
    robot = Robot(name or path.stem, model, geometry, references, path)
    return robot if not locked_joints else lock_joints(robot, locked_joints)


def name_collisions(geometry: pin.GeometryModel, given: Mapping[str, str] | str | Path) -> None:
    """Rename collision objects after their URDF ``<collision name="...">`` where given.

    Pinocchio names the k-th collision of link L ``"L_k"``; a URDF name, when
    present and unique in the file, is friendlier (``"palm"`` rather than
    ``"world_0"``). ``given`` maps Pinocchio's names to the URDF's (or is the
    URDF file); objects without a URDF name keep Pinocchio's.
    """
    if not isinstance(given, Mapping):
        given = check_urdf(given).collision_names()
    names = list(given.values())
    taken = {g.name for g in geometry.geometryObjects}
    for obj in geometry.geometryObjects:
        new = given.get(obj.name)
        if new and names.count(new) == 1 and new not in taken:
            obj.name = new


def lock_joints(
    robot: Robot,
    locked: Mapping[str, float | Sequence[float]] | Sequence[str],
    q: np.ndarray | None = None,
) -> Robot:
    """The robot with some joints fixed (``pin.buildReducedModel``); inputs are not modified.

    Args:
        robot: the robot or scene.
        locked: joint name -> its coordinates: one number for a one-dof joint
            (an angle [rad] for a continuous one), else the joint's nq coordinates
            in Pinocchio's order; or just joint names, fixed at their coordinates in ``q``.
        q: configuration the named joints are fixed at, shape (nq,)
            (default: :meth:`Robot.neutral`); only used with a sequence of names.

    Returns:
        A :class:`Robot` without those joints; the other joints keep their names
        and order, reference configurations keep their values for them.

    Raises:
        UnknownNameError: a name is not a joint with coordinates (valid ones listed).
        InputError: coordinates of the wrong size, not finite, or not normalized.
    """
    model = robot.model
    full = robot.neutral() if q is None else finite_vector(q, model.nq, "q")
    full = full.copy()
    names = [model.names[j] for j in range(1, model.njoints) if model.joints[j].nq > 0]
    values = dict(locked) if isinstance(locked, Mapping) else {name: None for name in locked}
    for name, value in values.items():
        if name not in names:
            raise UnknownNameError("joint", name, names, "locked_joints")
        joint = model.joints[model.getJointId(name)]
        if value is not None:
            full[joint.idx_q : joint.idx_q + joint.nq] = joint_coordinates(joint, value, name)
    if not pin.isNormalized(model, full, NORMALIZED_Q):
        raise InputError("locked_joints", "the coordinates of a locked joint are not normalized")
    ids = [model.getJointId(name) for name in values]
    reduced, geometry = pin.buildReducedModel(model, robot.geometry, ids, full)
    references = {}
    for key, reference in robot.reference_configurations.items():
        kept = pin.neutral(reduced)
        for j in range(1, reduced.njoints):
            source = model.joints[model.getJointId(reduced.names[j])]
            target = reduced.joints[j]
            kept[target.idx_q : target.idx_q + target.nq] = reference[
                source.idx_q : source.idx_q + source.nq
            ]
        references[key] = kept
    return Robot(robot.name, reduced, geometry, references, robot.urdf)


def joint_coordinates(joint: pin.JointModel, value: float | Sequence[float], name: str) -> np.ndarray:
    """The nq coordinates of ``joint`` from one number (one-dof joints) or its nq coordinates."""
    if joint.nv == 1 and np.ndim(value) == 0:
        angle = float(finite_vector([value], 1, f"locked_joints[{name!r}]")[0])
        return np.array([angle] if joint.nq == 1 else [math.cos(angle), math.sin(angle)])
    return finite_vector(value, joint.nq, f"locked_joints[{name!r}]")


def root_joint_model(root_joint: str | None) -> pin.JointModel | None:
    """The Pinocchio joint model for ``root_joint`` (None, "free-flyer" or "planar")."""
    if root_joint is None:
        return None
    if root_joint == "free-flyer":
        return pin.JointModelFreeFlyer()
    if root_joint == "planar":
        return pin.JointModelPlanar()
    raise InputError("root_joint", f"{root_joint!r} is not one of {[None, *JOINT_TYPES]}")


def load_robot(
    name: str,
    root_joint: str | None = None,
    locked_joints: Mapping[str, float | Sequence[float]] | None = None,
) -> Robot:
    """Load a robot of example-robot-data by name, with collision geometry and SRDF configurations.

    Args:
        name: e.g. ``"panda"``, ``"ur5"``, ``"allegro_right_hand"``.
        root_joint: None (fixed base), ``"free-flyer"`` or ``"planar"``.
        locked_joints: joints fixed at given coordinates (see :func:`lock_joints`),
            e.g. ``{"panda_finger_joint1": 0.02}``.

    Raises:
        UnknownNameError: no such robot; the message lists the available names.
    """
    files = robot_files()
    if name not in files:
        raise UnknownNameError("example-robot-data robot", name, files, "load_robot")
    urdf, srdf = files[name]
    return load_urdf(urdf, [example_robot_data_share()], root_joint, srdf, name, locked_joints)


@dataclass(frozen=True)
class Workpiece:
    """A body on an unactuated joint: a primitive or a URDF.

    Attributes:
        name: joint name is ``"<name>_joint"``, body frame and geometry object
            ``"<name>"`` for a primitive; a URDF workpiece keeps its own link and
            geometry names, its root joint is ``"<name>_joint"``.
        body: a :class:`Primitive` or the path of a URDF.
        joint: ``"free-flyer"`` or ``"planar"`` (motion in the xy plane of the
            joint frame).
        placement: joint frame in the world (the workpiece's pose at q = neutral).
        package_dirs: for a URDF workpiece with ``package://`` meshes.
    """

    name: str
    body: Primitive | str | Path
    joint: str = "free-flyer"
    placement: pin.SE3 = field(default_factory=pin.SE3.Identity)
    package_dirs: Sequence[str | Path] = ()


@dataclass(frozen=True)
class Obstacle:
    """Fixed environment geometry (a table, a hole, a palm): a coal shape on the universe.

    Attributes:
        name: geometry object name.
        shape: any coal collision geometry (``coal.Halfspace`` for a floor).
        placement: the shape's frame in the world.
    """

    name: str
    shape: coal.CollisionGeometry
    placement: pin.SE3 = field(default_factory=pin.SE3.Identity)


def compose_scene(
    robots: Sequence[Robot | tuple[Robot, pin.SE3]] = (),
    workpieces: Sequence[Workpiece] = (),
    environment: Sequence[Obstacle] = (),
    name: str = "scene",
    locked_joints: Mapping[str, float | Sequence[float]] | None = None,
) -> Robot:
    """One model and geometry holding robots, workpieces and fixed surroundings.

    Args:
        robots: robots, each optionally with the placement of its base in the world.
        workpieces: bodies on free-flyer or planar joints.
        environment: fixed geometry, attached to the universe.
        name: scene name.
        locked_joints: joints of the scene fixed at given coordinates (see
            :func:`lock_joints`), after composing.

    Returns:
        A :class:`Robot` whose joints are the robots' joints in order, then the
        workpieces' joints; reference configurations are merged (workpieces at
        neutral). Gravity is the first robot's (default −9.81 z).

    Raises:
        InputError: two joints, frames or geometry objects would share a name.
    """
    model, geometry = pin.Model(), pin.GeometryModel()
    references: list[tuple[Robot, dict[str, np.ndarray]]] = []
    for entry in robots:
        robot, placement = entry if isinstance(entry, tuple) else (entry, pin.SE3.Identity())
        check_unique(model, geometry, robot.model, robot.geometry, robot.name)
        model, geometry = pin.appendModel(model, robot.model, geometry, robot.geometry, 0, placement)
        references.append((robot, robot.reference_configurations))
    for workpiece in workpieces:
        body_model, body_geometry = workpiece_model(workpiece)
        check_unique(model, geometry, body_model, body_geometry, workpiece.name)
        model, geometry = pin.appendModel(
            model, body_model, geometry, body_geometry, 0, workpiece.placement
        )
    for obstacle in environment:
        if geometry.existGeometryName(obstacle.name):
            raise InputError("environment", f"geometry name {obstacle.name!r} is already used")
        geometry.addGeometryObject(
            pin.GeometryObject(obstacle.name, 0, 0, obstacle.placement, obstacle.shape)
        )
    if robots:
        first = robots[0][0] if isinstance(robots[0], tuple) else robots[0]
        model.gravity = first.model.gravity
    scene = Robot(name, model, geometry, merge_references(model, references))
    return scene if not locked_joints else lock_joints(scene, locked_joints)


def workpiece_model(workpiece: Workpiece) -> tuple[pin.Model, pin.GeometryModel]:
    """A stand-alone model (universe + the workpiece's joint) and its geometry."""
    joint = root_joint_model(workpiece.joint)
    if joint is None:
        raise InputError(f"workpiece {workpiece.name!r}", "joint must be 'free-flyer' or 'planar'")
    if isinstance(workpiece.body, Primitive):
        model, geometry = pin.Model(), pin.GeometryModel()
        index = model.addJoint(0, joint, pin.SE3.Identity(), f"{workpiece.name}_joint")
        model.appendBodyToJoint(index, workpiece.body.inertia(), pin.SE3.Identity())
        joint_frame = model.addJointFrame(index, 0)
        frame = model.addBodyFrame(workpiece.name, index, pin.SE3.Identity(), joint_frame)
        geometry.addGeometryObject(
            pin.GeometryObject(
                workpiece.name, index, frame, pin.SE3.Identity(), workpiece.body.collision_geometry()
            )
        )
        return model, geometry
    robot = load_urdf(workpiece.body, workpiece.package_dirs, workpiece.joint)
    model = pin.Model(robot.model)
    old, new = model.names[1], f"{workpiece.name}_joint"
    model.names[1] = new
    for index, frame in enumerate(model.frames):
        if frame.name == old and frame.type == pin.FrameType.JOINT:
            renamed = pin.Frame(frame)
            renamed.name = new
            model.frames[index] = renamed
    return model, robot.geometry


def check_unique(
    model: pin.Model,
    geometry: pin.GeometryModel,
    other: pin.Model,
    other_geometry: pin.GeometryModel,
    what: str,
) -> None:
    """Refuse to append ``other`` if a joint, frame or geometry name would repeat."""
    for kind, mine, theirs in (
        ("joint", set(model.names[1:]), list(other.names[1:])),
        ("frame", {f.name for f in model.frames[1:]}, [f.name for f in other.frames[1:]]),
        (
            "geometry object",
            {g.name for g in geometry.geometryObjects},
            [g.name for g in other_geometry.geometryObjects],
        ),
    ):
        clash = sorted(mine.intersection(theirs))
        if clash:
            raise InputError(what, f"{kind} names {clash} are already used in the scene")


def merge_references(
    model: pin.Model, references: list[tuple[Robot, dict[str, np.ndarray]]]
) -> dict[str, np.ndarray]:
    """Reference configurations of the scene: each robot's, the rest at neutral."""
    names = {key for _, refs in references for key in refs}
    merged = {}
    for key in sorted(names):
        q = pin.neutral(model)
        for robot, refs in references:
            if key not in refs:
                continue
            for index in range(1, robot.model.njoints):
                joint = robot.model.joints[index]
                target = model.joints[model.getJointId(robot.model.names[index])]
                q[target.idx_q : target.idx_q + target.nq] = refs[key][
                    joint.idx_q : joint.idx_q + joint.nq
                ]
        merged[key] = q
    return merged
