"""Polygons of collision shapes and link meshes, clipped to the cube a 3D picture shows.

Coal primitives (boxes, cylinders, spheres, convex hulls, half-spaces) become
planar polygons; a mesh (``coal.BVHModel``, e.g. a link of the Panda) becomes
its triangles, loaded with trimesh from the geometry object's ``meshPath`` at
its ``meshScale``. :func:`clip_polygon` and :func:`clip_segment` cut them to a
:class:`Focus` cube. Used by :mod:`jampin.plots.scene_plots`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import coal
import numpy as np
import pinocchio as pin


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


def shape_faces(
    shape: coal.CollisionGeometry,
    placement: pin.SE3,
    focus: Focus,
    mesh: tuple[str, tuple[float, float, float]] | None = None,
) -> list[np.ndarray]:
    """World polygons [m] of a coal shape at ``placement``, each shape (n, 3).

    ``mesh`` is the geometry object's ``(meshPath, meshScale)``: a mesh shape
    (``coal.BVHModel``) is drawn as the triangles of that file, or of the BVH
    itself if the file cannot be read; other shapes unknown here give [].
    """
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
    elif isinstance(shape, coal.BVHModelBase):
        local = list(mesh_triangles(*mesh) if mesh and mesh[0] else bvh_triangles(shape))
    else:
        return []
    return [face @ rotation.T + translation for face in local]


@lru_cache(maxsize=64)
def mesh_triangles(path: str, scale: tuple[float, float, float]) -> np.ndarray:
    """Triangles of the mesh file at ``path`` (STL, OBJ, ... via trimesh) times ``scale``,
    in the mesh's frame [m], shape (T, 3, 3); empty if the file cannot be read."""
    import trimesh

    try:
        mesh = trimesh.load_mesh(path, force="mesh")
    except (OSError, ValueError, KeyError, ImportError):
        return np.zeros((0, 3, 3))
    return np.asarray(mesh.vertices, dtype=float)[np.asarray(mesh.faces)] * np.asarray(scale)


def bvh_triangles(shape: coal.BVHModelBase) -> np.ndarray:
    """Triangles of a coal mesh in its frame [m], shape (T, 3, 3)."""
    vertices = np.asarray(shape.vertices(), dtype=float)
    corners = [shape.tri_indices(i) for i in range(shape.num_tris)]
    return vertices[np.array([[c[0], c[1], c[2]] for c in corners], dtype=int).reshape(-1, 3)]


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
