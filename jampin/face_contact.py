"""Face contacts: a planar patch of one body sliding flat on a plane of another.

A :class:`FaceContact` is one contact between the convex patch of body B with
vertices ``r_1 … r_k`` (coplanar, in convex order) and a plane of body A whose
unit normal ``n`` is the direction of the force on B (docs/face_contacts.md).
The patch translates on A's plane (it may not turn about ``n``):

* rows of ``A``: ``nᵀ D_j`` at d + 1 affinely independent *basis* vertices
  (d = 2 for a polygon: normal translation and two tilt rates; d = 1 for an
  edge), since ``nᵀ D(r)`` is affine in r;
* intensities: ``c_j`` [N], the normal force at the basis vertex j of the
  equivalent barycentric split of the pressure; the Φ columns are
  ``D_jᵀ(n − μ s)`` and span ``span{D_iᵀ(n − μ s)}`` over all vertices. The
  result reports ``N = Σ c_j`` [N] and the first moments ``N·a``, ``N·b``
  [N·m] of the pressure about the vertex mean, along the patch axes;
* condition 3: ``N > 0`` and the centre of pressure strictly inside the patch,
  ``N·h_e(CoP) = Σ_j c_j h_e(r_j) > 0`` for every edge e (``h_e`` the inward
  distance to the edge's line), an exact linear test;
* conversion columns, one pair per vertex: ``y_i = D_iᵀ(n × s)`` (free sign)
  and ``z_i = D_iᵀ(2 μ s)`` (≥ 0).

A point contact is the same thing with one vertex (d = 0), which is how
:class:`jampin.stability.ContactLayout` treats both.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from .contact import (
    BoundContacts,
    Mode,
    check_bodies,
    check_mu,
    check_tolerance,
    finite_vector,
    parse_mode,
    resolve_body,
    unit_vector,
)
from .exceptions import ContactError


@dataclass(frozen=True)
class Patch:
    """How the points of one source form a planar patch (the bound form of a face).

    The patch's edge test and reported moments are computed from the located
    vertices at each configuration (:func:`face_matrices`), so a patch found by
    coal may change shape along a path; its vertex count and basis may not.

    Attributes:
        name: the face contact's name.
        points: number of vertices k (the source's points, in order).
        basis: local indices of the d + 1 basis vertices carrying the rows.
        suffixes: labels of the reported intensities (``"n"``, ``"m1"``, ``"m2"``).
        start: index of the first vertex among the points of its source.
    """

    name: str
    points: int
    basis: tuple[int, ...]
    suffixes: tuple[str, ...] = ("n", "m1", "m2")
    start: int = 0

    @property
    def rows(self) -> int:
        """Constraint rows and intensities of the face: d + 1."""
        return len(self.basis)


def patch_frame(vertices: np.ndarray, name: str, tolerance: float) -> tuple[np.ndarray, np.ndarray, int]:
    """Vertex coordinates in the patch's own axes, the axes, and the dimension d.

    The first axis runs along the first edge, the second (polygons) completes
    the plane; the origin is the vertex mean.

    Returns:
        ``(coordinates (k, d), axes (d, 3), d)``.

    Raises:
        ContactError: fewer than two vertices, repeated vertices, vertices not
            coplanar within ``tolerance`` [m], three or more collinear vertices
            given as an edge, or a polygon not in convex order.
    """
    k = len(vertices)
    if k < 2:
        raise ContactError(name, f"a face needs at least 2 vertices (an edge) or 3 (a polygon), got {k}")
    centred = vertices - vertices.mean(axis=0)
    _, singular, axes = np.linalg.svd(centred)
    size = singular[0]
    if size == 0.0:
        raise ContactError(name, "all vertices coincide: the face is degenerate")
    spread = np.abs(centred @ axes[2]).max() if k >= 3 else 0.0
    if spread > tolerance:
        raise ContactError(
            name, f"vertices are not coplanar: one is {spread:.3g} m off their plane (tolerance {tolerance:g} m)"
        )
    first = vertices[1] - vertices[0]
    if np.linalg.norm(first) <= 1e-12 * size:
        raise ContactError(name, "vertices 0 and 1 coincide")
    e1 = first / np.linalg.norm(first)
    flat = k >= 3 and singular[1] > 1e-9 * size
    if not flat:
        if k != 2:
            raise ContactError(name, f"the {k} vertices are collinear: give an edge by its two end points")
        return (centred @ e1)[:, None], e1[None], 1
    normal = np.cross(axes[0], axes[1])
    e2 = np.cross(normal, e1)
    coordinates = centred @ np.stack([e1, e2]).T
    edges = np.roll(coordinates, -1, axis=0) - coordinates
    turns = edges[:, 0] * np.roll(edges, -1, axis=0)[:, 1] - edges[:, 1] * np.roll(edges, -1, axis=0)[:, 0]
    scale = size * size
    if not (np.all(turns > 1e-9 * scale) or np.all(turns < -1e-9 * scale)):
        raise ContactError(
            name, "vertices are not in convex order (each consecutive pair must be an edge of a convex polygon, "
            "with no repeated or collinear consecutive vertices)"
        )
    return coordinates, np.stack([e1, e2]), 2


def default_basis(coordinates: np.ndarray) -> tuple[int, ...]:
    """The d + 1 vertices spanning the largest simplex (both ends of an edge)."""
    k, d = coordinates.shape
    if d == 1:
        return (int(np.argmin(coordinates[:, 0])), int(np.argmax(coordinates[:, 0])))
    best, chosen = -1.0, (0, 1, 2)
    for triple in itertools.combinations(range(k), 3):
        a, b, c = coordinates[list(triple)]
        area = abs((b - a)[0] * (c - a)[1] - (b - a)[1] * (c - a)[0])
        if area > best:
            best, chosen = area, triple
    return tuple(sorted(int(i) for i in chosen))


def build_patch(
    name: str, vertices: np.ndarray, tolerance: float, basis: Sequence[int] | None = None
) -> Patch:
    """Validate a face's vertices (in B's frame, [m], shape (k, 3)) and lay out its patch."""
    coordinates, _, d = patch_frame(vertices, name, tolerance)
    k = len(vertices)
    if basis is None:
        chosen = default_basis(coordinates)
    else:
        chosen = tuple(sorted(int(i) for i in basis))
        if len(chosen) != d + 1 or len(set(chosen)) != d + 1 or not all(0 <= i < k for i in chosen):
            raise ContactError(
                name, f"basis {list(basis)} must be {d + 1} distinct vertex indices in 0..{k - 1}"
            )
    simplex = np.hstack([np.ones((d + 1, 1)), coordinates[list(chosen)]])
    if abs(np.linalg.det(simplex)) <= 1e-9 * np.abs(coordinates).max() ** d:
        raise ContactError(name, f"basis vertices {list(chosen)} are affinely dependent")
    return Patch(name, k, chosen, ("n", "m1", "m2")[: d + 1])


def face_matrices(
    patch: Patch, points: np.ndarray, normals: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """A face's edge test and reporting map at a stack of configurations.

    Args:
        points: the face's world vertices [m], shape (B, k, 3).
        normals: its world normal, shape (B, 3).

    Returns:
        ``edges`` (B, E, d + 1): ``h_e(r_j) / w_e`` per edge e and basis vertex j
        (``h_e`` the inward distance to edge e, ``w_e`` the patch's width across
        it), so ``edges @ c = N·h_e(CoP) / w_e`` [N] with c the basis intensities;
        ``report`` (B, d + 1, d + 1): ``[N; N·a; N·b] = report @ c``, a and b the
        CoP's coordinates about the vertex mean along ``e₁`` (the first edge's
        direction) and ``e₂ = n × e₁``.
    """
    d = patch.rows - 1
    centred = points - points.mean(axis=1, keepdims=True)
    first = points[:, 1] - points[:, 0]
    e1 = first / np.linalg.norm(first, axis=-1, keepdims=True)
    axes = e1[:, None] if d == 1 else np.stack([e1, np.cross(normals, e1)], axis=1)
    coordinates = centred @ axes.transpose(0, 2, 1)  # (B, k, d)
    basis = list(patch.basis)
    report = np.concatenate([np.ones((len(points), 1, d + 1)), coordinates[:, basis].transpose(0, 2, 1)], axis=1)
    if d == 1:
        along = coordinates[..., 0] - coordinates[..., 0].min(axis=1, keepdims=True)
        along = along / along.max(axis=1, keepdims=True)
        distance = np.stack([along, 1.0 - along], axis=1)  # beyond each end, towards the other
    else:
        # Convex order by angle about the vertex mean; h_e(r_i) for every edge e and vertex i.
        order = np.argsort(np.arctan2(coordinates[..., 1], coordinates[..., 0]), axis=1)
        ring = np.take_along_axis(coordinates, order[..., None], axis=1)
        ends = np.roll(ring, -1, axis=1) - ring
        inward = np.stack([-ends[..., 1], ends[..., 0]], axis=-1)
        inward /= np.linalg.norm(inward, axis=-1, keepdims=True)
        distance = ((coordinates[:, None, :, :] - ring[:, :, None, :]) * inward[:, :, None, :]).sum(axis=-1)
        distance *= np.sign(distance.sum(axis=-1, keepdims=True))
        distance /= distance.max(axis=-1, keepdims=True)
    return distance[:, :, basis], report


@dataclass(frozen=True)
class FaceContact:
    """A planar patch of one body sliding flat on a plane (face) of another.

    Body A is the face's body and body B the patch's; the normal is the face's
    outward normal (the force on B pushes it out of the face), as for
    :class:`jampin.VertexFaceContact`.

    Attributes:
        name: contact name; its vertices are the points ``"<name>[i]"``.
        vertex_body: frame or joint name of the body carrying the patch (B).
        vertices: patch vertices in that frame [m], shape (k, 3): k ≥ 3 coplanar
            points in convex order (a polygon) or k = 2 (an edge).
        face_body: frame or joint name of the body carrying the face (A).
        face_normal: outward unit normal of the face in that frame, shape (3,).
        face_point: optional point of the face in the face frame [m]; when given,
            every vertex must lie on the face within ``touch_tolerance``.
        mode: ``"sliding"`` (the only mode of a face so far).
        mu: Coulomb friction coefficient, dimensionless, ≥ 0.
        touch_tolerance: allowed distance of a vertex from the face (and from the
            patch's plane) [m].
        basis: optional indices of the d + 1 vertices carrying the rows and Φ
            columns (default: the largest triangle, or the edge's ends); the
            verdict does not depend on it.
    """

    name: str
    vertex_body: str
    vertices: Sequence[Sequence[float]] | np.ndarray
    face_body: str
    face_normal: Sequence[float]
    face_point: Sequence[float] | None = None
    mode: Mode | str = "sliding"
    mu: float = 0.5
    touch_tolerance: float = 1e-6
    basis: Sequence[int] | None = None

    def bind(self, model: pin.Model) -> BoundContacts:
        """Validate the face against ``model``."""
        where = f"contact {self.name!r}"
        face = resolve_body(model, self.face_body, where)
        body = resolve_body(model, self.vertex_body, where)
        check_bodies(self.name, face, body, (self.face_body, self.vertex_body))
        mode = parse_mode(self.mode, self.name)
        if mode is not Mode.SLIDING:
            raise ContactError(
                self.name, "only sliding face contacts are supported; a face that sticks is a rolling "
                "contact whose condition 3 needs the contact wrench cone (not available yet)"
            )
        try:
            local = np.asarray(self.vertices, dtype=float)
        except (TypeError, ValueError):
            raise ContactError(self.name, f"vertices {self.vertices!r} are not a (k, 3) array of numbers") from None
        if local.ndim != 2 or local.shape[1] != 3 or not np.isfinite(local).all():
            raise ContactError(self.name, f"vertices must be a finite (k, 3) array, got shape {local.shape}")
        tolerance = check_tolerance(self.touch_tolerance, self.name)
        patch = build_patch(self.name, local, tolerance, self.basis)  # validates the vertices
        vertices_in_joint = np.array([body.joint_from_frame.act(v) for v in local])
        normal_in_joint = face.joint_from_frame.rotation @ unit_vector(self.face_normal, self.name, "face normal")
        point_in_joint = (
            None
            if self.face_point is None
            else face.joint_from_frame.act(finite_vector(self.face_point, 3, f"{where} face point"))
        )
        name, k = self.name, len(local)

        def locate(data: pin.Data) -> tuple[np.ndarray, np.ndarray]:
            placement = data.oMi[body.joint]
            points = vertices_in_joint @ placement.rotation.T + placement.translation
            face_placement = data.oMi[face.joint]
            normal = face_placement.rotation @ normal_in_joint
            origin = points[0] if point_in_joint is None else face_placement.act(point_in_joint)
            distance = (points - origin) @ normal
            worst = int(np.argmax(np.abs(distance)))
            if abs(distance[worst]) > tolerance:
                raise ContactError(
                    name,
                    f"vertex {worst} is {distance[worst]:.6g} m off the face along its normal at this q "
                    f"(tolerance {tolerance:g} m): the patch does not lie flat on the face",
                )
            return points, np.broadcast_to(normal, (k, 3)).copy()

        return BoundContacts(
            tuple(f"{name}[{i}]" for i in range(k)),
            (face.joint,) * k,
            (body.joint,) * k,
            (mode,) * k,
            np.full(k, check_mu(self.mu, self.name)),
            locate,
            (patch,),
        )


def spin_error(name: str, spread: float, speed: float) -> ContactError:
    """The error for a sliding face that turns about its normal under the plan."""
    return ContactError(
        name,
        f"this sliding face turns about its normal under the plan (the tangential velocities of its "
        f"vertices differ by {spread:.3g} m/s at a slip speed of {speed:.3g} m/s); friction is then "
        "not linear in the pressure, so the face cannot be analysed as sliding: change the plan or "
        "the roles so that the face translates",
    )


def patch_failure(name: str, reported: np.ndarray) -> str:
    """Condition 3 of a face in words, from its reported intensities ``[N, N·a, N·b]``."""
    total = float(reported[0])
    if total <= 0.0:
        return f"{name} pulls (total normal intensity {total:.6g} N)"
    where = ", ".join(f"{v / total:.6g}" for v in reported[1:])
    return (
        f"{name}: the centre of pressure leaves the patch (it is at ({where}) m in the patch axes, "
        f"N = {total:.6g} N): the face would tip about an edge"
    )


def placed_patches(bound: Sequence[BoundContacts]) -> tuple[tuple[int, Patch], ...]:
    """``(first point, patch)`` of every face among the bound contacts' points."""
    placed, start = [], 0
    for contacts in bound:
        placed += [(start + patch.start, patch) for patch in contacts.patches]
        start += len(contacts)
    return tuple(placed)


def refuse_planar_polygons(layout) -> None:
    """A planar analysis sees a face as an edge: refuse a polygon, naming it."""
    for _, _, patch in layout.patches:
        if patch.rows > 2:
            raise ContactError(
                patch.name,
                "is a polygon, but a planar analysis sees a face as an edge in the plane: give the "
                "edge's two end points as vertices, or analyse in 3D (plane=None)",
            )


def spinning_faces(
    layout, slip: np.ndarray, speed: np.ndarray, scale: np.ndarray, tolerance: float
) -> dict[int, ContactError]:
    """Configurations where a sliding face turns about its normal, with the error naming it.

    The vertices' tangential velocities ``s_i·|v_t,i|`` must agree within
    ``tolerance`` times the plan's speed scale (as for slipping, see
    :func:`jampin.stability.stacked_slip`).

    Args:
        slip: unit sliding directions, (B, k, 3); speed, scale: (B, k_s) as from
            :func:`jampin.stability.stacked_slip`.
    """
    position = {int(p): i for i, p in enumerate(layout.sliding)}
    found: dict[int, ContactError] = {}
    for first, _, patch in layout.patches:
        columns = [position[first + i] for i in range(patch.points)]
        velocity = slip[:, first : first + patch.points] * speed[:, columns, None]
        spread = np.sqrt(((velocity - velocity[:, :1]) ** 2).sum(axis=-1)).max(axis=-1)
        for j in np.flatnonzero(spread > tolerance * scale[:, columns[0]]):
            found.setdefault(int(j), spin_error(patch.name, float(spread[j]), float(speed[j, columns[0]])))
    return found


def all_face_matrices(layout, points: np.ndarray, normals: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """:func:`face_matrices` of every face of ``layout``, from points and normals (B, k, 3)."""
    return [
        face_matrices(patch, points[:, first : first + patch.points], normals[:, first])
        for first, _, patch in layout.patches
    ]


def centres_of_pressure(layout, intensities: np.ndarray, points: np.ndarray) -> np.ndarray:
    """World centres of pressure of the faces [m], (B, faces, 3), from the basis intensities.

    ``CoP = Σ_j c_j p_j / Σ_j c_j`` over the basis vertices' world points
    ``points`` (B, k, 3); NaN where the face carries no load.
    """
    centres = np.empty((len(points), len(layout.patches), 3))
    for f, (first, row, patch) in enumerate(layout.patches):
        part = intensities[:, row : row + patch.rows]
        basis = points[:, [first + j for j in patch.basis]]
        with np.errstate(divide="ignore", invalid="ignore"):
            centres[:, f] = (part[..., None] * basis).sum(axis=1) / part.sum(axis=-1, keepdims=True)
    return centres
