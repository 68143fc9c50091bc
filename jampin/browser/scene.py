"""The bodies the browser view draws, and where its camera looks.

* :func:`view_geometry`: from a built scene file, the robot's visual meshes (from
  its URDF, on the scene's composed model) with the collision geometry standing
  in for every body that has no visual (workpieces, fixed surroundings, links
  without ``<visual>``), the collision geometry itself, and the half-spaces and
  planes (drawn as square slabs, since they have no extent).
* :func:`camera_pose`: a camera position and target showing the whole scene,
  looking across the plane of a planar analysis, the up axis against gravity.

Placements are ``pin.SE3`` in the world [m]; colours RGBA in [0, 1].
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
from matplotlib.colors import to_rgba

from jampin.files.scene_build import BuiltScene
from jampin.files.scene_file import SceneFile
from jampin.plots.scene_plots import ROOT_JOINTS, body_colour
from jampin.robots.bundled_urdf import urdf_path
from jampin.robots.models import example_robot_data_share, robot_files

# What Pinocchio's ViserVisualizer can load (the rest is listed as not drawn).
DRAWABLE = (coal.Box, coal.Sphere, coal.Cylinder, coal.Convex, coal.BVHModelBase)
FLAT = (coal.Halfspace, coal.Plane)
WORLD_OPACITY = 0.55
WORKPIECE_OPACITY = 0.6  # the contacts on and inside workpieces stay visible


@dataclass(frozen=True)
class Slab:
    """A half-space or plane of the scene: ``normal · x = offset`` in the world.

    Attributes:
        name: the geometry object's name.
        normal: unit normal in the world, shape (3,) (out of a half-space's solid).
        offset: [m].
        colour: RGBA.
    """

    name: str
    normal: np.ndarray
    offset: float
    colour: tuple[float, float, float, float]


@dataclass(frozen=True)
class ViewGeometry:
    """What the view draws of a scene.

    Attributes:
        visual: visual meshes with collision stand-ins (None: no URDF visuals loaded).
        collision: the collision objects the viewer can draw, coloured by body.
        slabs: the half-spaces and planes (on the universe).
        skipped: objects not drawn, as ``"name (Type)"``.
        visual_note: why there are no visual meshes, or "".
    """

    visual: pin.GeometryModel | None
    collision: pin.GeometryModel
    slabs: tuple[Slab, ...]
    skipped: tuple[str, ...]
    visual_note: str = ""


def robot_description(file: SceneFile) -> tuple[Path, list[Path]] | None:
    """The robot's URDF and package folders, as the file's ``[robot]`` names them (None: none)."""
    robot = file.document.get("robot", {})
    if "example_robot_data" in robot:
        entry = robot_files().get(robot["example_robot_data"])
        return None if entry is None else (entry[0], [example_robot_data_share()])
    if "bundled_urdf" in robot:
        return urdf_path(robot["bundled_urdf"]), []
    if "urdf" in robot:
        base = file.path.parent
        return base / robot["urdf"], [base / d for d in robot.get("package_dirs", [])]
    return None


def view_geometry(file: SceneFile, built: BuiltScene) -> ViewGeometry:
    """The visual and collision geometry of ``built`` (what ``file`` built), for the view."""
    model = built.analyzer.model
    collision, slabs, skipped = drawable_collision(model, built.robot.geometry)
    visual, reason = None, ""
    description = robot_description(file)
    if description is None:
        reason = "the robot has no URDF"
    else:
        urdf, folders = description
        try:
            urdf_visual = pin.buildGeomFromUrdf(
                model, str(urdf), pin.GeometryType.VISUAL, None, [str(f) for f in folders]
            )
        except (RuntimeError, ValueError) as error:  # a mesh that cannot be found or read
            reason = f"visual meshes of {urdf.name} not loaded: {error}"
        else:
            if urdf_visual.ngeoms:
                visual = with_stand_ins(urdf_visual, collision)
            else:
                reason = f"{urdf.name} has no <visual> elements"
    return ViewGeometry(visual, collision, tuple(slabs), tuple(skipped), reason)


def drawable_collision(
    model: pin.Model, geometry: pin.GeometryModel
) -> tuple[pin.GeometryModel, list[Slab], list[str]]:
    """A coloured copy of the drawable collision objects; the flat ones as slabs; the rest skipped."""
    workpieces = [j for j in range(1, model.njoints) if model.joints[j].shortname() in ROOT_JOINTS]
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    drawable, slabs, skipped = pin.GeometryModel(), [], []
    for obj in geometry.geometryObjects:
        shape = obj.geometry
        colour = to_rgba(body_colour(obj.parentJoint, workpieces))
        if obj.parentJoint == 0:
            colour = (*colour[:3], WORLD_OPACITY)
        elif obj.parentJoint in workpieces:
            colour = (*colour[:3], WORKPIECE_OPACITY)
        if isinstance(shape, FLAT) and obj.parentJoint == 0:
            placement = data.oMi[0] * obj.placement
            normal = placement.rotation @ np.asarray(shape.n, dtype=float)
            offset = float(shape.d + normal @ placement.translation)
            slabs.append(Slab(obj.name, normal, offset, colour))
        elif isinstance(shape, DRAWABLE):
            copy = pin.GeometryObject(obj)
            copy.meshColor = np.array(colour)
            drawable.addGeometryObject(copy)
        else:
            skipped.append(f"{obj.name} ({type(shape).__name__})")
    return drawable, slabs, skipped


def with_stand_ins(visual: pin.GeometryModel, collision: pin.GeometryModel) -> pin.GeometryModel:
    """``visual`` plus every collision object on a body (frame) that has no visual object."""
    shown = {obj.parentFrame for obj in visual.geometryObjects}
    names = {obj.name for obj in visual.geometryObjects}
    combined = pin.GeometryModel(visual)
    for obj in collision.geometryObjects:
        if obj.parentFrame in shown:
            continue
        copy = pin.GeometryObject(obj)
        if copy.name in names:
            copy.name = f"{copy.name}_collision"
        combined.addGeometryObject(copy)
    return combined


def scene_points(model: pin.Model, q: np.ndarray, geometry: pin.GeometryModel) -> np.ndarray:
    """Joint origins and geometry object origins at ``q`` [m], shape (n, 3)."""
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    geometry_data = pin.GeometryData(geometry)
    pin.updateGeometryPlacements(model, data, geometry, geometry_data)
    origins = [data.oMi[j].translation for j in range(1, model.njoints)]
    origins += [placement.translation for placement in geometry_data.oMg]
    return np.array(origins).reshape(-1, 3)


def up_axis(model: pin.Model) -> np.ndarray:
    """The unit vector against gravity (+z without gravity), shape (3,)."""
    gravity = np.asarray(model.gravity.linear, dtype=float)
    norm = np.linalg.norm(gravity)
    return np.array([0.0, 0.0, 1.0]) if norm == 0.0 else -gravity / norm


def camera_pose(
    points: np.ndarray, up: np.ndarray, plane: np.ndarray | None, fov: float
) -> tuple[np.ndarray, np.ndarray, float]:
    """Where a camera with vertical field of view ``fov`` [rad] sees all ``points`` (n, 3).

    Looks across the plane of a planar analysis (normal ``plane``), from the side
    that puts the plane's first axis to the right, a little from above; in 3D
    obliquely from the front left. The scene is drawn a little left of centre
    (the controls are on the right). Returns ``(position, target, radius)`` [m].
    """
    low, high = points.min(axis=0), points.max(axis=0)
    target = 0.5 * (low + high)
    radius = max(0.5 * float(np.linalg.norm(high - low)), 0.05)
    if plane is not None:
        across = np.asarray(plane, dtype=float)
        if np.cross(across, up).sum() < 0.0:
            across = -across
        direction = -across + 0.35 * up
    else:
        side = np.cross(up, [1.0, 0.0, 0.0] if abs(up[0]) < 0.9 else [0.0, 1.0, 0.0])
        side /= np.linalg.norm(side)
        front = np.cross(side, up)
        direction = 1.0 * front - 1.3 * side + 0.9 * up
    direction = direction / np.linalg.norm(direction)
    distance = 1.15 * radius / np.sin(0.5 * fov)
    right = np.cross(-direction, up)
    right /= np.linalg.norm(right)
    target = target + 0.45 * radius * right  # the scene left of the control panel
    return target + distance * direction, target, radius


def turn_z_to(directions: np.ndarray) -> np.ndarray:
    """Quaternions (w, x, y, z) turning +z onto each unit direction, shape (n, 4)."""
    z = np.array([0.0, 0.0, 1.0])
    return np.array(
        [pin.Quaternion.FromTwoVectors(z, np.asarray(d, dtype=float)).coeffs()[[3, 0, 1, 2]]
         for d in np.asarray(directions).reshape(-1, 3)]
    )


def cone_mesh(mu: float, length: float, sides: int = 32) -> tuple[np.ndarray, np.ndarray]:
    """An open friction cone: apex at the origin, axis +z, generators of ``length`` [m].

    Half-angle atan(μ). Returns vertices (sides + 1, 3) and triangles (sides, 3).
    """
    height = length / np.sqrt(1.0 + mu**2)
    angles = 2.0 * np.pi * np.arange(sides) / sides
    ring = np.column_stack(
        [mu * height * np.cos(angles), mu * height * np.sin(angles), np.full(sides, height)]
    )
    vertices = np.vstack([np.zeros(3), ring])
    faces = np.array([[0, 1 + i, 1 + (i + 1) % sides] for i in range(sides)])
    return vertices.astype(np.float32), faces


def slab_pose(slab: Slab, centre: np.ndarray, thickness: float) -> tuple[np.ndarray, np.ndarray]:
    """Position and quaternion (w, x, y, z) of a slab whose top face lies on ``slab``'s plane,
    under the foot of ``centre`` [m]."""
    normal = slab.normal
    foot = centre - (normal @ centre - slab.offset) * normal
    return foot - 0.5 * thickness * normal, turn_z_to(normal)[0]
