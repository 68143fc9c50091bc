"""Pictures of 3D scenes (matplotlib mplot3d, Agg backend, PNG files; nothing is shown).

* :func:`draw_scene_3d`: one configuration of a 3D :class:`~jampin.scenes.PlanScene`:
  the collision geometry near the contacts (boxes, cylinders, convex prisms,
  spheres, half-spaces of a ``pin.GeometryModel`` at their ``oMg`` placements),
  a skeleton through the joint origins for the rest of the robot, the contact
  points, their normals (the force on body B), friction cones and sliding
  directions (B relative to A), with the verdict in the title.
* :func:`bundled_geometry`: the collision geometry of the bundled 3D scenes.
* :func:`write_3d_scene_images`: one picture per bundled 3D scene.

The view is zoomed on the contacts: everything is clipped to a cube around
them, drawn with equal axis scaling.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from .contact import Mode
from .exceptions import InputError
from .geometry import check_geometry_joints
from .plots import _pyplot, save_png
from .scenes.scene import PlanScene

WORKPIECE_COLOURS = ("#f4a259", "#8e7cc3", "#5fb49c", "#e06c75")
ROBOT_COLOUR = "#a6bddb"
WORLD_COLOUR = "#bdbdbd"
ROOT_JOINTS = ("JointModelFreeFlyer", "JointModelPlanar")


@dataclass(frozen=True)
class Focus:
    """The cube the picture shows: centre [m], shape (3,), and half side [m]."""

    centre: np.ndarray
    half: float

    def planes(self) -> list[tuple[np.ndarray, float]]:
        """The six faces as ``(n, d)`` with the inside ``n·x ≤ d``."""
        planes = []
        for axis in range(3):
            n = np.zeros(3)
            n[axis] = 1.0
            planes.append((n, self.centre[axis] + self.half))
            planes.append((-n, -(self.centre[axis] - self.half)))
        return planes


def draw_scene_3d(
    scene: PlanScene,
    s: float,
    path: str | Path,
    geometry: pin.GeometryModel | None = None,
    view: tuple[float, float] = (20.0, -60.0),
    half: float | None = None,
    labels: bool = True,
    title: str | None = None,
    cut: tuple[Sequence[float], float] | None = None,
) -> Path:
    """Draw a 3D scene at plan parameter ``s``; write a 700 × 560 px PNG.

    Args:
        scene: the scene; its ``plan(s).q`` is drawn and ``analyze(s)`` gives
            the verdict and the sliding directions.
        s: plan parameter, in the unit of ``scene.parameter``.
        path: PNG file to write.
        geometry: collision geometry of ``scene.analyzer.model`` (joint
            indices of that model). None: :func:`bundled_geometry` for the
            bundled scenes; a scene it does not know is drawn as its skeleton
            and contacts only. Meshes are not drawn (the skeleton stands for them).
        view: camera ``(elevation, azimuth)`` [deg].
        half: half side of the cube shown [m] (default: from the spread of the
            contact points).
        labels: write the contact names next to the points.
        title: first title line (default: scene name and parameter value).
        cut: ``(n, d)``: draw of the world's fixed objects only the part with
            ``n·x ≤ d`` [m] (a cutaway, e.g. to look into a hole).

    Returns:
        The path written.

    Raises:
        InputError: ``geometry`` does not belong to the scene's model.
    """
    plt = _pyplot()
    path = Path(path)
    model = scene.analyzer.model
    geometry = bundled_geometry(scene) if geometry is None else geometry
    if geometry is not None:
        check_geometry_joints(model, geometry)
    q = np.asarray(scene.plan(s).q, dtype=float)
    result = scene.analyze(s)
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    axes, names = display_axes(model)
    points, normals = (values @ axes.T for values in contact_frames(scene, data))
    slides = None if result.sliding_directions is None else result.sliding_directions @ axes.T
    focus = contact_focus(points, half)
    fig = plt.figure(figsize=(7.0, 5.6))
    ax = fig.add_subplot(projection="3d", computed_zorder=False)  # contacts stay on top
    if geometry is not None:
        draw_geometry(ax, model, data, geometry, focus, axes, cut)
    draw_skeleton(ax, model, data, focus, axes)
    draw_contacts(ax, scene, points, normals, slides, focus, labels)
    set_cube(ax, focus, view, names)
    heading = title or f"{scene.name} at {scene.parameter.split(' [')[0]} = {s:.4g}"
    ax.set_title(f"{heading}\nverdict: {result.verdict.value}", fontsize=11)
    fig.legend(loc="lower center", ncol=2, fontsize=8, frameon=False)
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.1, top=0.9)
    save_png(plt, fig, path, colors=256, fast=True)
    return path


def contact_frames(scene: PlanScene, data: pin.Data) -> tuple[np.ndarray, np.ndarray]:
    """World contact points [m] and unit normals (force on B), each shape (k, 3)."""
    points, normals = [], []
    for bound in scene.analyzer.bound_contacts:
        located_points, located_normals = bound.locate(data)
        points += list(located_points)
        normals += list(located_normals)
    return np.array(points).reshape(-1, 3), np.array(normals).reshape(-1, 3)


def contact_focus(points: np.ndarray, half: float | None = None) -> Focus:
    """The cube around the contact points: centred on their bounding box.

    Its half side is ``half`` if given, else 0.7 × the largest spread of the
    points (at least 1 cm).
    """
    if len(points) == 0:
        raise InputError("scene", "has no contact points to draw")
    low, high = points.min(axis=0), points.max(axis=0)
    if half is None:
        half = max(0.7 * float(np.max(high - low)), 0.01)
    elif not half > 0.0:
        raise InputError("half", f"must be > 0 [m], got {half!r}")
    return Focus(0.5 * (low + high), float(half))


def set_cube(ax, focus: Focus, view: tuple[float, float], names: Sequence[str] = "xyz") -> None:
    """Equal scaling on the focus cube, the world axes' ``names`` in [m], the camera at ``view``."""
    for axis, setter in enumerate((ax.set_xlim, ax.set_ylim, ax.set_zlim)):
        setter(focus.centre[axis] - focus.half, focus.centre[axis] + focus.half)
    ax.set_box_aspect((1.0, 1.0, 1.0))
    ax.view_init(elev=view[0], azim=view[1])
    ax.set_xlabel(f"{names[0]} [m]", fontsize=8)
    ax.set_ylabel(f"{names[1]} [m]", fontsize=8)
    ax.zaxis.set_rotate_label(False)
    ax.set_zlabel(f"{names[2]} [m]", fontsize=8, rotation=90)
    ax.tick_params(labelsize=7)


# --- geometry -------------------------------------------------------------------------------


def draw_geometry(
    ax,
    model: pin.Model,
    data: pin.Data,
    geometry: pin.GeometryModel,
    focus: Focus,
    axes: np.ndarray,
    cut: tuple[Sequence[float], float] | None = None,
) -> None:
    """Draw every primitive of ``geometry`` that reaches into the focus cube, clipped to it.

    ``focus`` is in display coordinates ``axes @ world`` (see :func:`display_axes`);
    ``cut`` in world coordinates. Colours: grey the world, orange, purple, ...
    the workpieces (bodies on free-flyer or planar joints), blue the robots. All faces go
    into one collection, so mplot3d sorts them by depth together. ``cut``
    ``(n, d)`` keeps of the world's objects only the part with ``n·x ≤ d``
    (a cutaway that opens a hole's wall towards the camera).
    """
    from matplotlib.colors import to_rgba
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    geometry_data = pin.GeometryData(geometry)
    pin.updateGeometryPlacements(model, data, geometry, geometry_data)
    workpieces = [j for j in range(1, model.njoints) if model.joints[j].shortname() in ROOT_JOINTS]
    planes = focus.planes()
    world_focus = Focus(axes.T @ focus.centre, focus.half)
    faces, colours, edges = [], [], []
    for index, obj in enumerate(geometry.geometryObjects):
        joint = obj.parentJoint
        bounds = (
            planes
            if cut is None or joint != 0
            else [*planes, (axes @ np.asarray(cut[0], float), float(cut[1]))]
        )
        shape_polygons = [
            face @ axes.T
            for face in shape_faces(obj.geometry, geometry_data.oMg[index], world_focus)
        ]
        clipped = [clip_polygon(face, bounds) for face in shape_polygons]
        clipped = [face for face in clipped if len(face) >= 3]
        if not clipped:
            continue
        colour = body_colour(joint, workpieces)
        curved = isinstance(obj.geometry, (coal.Sphere, coal.Cylinder)) or len(shape_polygons) > 30
        faces += clipped
        colours += [to_rgba(colour, 0.4 if joint == 0 else 0.6)] * len(clipped)
        edges += [(0, 0, 0, 0) if curved else to_rgba("0.3", 0.8)] * len(clipped)
    if faces:
        ax.add_collection3d(
            Poly3DCollection(
                pad_polygons(faces), facecolors=colours, edgecolors=edges, linewidths=0.5, zorder=1
            ),
            autolim=False,  # the limits are the focus cube's
        )


def pad_polygons(polygons: Sequence[np.ndarray]) -> np.ndarray:
    """Polygons as one array, shape (p, n, 3), each padded by repeating its last vertex.

    matplotlib 3.11 pads ragged polygon lists itself with uninitialised values
    that reached its autoscaling and projection (overflow, NaN limits).
    """
    count = max(len(polygon) for polygon in polygons)
    return np.array(
        [
            np.vstack([polygon, np.repeat(polygon[-1:], count - len(polygon), axis=0)])
            for polygon in polygons
        ]
    )


def body_colour(joint: int, workpieces: Sequence[int]) -> str:
    """Face colour of a body: the world, a workpiece (one colour each) or a robot link."""
    if joint == 0:
        return WORLD_COLOUR
    if joint in workpieces:
        return WORKPIECE_COLOURS[list(workpieces).index(joint) % len(WORKPIECE_COLOURS)]
    return ROBOT_COLOUR


def display_axes(model: pin.Model) -> tuple[np.ndarray, tuple[str, str, str]]:
    """The world axes drawn as the picture's (x, y, z), so that "up" (−gravity) is drawn up.

    A rotation (a cyclic permutation of the axes, turned by π if needed) that
    maps the world axis most aligned with ``−model.gravity`` to the vertical
    axis; the identity without gravity or with gravity along −z.

    Returns:
        ``(P, names)``: P, shape (3, 3), maps world to display coordinates;
        names of the world axes drawn along display x, y, z.
    """
    gravity = np.asarray(model.gravity.linear, dtype=float)
    up = 2 if not np.any(gravity) else int(np.argmax(np.abs(gravity)))
    order = [(up + 1) % 3, (up + 2) % 3, up]
    axes = np.eye(3)[order]
    names = ["xyz"[i] for i in order]
    if np.any(gravity) and gravity[up] > 0.0:  # up is −axis: turn by π about display y
        axes[[0, 2]] *= -1.0
        names[0], names[2] = f"-{names[0]}", f"-{names[2]}"
    return axes, tuple(names)


def shape_faces(
    shape: coal.CollisionGeometry, placement: pin.SE3, focus: Focus
) -> list[np.ndarray]:
    """World polygons [m] of a coal shape at ``placement``, each shape (n, 3); [] for meshes."""
    rotation, translation = placement.rotation, placement.translation
    if isinstance(shape, coal.Halfspace):
        return [
            halfspace_patch(
                rotation @ shape.n, shape.d + shape.n @ (rotation.T @ translation), focus
            )
        ]
    if isinstance(shape, coal.Box):
        local = box_faces(np.asarray(shape.halfSide))
    elif isinstance(shape, coal.Cylinder):
        local = cylinder_faces(shape.radius, shape.halfLength)
    elif isinstance(shape, coal.Sphere):
        local = sphere_faces(shape.radius)
    elif isinstance(shape, coal.ConvexBase):
        local = convex_faces(np.array([shape.point(i) for i in range(shape.num_points)]))
    else:  # meshes and other shapes: the skeleton stands for them
        return []
    return [face @ rotation.T + translation for face in local]


def box_faces(half: np.ndarray) -> list[np.ndarray]:
    """The six faces of a centred box with half sides ``half`` [m]."""
    faces = []
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        for side in (-1.0, 1.0):
            square = []
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                corner = np.zeros(3)
                corner[axis], corner[u], corner[v] = side * half[axis], a * half[u], b * half[v]
                square.append(corner)
            faces.append(np.array(square))
    return faces


def cylinder_faces(radius: float, half_length: float, sides: int = 32) -> list[np.ndarray]:
    """Side quads and the two caps of a centred cylinder, axis z."""
    angles = 2.0 * np.pi * np.arange(sides + 1) / sides
    ring = np.column_stack([radius * np.cos(angles), radius * np.sin(angles), np.zeros(sides + 1)])
    bottom, top = ring - [0, 0, half_length], ring + [0, 0, half_length]
    quads = [np.array([bottom[i], bottom[i + 1], top[i + 1], top[i]]) for i in range(sides)]
    return quads + [bottom[:-1], top[:-1]]


def sphere_faces(radius: float, meridians: int = 16, parallels: int = 10) -> list[np.ndarray]:
    """Latitude–longitude quads of a centred sphere."""
    theta = np.linspace(0.0, np.pi, parallels + 1)
    phi = np.linspace(0.0, 2.0 * np.pi, meridians + 1)

    def point(i: int, j: int) -> np.ndarray:
        return radius * np.array(
            [np.sin(theta[i]) * np.cos(phi[j]), np.sin(theta[i]) * np.sin(phi[j]), np.cos(theta[i])]
        )

    return [
        np.array([point(i, j), point(i, j + 1), point(i + 1, j + 1), point(i + 1, j)])
        for i in range(parallels)
        for j in range(meridians)
    ]


def convex_faces(vertices: np.ndarray) -> list[np.ndarray]:
    """Triangles of the convex hull of ``vertices`` (shape (n, 3))."""
    from scipy.spatial import ConvexHull

    return [vertices[simplex] for simplex in ConvexHull(vertices).simplices]


def halfspace_patch(normal: np.ndarray, offset: float, focus: Focus) -> np.ndarray:
    """A square on the plane ``normal·x = offset`` covering the focus cube (clipped later)."""
    foot = focus.centre - (normal @ focus.centre - offset) * normal
    u = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    size = 2.0 * focus.half
    return np.array(
        [foot + size * (a * u + b * v) for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    )


def clip_polygon(polygon: np.ndarray, planes: Sequence[tuple[np.ndarray, float]]) -> np.ndarray:
    """The part of a planar convex polygon inside all ``planes`` ``(n, d)``: ``n·x ≤ d``
    (Sutherland–Hodgman), shape (m, 3)."""
    vertices = list(polygon)
    for normal, offset in planes:
        if not vertices:
            break
        kept = []
        for current, following in zip(vertices, vertices[1:] + vertices[:1]):
            a, b = normal @ current - offset, normal @ following - offset
            if a <= 0.0:
                kept.append(current)
            if (a <= 0.0) != (b <= 0.0):
                kept.append(current + (a / (a - b)) * (following - current))
        vertices = kept
    return np.array(vertices).reshape(-1, 3)


def clip_segment(
    a: np.ndarray, b: np.ndarray, focus: Focus
) -> tuple[np.ndarray, np.ndarray] | None:
    """The part of segment ab inside the focus cube, or None (Liang–Barsky)."""
    low, high = 0.0, 1.0
    for normal, offset in focus.planes():
        da, db = normal @ a - offset, normal @ b - offset
        if da > 0.0 and db > 0.0:
            return None
        if da > 0.0:
            low = max(low, da / (da - db))
        elif db > 0.0:
            high = min(high, da / (da - db))
    if low > high:
        return None
    return a + low * (b - a), a + high * (b - a)


# --- skeleton and contacts -------------------------------------------------------------------


def skeleton_segments(model: pin.Model, data: pin.Data) -> list[tuple[np.ndarray, np.ndarray]]:
    """Links as segments [m]: parent joint origin → joint origin, and joint → body frames.

    Free-flyer and planar joints (workpieces) and non-revolute joints on the
    world (e.g. a prismatic pusher, whose origin moves) get no segment from the world.
    """
    segments = []
    skipped = {0}
    for j in range(1, model.njoints):
        kind = model.joints[j].shortname()
        parent = model.parents[j]
        revolute = kind.startswith("JointModelR") or "Revolute" in kind  # RX, RY, RZ, RUB*, ...
        if kind in ROOT_JOINTS or (parent == 0 and not revolute):
            skipped.add(j)
            continue
        segments.append((data.oMi[parent].translation, data.oMi[j].translation))
    for f, frame in enumerate(model.frames):
        if frame.type != pin.FrameType.BODY or frame.parentJoint in skipped:
            continue
        start, end = data.oMi[frame.parentJoint].translation, data.oMf[f].translation
        if np.linalg.norm(end - start) > 1e-6:
            segments.append((start, end))
    return segments


def draw_skeleton(ax, model: pin.Model, data: pin.Data, focus: Focus, axes: np.ndarray) -> None:
    """Draw the skeleton in display coordinates ``axes @ world``, clipped to the focus cube."""
    first = True
    for a, b in skeleton_segments(model, data):
        clipped = clip_segment(axes @ a, axes @ b, focus)
        if clipped is None:
            continue
        line = np.array(clipped)
        ax.plot(
            *line.T,
            color="0.5",
            lw=1.3,
            marker="o",
            ms=2.5,
            zorder=2,
            label="links (joint origins)" if first else None,
        )
        first = False


def draw_contacts(
    ax, scene: PlanScene, points, normals, slides, focus: Focus, labels: bool
) -> None:
    """Contact points, normals (force on B, black), cones (grey), sliding of B (blue).

    Names are written beside each point, away from the centre of the contacts.
    """
    analyzer = scene.analyzer
    length = 0.35 * focus.half
    ax.scatter(*points.T, color="k", s=14, depthshade=False, zorder=5, label="contact point")
    ax.quiver(
        *points.T,
        *normals.T,
        length=length,
        color="k",
        lw=2.0,
        arrow_length_ratio=0.25,
        zorder=4,
        label="normal (force on B)",
    )
    for k, (point, normal) in enumerate(zip(points, normals)):
        draw_cone(ax, point, normal, float(analyzer.mu[k]), length, first=k == 0)
        if labels:
            ax.text(
                *label_position(point, normal, points.mean(axis=0), length),
                analyzer.contact_names[k],
                fontsize=7,
                color="0.1",
                zorder=6,
            )
    if slides is None:
        return
    sliding = [k for k, mode in enumerate(analyzer.modes) if mode is Mode.SLIDING]
    if sliding:
        ax.quiver(
            *points[sliding].T,
            *slides[sliding].T,
            length=length,
            color="#0a58ca",
            lw=2.4,
            arrow_length_ratio=0.3,
            zorder=4,
            label="sliding direction (B relative to A)",
        )


def label_position(
    point: np.ndarray, normal: np.ndarray, centre: np.ndarray, length: float
) -> np.ndarray:
    """Where a contact's name goes: off the point, away from the contacts' centre and the normal."""
    away = point - centre
    away = away - (away @ normal) * normal
    size = np.linalg.norm(away)
    away = away / size if size > 1e-9 else np.zeros(3)
    return point + length * (0.3 * away - 0.25 * normal)


def draw_cone(ax, point, normal, mu: float, length: float, first: bool) -> None:
    """The friction cone's rim at the normal's tip and four of its generators."""
    u = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    scale = length / np.sqrt(1.0 + mu**2)
    angles = np.linspace(0.0, 2.0 * np.pi, 41)
    rim = point + scale * (
        normal + mu * (np.outer(np.cos(angles), u) + np.outer(np.sin(angles), v))
    )
    ax.plot(*rim.T, color="0.55", lw=0.8, zorder=3, label="friction cone" if first else None)
    for i in (0, 10, 20, 30):
        ax.plot(*np.array([point, rim[i]]).T, color="0.55", lw=0.6, zorder=3)


# --- bundled scenes --------------------------------------------------------------------------


def bundled_geometry(scene: PlanScene) -> pin.GeometryModel | None:
    """Collision geometry of a bundled 3D scene, for ``scene.analyzer.model``; None if not bundled.

    * ``panda_push``: the Panda (its fingers are boxes; its links are meshes,
      not drawn), the box, the table half-space (default ``Grasp``);
    * ``panda_peg_in_hole`` (and ``_planar``): the peg prism and the hole's ring of boxes;
    * ``allegro_ball``: the hand's collision boxes and fingertip spheres from the
      URDF and the ball as a sphere on ``ball_joint``;
    * ``stacked_boxes``: the boxes, floor, fence and pusher rods of its URDF.
    """
    model = scene.analyzer.model
    if scene.name == "panda_push":
        from .scenes.panda_push import panda_push_world

        return panda_push_world().geometry
    if scene.name.startswith("panda_peg_in_hole"):
        from .scenes.panda_peg_in_hole import peg_geometry

        return peg_geometry(model)
    if scene.name == "allegro_ball":
        return allegro_geometry(model)
    if scene.name == "stacked_boxes":
        from .robots import name_collisions
        from .scenes.scene import urdf_path

        urdf = urdf_path("stacked_boxes.urdf")
        geometry = pin.buildGeomFromUrdf(model, str(urdf), pin.GeometryType.COLLISION)
        name_collisions(geometry, urdf)  # floor, fence, lower_box, upper_box, pusher_*_rod
        return geometry
    return None


def allegro_geometry(model: pin.Model) -> pin.GeometryModel:
    """The Allegro hand's URDF collision geometry plus the ball (sphere on ``ball_joint``)."""
    from .robots import example_robot_data_share
    from .scenes.allegro_ball import HAND_URDF, allegro_ball_model
    from .scenes.robot_data import example_robot_urdf

    urdf = str(example_robot_urdf(HAND_URDF))
    geometry = pin.buildGeomFromUrdf(
        model, urdf, pin.GeometryType.COLLISION, None, [str(example_robot_data_share())]
    )
    radius = allegro_ball_model()[1]
    ball = pin.GeometryObject(
        "ball", model.getJointId("ball_joint"), pin.SE3.Identity(), coal.Sphere(radius)
    )
    geometry.addGeometryObject(ball)
    return geometry


@dataclass(frozen=True)
class Picture:
    """How a bundled scene is pictured: plan parameter, camera, cube half side [m]."""

    s: float
    view: tuple[float, float]
    half: float | None = None
    labels: bool = True
    cut: tuple[tuple[float, float, float], float] | None = None


PICTURES = {
    "panda_push": Picture(0.05, (16.0, -40.0), 0.065),
    "panda_peg_in_hole": Picture(0.2, (25.0, -70.0), 0.024, cut=((0.0, -1.0, 0.0), 0.0)),
    "allegro_ball": Picture(0.5, (25.0, 35.0), 0.065),
    "stacked_boxes": Picture(0.05, (24.0, -58.0), 0.42, labels=False),
}


def write_3d_scene_images(folder: str | Path, names: Sequence[str] = tuple(PICTURES)) -> list[Path]:
    """Write ``<name>.png`` into ``folder`` for the bundled 3D scenes; returns the paths.

    Args:
        folder: output folder (created).
        names: which of ``panda_push``, ``panda_peg_in_hole``, ``allegro_ball``,
            ``stacked_boxes`` (default: all four).

    Raises:
        InputError: an unknown scene name (the message lists the known ones).
    """
    from . import scenes

    unknown = [name for name in names if name not in PICTURES]
    if unknown:
        raise InputError("names", f"{unknown} are not bundled 3D scenes; known: {list(PICTURES)}")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name in names:
        picture = PICTURES[name]
        scene = getattr(scenes, name)()
        written.append(
            draw_scene_3d(
                scene,
                picture.s,
                folder / f"{name}.png",
                view=picture.view,
                half=picture.half,
                labels=picture.labels,
                cut=picture.cut,
            )
        )
    return written
