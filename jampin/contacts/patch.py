"""Patches: the faces among the contact points, as the contact layout sees them.

A face contact's vertices are points of its source; a :class:`Patch` says which
of them carry its rows (the basis vertices) and how its condition 3 and its
reported intensities follow from the located vertices (docs/theory.md §8).
A sliding face has d + 1 rows ``nᵀD_j`` and intensities ``c_j`` (the normal
forces at the basis vertices of the barycentric split of the pressure); a
rolling face (d = 2 in 3D, an edge in a planar analysis) has the rows of the
full relative twist, 6 (3 in a plane), and its condition 3 is the contact
wrench strictly inside the contact wrench cone (:mod:`jampin.analysis.wrench_cone`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from jampin.contacts.contact import BoundContacts, Mode
from jampin.contacts.face_polygon import default_basis, patch_frame
from jampin.exceptions import ContactError, InputError

#: A simplex whose volume is below this fraction of its size to the power d is flat.
FLAT = 1e-9

TRANSVERSE = 3  # row kind of a rolling face's torsion row: along n × (p_b − p_a)


@dataclass(frozen=True)
class Patch:
    """How the points of one source form a planar patch (the bound form of a face).

    The patch's edge test and reported moments are computed from the located
    vertices at each configuration (:func:`face_state`), so a patch found by
    coal may change shape along a path; its vertex count and basis may not.

    Attributes:
        name: the face contact's name.
        points: number of vertices k (the source's points, in order).
        basis: local indices of the d + 1 basis vertices carrying the rows.
        suffixes: labels of the reported intensities (``"n"``, ``"m1"``, ``"m2"``).
        start: index of the first vertex among the points of its source.
        mode: the face's planned mode (sliding or rolling).
        axis: the two local vertices whose edge gives the patch axis e₁ (from the
            first to the second): vertex 0 and its hull neighbour of lower index
            for a :class:`jampin.FaceContact` (:func:`jampin.contacts.face_polygon.patch_frame`),
            (0, 1) for coal's patches.
    """

    name: str
    points: int
    basis: tuple[int, ...]
    suffixes: tuple[str, ...] = ("n", "m1", "m2")
    start: int = 0
    mode: Mode = Mode.SLIDING
    axis: tuple[int, int] = (0, 1)

    @property
    def rows(self) -> int:
        """Constraint rows and intensities: d + 1 sliding; 6 rolling (3 for an edge in a plane)."""
        if self.mode is Mode.SLIDING:
            return len(self.basis)
        return 6 if len(self.basis) == 3 else 3

    def row_terms(self, planar: bool) -> tuple[tuple[int, int], ...]:
        """The face's rows as ``(basis vertex, direction)``: 0 = n, 1, 2 = t₁, t₂, TRANSVERSE.

        Sliding: ``nᵀD_j`` at each basis vertex. Rolling: the relative velocity at
        the first basis vertex (n, t₁, t₂; n, t in a plane), the normal velocity at
        the others (the tilts), and in 3D the velocity at the second along
        ``n × (r_b − r_a)`` (the turn about n): 6 independent rows (3 in a plane).
        """
        if self.mode is Mode.SLIDING:
            return tuple((j, 0) for j in self.basis)
        first, *others = self.basis
        if planar:
            return ((first, 0), (first, 1), (others[0], 0))
        if len(others) < 2:
            raise ContactError(
                self.name,
                "is a rolling edge: in 3D it leaves the turn about the edge free; give a polygon "
                "(3 or more vertices) or analyse in a plane",
            )
        return ((first, 0), (first, 1), (first, 2), (others[0], 0), (others[1], 0), (others[0], TRANSVERSE))


def build_patch(
    name: str,
    vertices: np.ndarray,
    tolerance: float,
    basis: Sequence[int] | None = None,
    mode: Mode = Mode.SLIDING,
) -> Patch:
    """Validate a face's vertices (in B's frame, [m], shape (k, 3), any order) and lay out its patch.

    The vertices keep their indices (``basis`` is in those indices); only the
    patch axis e₁ follows the hull order (:func:`jampin.contacts.face_polygon.patch_frame`).
    """
    coordinates, _, d, ring = patch_frame(vertices, name, tolerance)
    k, axis = len(vertices), (int(ring[0]), int(ring[1]))
    if basis is None:
        chosen = default_basis(coordinates)
    else:
        chosen = tuple(sorted(int(i) for i in basis))
        if len(chosen) != d + 1 or len(set(chosen)) != d + 1 or not all(0 <= i < k for i in chosen):
            raise ContactError(
                name, f"basis {list(basis)} must be {d + 1} distinct vertex indices in 0..{k - 1}"
            )
    simplex = np.hstack([np.ones((d + 1, 1)), coordinates[list(chosen)]])
    if abs(np.linalg.det(simplex)) <= FLAT * np.abs(coordinates).max() ** d:
        raise ContactError(name, f"basis vertices {list(chosen)} are affinely dependent")
    if mode is Mode.SLIDING:
        return Patch(name, k, chosen, ("n", "m1", "m2")[: d + 1], axis=axis)
    suffixes = ("n", "t", "m") if d == 1 else ("n", "t1", "t2", "m1", "m2", "mn")
    return Patch(name, k, chosen, suffixes, mode=Mode.ROLLING, axis=axis)


@dataclass(frozen=True)
class FaceState:
    """A face at a stack of B configurations, from its located vertices.

    Attributes:
        origin: the vertex mean [m], world, shape (B, 3).
        axes: the patch axes e₁ (along the edge :attr:`Patch.axis`) and, for a polygon,
            e₂ = n × e₁, world, shape (B, d, 3).
        coordinates: the vertices in those axes about the origin [m], (B, k, d).
        report: reported intensities = ``report @ c``, shape (B, R, R): a sliding
            face's ``[N; N·a; N·b]`` from its basis forces; a rolling face's wrench
            about the origin ``[F·n; F·e₁; F·e₂; M·e₁; M·e₂; M·n]`` (planar edge:
            ``[F·n; F·e₁; M]``, M the moment of the normal forces along e₁).
        edges: a sliding face's ``h_e(r_j) / w_e`` per edge e and basis vertex j,
            (B, E, d + 1), so ``edges @ c = N·h_e(CoP) / w_e`` [N] (``h_e`` the inward
            distance to edge e, ``w_e`` the patch's width across it); None if rolling.
    """

    origin: np.ndarray
    axes: np.ndarray
    coordinates: np.ndarray
    report: np.ndarray
    edges: np.ndarray | None


def face_state(
    patch: Patch,
    points: np.ndarray,
    normals: np.ndarray,
    directions: np.ndarray | None = None,
    row_points: np.ndarray | None = None,
) -> FaceState:
    """The face's :class:`FaceState` from its world vertices (B, k, 3) and normal (B, 3).

    A rolling face also needs its rows' unit directions and points, (B, R, 3) each.
    """
    d = len(patch.basis) - 1
    origin = points.mean(axis=1)
    centred = points - origin[:, None]
    first = points[:, patch.axis[1]] - points[:, patch.axis[0]]
    e1 = first / np.linalg.norm(first, axis=-1, keepdims=True)
    axes = e1[:, None] if d == 1 else np.stack([e1, np.cross(normals, e1)], axis=1)
    coordinates = centred @ axes.transpose(0, 2, 1)  # (B, k, d)
    if patch.mode is Mode.ROLLING:
        lever = np.cross(row_points - origin[:, None], directions)  # moment of a unit force per row
        if d == 1:
            frame = [(directions, normals), (directions, e1), (lever, np.cross(e1, normals))]
        else:
            frame = [(directions, normals), (directions, e1), (directions, axes[:, 1]),
                     (lever, e1), (lever, axes[:, 1]), (lever, normals)]
        report = np.stack([(vectors * axis[:, None]).sum(axis=-1) for vectors, axis in frame], axis=1)
        return FaceState(origin, axes, coordinates, report, None)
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
    return FaceState(origin, axes, coordinates, report, distance[:, :, basis])


def face_of(layout, point: int) -> str | None:
    """The name of the face whose vertex ``point`` is, or None for a point contact."""
    for first, _, patch in layout.patches:
        if first <= point < first + patch.points:
            return patch.name
    return None


def spin_error(name: str, spread: float, speed: float) -> ContactError:
    """The error for a sliding face that turns about its normal under the plan."""
    return ContactError(
        name,
        f"this sliding face turns about its normal under the plan (the tangential velocities of its "
        f"vertices differ by {spread:.3g} m/s at a slip speed of {speed:.3g} m/s); friction is then "
        "not linear in the pressure, so the face cannot be analysed as sliding: change the plan or "
        "the roles so that the face translates",
    )


def patch_failure(patch: Patch, reported: np.ndarray, mu: float) -> str:
    """Condition 3 of a face in words, from its reported intensities."""
    total = float(reported[0])
    if total <= 0.0:
        return f"{patch.name} pulls (total normal intensity {total:.6g} N)"
    if patch.mode is Mode.ROLLING:
        tangential = float(np.linalg.norm(reported[1 : 3 if patch.rows == 6 else 2]))
        return (
            f"{patch.name}: the contact wrench is not strictly inside the contact wrench cone "
            f"(N = {total:.6g} N, |F_t| = {tangential:.6g} N, mu N = {mu * total:.6g} N; "
            "the face would slip, turn or tip)"
        )
    where = ", ".join(f"{v / total:.6g}" for v in reported[1:])
    return (
        f"{patch.name}: the centre of pressure leaves the patch (it is at ({where}) m in the patch axes, "
        f"N = {total:.6g} N): the face would tip about an edge"
    )


def placed_patches(bound: Sequence[BoundContacts]) -> tuple[tuple[int, Patch], ...]:
    """``(first point, patch)`` of every face among the bound contacts' points."""
    placed, start = [], 0
    for contacts in bound:
        placed += [(start + patch.start, patch) for patch in contacts.patches]
        start += len(contacts)
    return tuple(placed)


def refuse_faces(bound: Sequence[BoundContacts], what: str) -> None:
    """Refuse face contacts in a computation that models every contact as a point."""
    faces = [patch.name for contacts in bound for patch in contacts.patches]
    if faces:
        raise InputError("contacts", f"{what} handles point contacts only; face contacts {faces} are not supported there yet")


def refuse_planar_polygons(layout) -> None:
    """A planar analysis sees a face as an edge: refuse a polygon, naming it."""
    for _, _, patch in layout.patches:
        if len(patch.basis) > 2:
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
    :func:`jampin.analysis.constraints.stacked_slip`).

    Args:
        slip: unit sliding directions, (B, k, 3); speed, scale: (B, k_s) as from
            :func:`jampin.analysis.constraints.stacked_slip`.
    """
    position = {int(p): i for i, p in enumerate(layout.sliding)}
    found: dict[int, ContactError] = {}
    for first, _, patch in layout.patches:
        if patch.mode is not Mode.SLIDING:
            continue
        columns = [position[first + i] for i in range(patch.points)]
        velocity = slip[:, first : first + patch.points] * speed[:, columns, None]
        spread = np.sqrt(((velocity - velocity[:, :1]) ** 2).sum(axis=-1)).max(axis=-1)
        for j in np.flatnonzero(spread > tolerance * scale[:, columns[0]]):
            found.setdefault(int(j), spin_error(patch.name, float(spread[j]), float(speed[j, columns[0]])))
    return found


def all_face_states(
    layout, points: np.ndarray, normals: np.ndarray, directions: np.ndarray
) -> list[FaceState]:
    """:func:`face_state` of every face of ``layout``.

    Args:
        points, normals: of every point, (B, k, 3).
        directions: every row's unit direction (:func:`jampin.analysis.constraints.row_vectors`), (B, m, 3).
    """
    states = []
    for first, row, patch in layout.patches:
        rows = slice(row, row + patch.rows)
        states.append(face_state(
            patch, points[:, first : first + patch.points], normals[:, first],
            directions[:, rows], points[:, layout.row_contact[rows]],
        ))
    return states


def centres_of_pressure(layout, reported: np.ndarray, states: Sequence[FaceState]) -> np.ndarray:
    """World centres of pressure of the faces [m], (B, faces, 3), from the reported intensities.

    Sliding: the origin plus the first moments over N along the axes. Rolling:
    ``origin + n × M / N`` (the point about which the normal forces have no
    moment). NaN where the face carries no load.
    """
    centres = np.empty((len(reported), len(layout.patches), 3))
    with np.errstate(divide="ignore", invalid="ignore"):
        for f, ((_, row, patch), state) in enumerate(zip(layout.patches, states)):
            part = reported[:, row : row + patch.rows]
            total = part[:, :1]
            if patch.mode is Mode.SLIDING:
                offset = ((part[:, 1:] / total)[..., None] * state.axes).sum(axis=1)
            elif patch.rows == 3:  # planar edge: the moment of the normal forces along e₁
                offset = (part[:, 2:3] / total) * state.axes[:, 0]
            else:  # n × (M₁ e₁ + M₂ e₂) = M₁ e₂ − M₂ e₁
                offset = (part[:, 3:4] * state.axes[:, 1] - part[:, 4:5] * state.axes[:, 0]) / total
            centres[:, f] = state.origin + offset
    return centres
