"""Pictures of 3D scenes (matplotlib mplot3d, Agg backend, PNG files; nothing is shown).

* :func:`draw_scene_3d`: one configuration of a 3D :class:`~jampin.plan.plan_point.PlanScene`:
  the collision geometry near the contacts (boxes, cylinders, convex prisms,
  spheres, half-spaces and link meshes of a ``pin.GeometryModel`` at their
  ``oMg`` placements; :mod:`jampin.plots.shapes3d`), a skeleton through the joint
  origins only for links without geometry, the contact
  points, their normals (the force on body B), friction cones and sliding
  directions (B relative to A), with the verdict in the title.
  The geometry is the caller's, or else the scene's own (``scene.geometry``;
  the bundled 3D scenes have one, and
  :func:`jampin.scenes.pictures.write_3d_scene_images` draws a picture of each).

The view is zoomed on the contacts: everything is clipped to a cube around
them, drawn with equal axis scaling.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from jampin.exceptions import InputError
from jampin.geometry.geometry_contacts import check_geometry_joints
from jampin.plan.plan_point import PlanScene
from jampin.plots.contacts3d import draw_contacts
from jampin.plots.plan_plots import _pyplot, save_png
from jampin.plots.shapes3d import Focus, clip_polygon, clip_segment, pad_polygons, shape_faces

WORKPIECE_COLOURS = ("#f4a259", "#8e7cc3", "#5fb49c", "#e06c75")
ROBOT_COLOUR = "#a6bddb"
WORLD_COLOUR = "#bdbdbd"
ROOT_JOINTS = ("JointModelFreeFlyer", "JointModelPlanar")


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
            indices of that model). None: ``scene.geometry(scene)`` if the
            scene has that function (the bundled 3D scenes do); a scene
            without geometry is drawn as its skeleton and contacts only.
            Meshes are drawn as their triangles (the files at the objects'
            ``meshPath``, loaded with trimesh).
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
    if geometry is None and scene.geometry is not None:
        geometry = scene.geometry(scene)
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
    drawn = set() if geometry is None else draw_geometry(ax, model, data, geometry, focus, axes, cut)
    draw_skeleton(ax, model, data, focus, axes, drawn)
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
) -> set[int]:
    """Draw every shape and mesh of ``geometry`` that reaches into the focus cube, clipped to it.

    Returns the joints that carry geometry (their links need no skeleton).

    ``focus`` is in display coordinates ``axes @ world`` (see :func:`display_axes`);
    ``cut`` in world coordinates. Colours: grey the world, orange, purple, ...
    the workpieces (bodies on free-flyer or planar joints), blue the robots. All faces go
    into one collection, so mplot3d sorts them by depth together. ``cut``
    ``(n, d)`` keeps of the world's objects only the part with ``n·x ≤ d``
    (a cutaway that opens a hole's wall towards the camera). Faces are shaded by
    their angle to a light above the camera, so that meshes read as solids.
    """
    from matplotlib.colors import to_rgba
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    geometry_data = pin.GeometryData(geometry)
    pin.updateGeometryPlacements(model, data, geometry, geometry_data)
    workpieces = [j for j in range(1, model.njoints) if model.joints[j].shortname() in ROOT_JOINTS]
    planes = focus.planes()
    world_focus = Focus(axes.T @ focus.centre, focus.half)
    faces, colours, edges, carriers = [], [], [], set()
    light = light_direction(ax)
    for index, obj in enumerate(geometry.geometryObjects):
        joint = obj.parentJoint
        bounds = (
            planes
            if cut is None or joint != 0
            else [*planes, (axes @ np.asarray(cut[0], float), float(cut[1]))]
        )
        mesh = (obj.meshPath, tuple(float(x) for x in obj.meshScale))
        shape_polygons = [
            face @ axes.T
            for face in shape_faces(obj.geometry, geometry_data.oMg[index], world_focus, mesh)
        ]
        clipped = [clip_polygon(face, bounds) for face in shape_polygons]
        clipped = [face for face in clipped if len(face) >= 3]
        if not clipped:
            continue
        carriers.add(joint)
        colour = np.array(to_rgba(body_colour(joint, workpieces), 0.4 if joint == 0 else 0.6))
        curved = isinstance(obj.geometry, (coal.Sphere, coal.Cylinder)) or len(shape_polygons) > 30
        faces += clipped
        colours += [np.r_[colour[:3] * shade(face, light), colour[3]] for face in clipped]
        edges += [(0, 0, 0, 0) if curved else to_rgba("0.3", 0.8)] * len(clipped)
    if faces:
        ax.add_collection3d(
            Poly3DCollection(
                pad_polygons(faces), facecolors=colours, edgecolors=edges, linewidths=0.5, zorder=1
            ),
            autolim=False,  # the limits are the focus cube's
        )
    return carriers


def light_direction(ax) -> np.ndarray:
    """Unit vector towards a light above and behind the camera, display coordinates."""
    elevation, azimuth = np.radians(ax.elev + 25.0), np.radians(ax.azim - 20.0)
    return np.array([np.cos(elevation) * np.cos(azimuth), np.cos(elevation) * np.sin(azimuth),
                     np.sin(elevation)])


def shade(face: np.ndarray, light: np.ndarray) -> float:
    """Brightness factor in [0.55, 1] of a planar polygon lit from ``light`` (either side)."""
    normal = np.cross(face[1] - face[0], face[2] - face[0])
    size = np.linalg.norm(normal)
    return 0.55 + 0.45 * (abs(normal @ light) / size if size > 0.0 else 1.0)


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


# --- skeleton --------------------------------------------------------------------------------


def skeleton_segments(
    model: pin.Model, data: pin.Data, drawn: set[int] = frozenset()
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Links without drawn geometry as segments [m]: parent joint origin → joint origin,
    and joint → body frames.

    Free-flyer and planar joints (workpieces), non-revolute joints on the world
    (e.g. a prismatic pusher, whose origin moves) and the joints in ``drawn``
    (their shapes or meshes are drawn) get no segment.
    """
    segments = []
    skipped = {0}
    for j in range(1, model.njoints):
        kind = model.joints[j].shortname()
        parent = model.parents[j]
        revolute = kind.startswith("JointModelR") or "Revolute" in kind  # RX, RY, RZ, RUB*, ...
        if kind in ROOT_JOINTS or (parent == 0 and not revolute) or j in drawn:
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


def draw_skeleton(
    ax, model: pin.Model, data: pin.Data, focus: Focus, axes: np.ndarray, drawn: set[int] = frozenset()
) -> None:
    """Draw the links without geometry as a skeleton in display coordinates ``axes @ world``,
    clipped to the focus cube."""
    first = True
    for a, b in skeleton_segments(model, data, drawn):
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
            label="links without geometry (joint origins)" if first else None,
        )
        first = False
