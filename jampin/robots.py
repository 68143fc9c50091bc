"""Robots and scenes: URDF models with their collision geometry, composed into one system.

* :func:`load_urdf` loads a URDF into a ``pin.Model`` and a collision
  ``pin.GeometryModel`` with meshes resolved (``package://`` paths through
  ``package_dirs``); collision objects are named after the URDF's
  ``<collision name=...>`` where given, else Pinocchio's ``<link>_<k>``.
* :func:`load_robot` loads a robot of example-robot-data by name (``"panda"``,
  ``"ur5"``, ``"allegro_right_hand"``, ...; :func:`available_robots` lists them).
  example-robot-data 6 ships only files: they are found through the installed
  distribution's file list, never through a Python module.
* :func:`compose_scene` puts robots, workpieces (a URDF, or a coal primitive
  with mass and inertia) on free-flyer or planar joints, and fixed environment
  geometry into one model, the way DESIGN.md §1 wants it: everything that moves
  in one ``pin.Model``, the surroundings on the universe. Inputs are copied,
  never modified.

All placements are ``pin.SE3`` in [m]; masses in [kg].
"""

from __future__ import annotations

import functools
import importlib.metadata
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree import ElementTree

import coal
import numpy as np
import pinocchio as pin

from .exceptions import InputError, UnknownNameError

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
) -> Robot:
    """Load a URDF with its collision geometry.

    Args:
        path: the URDF file.
        package_dirs: folders that contain the packages of ``package://`` mesh
            paths (the parent of each package folder).
        root_joint: None (the URDF root is fixed to the world), ``"free-flyer"``
            or ``"planar"`` (the root link moves on that joint).
        srdf: optional SRDF; its disabled collision pairs are ignored here, its
            reference configurations are kept.
        name: robot name (default: the file stem).

    Raises:
        FileNotFoundError: the URDF or SRDF does not exist.
        InputError: an unknown ``root_joint``.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"URDF {str(path)!r} does not exist")
    dirs = [str(Path(d)) for d in package_dirs]
    joint = root_joint_model(root_joint)
    if joint is None:
        model = pin.buildModelFromUrdf(str(path))
    else:
        model = pin.buildModelFromUrdf(str(path), joint)
    geometry = pin.buildGeomFromUrdf(model, str(path), pin.GeometryType.COLLISION, None, dirs)
    name_collisions(geometry, path)
    references: dict[str, np.ndarray] = {}
    if srdf is not None:
        if not Path(srdf).is_file():
            raise FileNotFoundError(f"SRDF {str(srdf)!r} does not exist")
        pin.loadReferenceConfigurations(model, str(srdf), False)
        configurations = model.referenceConfigurations
        references = {str(e.key()): np.array(e.data(), dtype=float) for e in configurations}
    return Robot(name or path.stem, model, geometry, references, path)


def name_collisions(geometry: pin.GeometryModel, path: Path) -> None:
    """Rename collision objects after their URDF ``<collision name="...">`` where given.

    Pinocchio names the k-th collision of link L ``"L_k"``; a URDF name, when
    present and unique in the file, is friendlier (``"palm"`` rather than
    ``"world_0"``). Objects without a URDF name keep Pinocchio's.
    """
    links = ElementTree.parse(path).getroot().findall("link")
    given = {
        f"{link.get('name')}_{k}": collision.get("name")
        for link in links
        for k, collision in enumerate(link.findall("collision"))
        if collision.get("name")
    }
    names = list(given.values())
    taken = {g.name for g in geometry.geometryObjects}
    for obj in geometry.geometryObjects:
        new = given.get(obj.name)
        if new and names.count(new) == 1 and new not in taken:
            obj.name = new


def root_joint_model(root_joint: str | None) -> pin.JointModel | None:
    """The Pinocchio joint model for ``root_joint`` (None, "free-flyer" or "planar")."""
    if root_joint is None:
        return None
    if root_joint == "free-flyer":
        return pin.JointModelFreeFlyer()
    if root_joint == "planar":
        return pin.JointModelPlanar()
    raise InputError("root_joint", f"{root_joint!r} is not one of {[None, *JOINT_TYPES]}")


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
    """Names accepted by :func:`load_robot`, sorted."""
    return tuple(sorted(robot_files()))


def load_robot(name: str, root_joint: str | None = None) -> Robot:
    """Load a robot of example-robot-data by name, with collision geometry and SRDF configurations.

    Args:
        name: e.g. ``"panda"``, ``"ur5"``, ``"allegro_right_hand"``.
        root_joint: None (fixed base), ``"free-flyer"`` or ``"planar"``.

    Raises:
        UnknownNameError: no such robot; the message lists the available names.
    """
    files = robot_files()
    if name not in files:
        raise UnknownNameError("example-robot-data robot", name, files, "load_robot")
    urdf, srdf = files[name]
    return load_urdf(urdf, [example_robot_data_share()], root_joint, srdf, name)


@dataclass(frozen=True)
class Primitive:
    """A coal primitive workpiece body with uniform density.

    Attributes:
        shape: ``"box"`` (size = (lx, ly, lz)), ``"cylinder"`` (size = (radius,
            length), axis z) or ``"sphere"`` (size = (radius,)), in [m].
        size: dimensions [m] as above.
        mass: mass [kg].
    """

    shape: str
    size: Sequence[float]
    mass: float

    def collision_geometry(self) -> coal.CollisionGeometry:
        """The coal shape, centred on the body frame."""
        size = self._size()
        if self.shape == "box":
            return coal.Box(*size)
        if self.shape == "cylinder":
            return coal.Cylinder(size[0], size[1])
        return coal.Sphere(size[0])

    def inertia(self) -> pin.Inertia:
        """Spatial inertia of the uniform solid about the body frame."""
        size = self._size()
        if not self.mass > 0.0:
            raise InputError("Primitive.mass", f"must be > 0 [kg], got {self.mass!r}")
        if self.shape == "box":
            return pin.Inertia.FromBox(self.mass, *size)
        if self.shape == "cylinder":
            return pin.Inertia.FromCylinder(self.mass, size[0], size[1])
        return pin.Inertia.FromSphere(self.mass, size[0])

    def _size(self) -> tuple[float, ...]:
        counts = {"box": 3, "cylinder": 2, "sphere": 1}
        if self.shape not in counts:
            raise InputError("Primitive.shape", f"{self.shape!r} is not one of {sorted(counts)}")
        size = tuple(float(s) for s in self.size)
        if len(size) != counts[self.shape] or not all(s > 0.0 for s in size):
            raise InputError(
                "Primitive.size",
                f"a {self.shape} needs {counts[self.shape]} positive dimensions [m], got {self.size!r}",
            )
        return size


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
) -> Robot:
    """One model and geometry holding robots, workpieces and fixed surroundings.

    Args:
        robots: robots, each optionally with the placement of its base in the world.
        workpieces: bodies on free-flyer or planar joints.
        environment: fixed geometry, attached to the universe.
        name: scene name.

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
    return Robot(name, model, geometry, merge_references(model, references))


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
