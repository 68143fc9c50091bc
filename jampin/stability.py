"""First-order stability of a planned contact mode (the paper's §3, docs/theory.md §3).

Three conditions, checked in order:

1. Kinematics, eq. (1): ``A v = 0`` with ``A_I`` square and invertible, so the
   plan's position-controlled velocities ``v_II`` fix ``v_I = −A_I⁻¹ A_II v_II``.
2. Statics, eq. (2): ``τ + Φ c = g`` with ``Φ_I`` invertible, so the contact
   intensities are ``c = Φ_I⁻¹ (g_I − τ_I)`` and ``τ_II = g_II − Φ_II c``.
3. Rolling contacts strictly inside their friction cones and sliding contacts
   compressive.

Rows of ``A`` and columns of ``Φ`` are ordered by contact; a rolling contact
has the normal then its tangent directions (2 in 3D, 1 in a planar analysis),
a sliding contact one entry.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .contact import Mode
from .exceptions import InputError, NoSlipError, PlanarSystemError
from .inputs import numeric_array
from .kinematics import SKEW, ContactKinematics, as_slice
from .patch import TRANSVERSE, face_cones

PLANES = {"xy": (0.0, 0.0, 1.0), "yz": (1.0, 0.0, 0.0), "zx": (0.0, 1.0, 0.0)}


@dataclass(frozen=True)
class StabilityFailure:
    """Which first-order stability condition failed, and where.

    Attributes:
        condition: 1 (kinematics), 2 (statics) or 3 (friction cones).
        where: the contacts or coordinates at fault, by name.
        detail: one readable sentence.
    """

    condition: int
    where: tuple[str, ...]
    detail: str


def plane_normal(plane: str | Sequence[float] | None) -> np.ndarray | None:
    """The world unit normal of the plane of a planar analysis, or None for 3D.

    ``plane`` is "xy", "yz", "zx" or a unit vector normal to the plane of motion.
    """
    if plane is None:
        return None
    if isinstance(plane, str):
        if plane not in PLANES:
            raise InputError("plane", f"{plane!r} is not one of {sorted(PLANES)} or a unit vector")
        return np.array(PLANES[plane])
    normal = numeric_array(plane, "plane", "a unit vector of shape (3,)")
    if normal.shape != (3,) or not np.all(np.isfinite(normal)):
        raise InputError("plane", f"expected a unit vector of shape (3,), got {plane!r}")
    if abs(np.linalg.norm(normal) - 1.0) > 1e-6:
        raise InputError("plane", f"normal {normal.tolist()} is not unit length")
    return normal / np.linalg.norm(normal)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross products ``a × b`` over the last axis (size 3), broadcasting, as ``[a]× b``."""
    skew = (a @ SKEW).reshape(a.shape[:-1] + (3, 3))
    return (skew @ b[..., None])[..., 0]


def tangent_bases(normals: np.ndarray, plane: np.ndarray | None) -> np.ndarray:
    """Unit tangent directions of a stack of normals, shape (..., r, 3), r = 1 (plane) or 2.

    In a plane the tangent is ``plane × n``; in 3D ``t₁`` is ``n`` crossed with
    the world axis least aligned with ``n`` and ``t₂ = n × t₁``.
    """
    if plane is not None:
        return cross(np.broadcast_to(plane, normals.shape), normals)[..., None, :]
    axis = _identity(3)[np.argmin(np.abs(normals), axis=-1)]
    t1 = cross(normals, axis)
    t1 /= np.sqrt((t1 * t1).sum(axis=-1, keepdims=True))
    return np.stack([t1, cross(normals, t1)], axis=-2)


def tangent_basis(normal: np.ndarray, plane: np.ndarray | None) -> np.ndarray:
    """Unit tangent directions at a contact, shape (3, 2) in 3D or (3, 1) in a plane.

    The one-contact view of :func:`tangent_bases`.
    """
    return tangent_bases(np.asarray(normal, dtype=float), plane).T


def rows_per_contact(mode: Mode, planar: bool) -> int:
    """Number of constraint rows (and intensities) a contact contributes."""
    if mode is Mode.SLIDING:
        return 1
    return 2 if planar else 3


def intensity_labels(names: Sequence[str], modes: Sequence[Mode], planar: bool) -> tuple[str, ...]:
    """Labels of the applicable intensities c_A, in contact order."""
    tangents = ("t",) if planar else ("t1", "t2")
    labels: list[str] = []
    for name, mode in zip(names, modes):
        labels += [f"{name}:n"] if mode is Mode.SLIDING else [f"{name}:{d}" for d in ("n", *tangents)]
    return tuple(labels)


@dataclass(frozen=True)
class ContactLayout:
    """Index arrays fixing, once per analyzer, where each contact's rows go.

    Every contact declares its rows, intensities, Φ columns, conversion columns
    and condition-3 test in one vocabulary, over its points (a point contact has
    one, a face its vertices):

    * a rolling point: rows and Φ columns ``Dᵀn, Dᵀt…``; a cone test;
    * a sliding point: a face with one vertex;
    * a sliding face (:mod:`jampin.face_contact`): rows ``nᵀD_j`` and Φ columns
      ``D_jᵀ(n − μ s)`` at its d + 1 basis vertices; its patch's edge test;
    * a rolling face: the 6 rows (3 in a plane) of :meth:`jampin.patch.Patch.row_terms`,
      Φ columns along them; its wrench strictly inside the contact wrench cone.

    Every sliding point (face vertices included) has a y and a z column. Rows of
    ``A`` (and columns of ``Φ``) are ordered by point.

    Attributes:
        modes: planned mode per point, length k.
        mu: friction coefficients per point, shape (k,).
        planar: True for a planar analysis (1 tangent per rolling contact).
        row_contact: point of each row, shape (m,).
        row_kind: 0 for a normal row, 1 or 2 for the first or second tangent, shape (m,).
        sliding: indices of the sliding points, shape (k_s,).
        normal_row: row of each point's normal intensity (−1 for a face vertex
            outside its basis), shape (k,).
        rolling: indices of the rolling points, shape (k_r,).
        tangent_rows: rows of the rolling points' tangential intensities, shape (k_r, r).
        patches: the faces, as ``(first point, first row, patch)``.
        single: points that are point contacts (not face vertices), shape (k_p,).
        edge_rows: rows whose Φ column is the cone edge ``n − μ s``, shape (e,).
        edge_pick: the positions of those rows' points in ``sliding``.
        transverse: rows along ``n × (p_b − p_a)`` (a rolling face's torsion row), as
            ``(row, point a, point b)``.
    """

    modes: tuple[Mode, ...]
    mu: np.ndarray
    planar: bool
    row_contact: np.ndarray
    row_kind: np.ndarray
    sliding: np.ndarray
    normal_row: np.ndarray
    rolling: np.ndarray
    tangent_rows: np.ndarray
    patches: tuple = ()
    single: np.ndarray | None = None
    edge_rows: np.ndarray | None = None
    edge_pick: slice | np.ndarray | None = None
    transverse: tuple = ()

    @classmethod
    def build(
        cls, modes: Sequence[Mode], mu: np.ndarray, planar: bool, patches: Sequence = ()
    ) -> ContactLayout:
        """Lay out the rows of ``modes`` (with friction ``mu``, shape (k,)).

        ``patches``: ``(first point, patch)`` of each face among the points.
        """
        owner = {first + i: (first, patch) for first, patch in patches for i in range(patch.points)}
        row_contact, row_kind, tangent_rows, starts, transverse = [], [], [], {}, []
        normal_row = [-1] * len(modes)
        for k, mode in enumerate(modes):
            if k in owner:
                first, patch = owner[k]
                if any(modes[first + i] is not patch.mode for i in range(patch.points)):
                    raise InputError("contacts", f"the vertices of face {patch.name!r} must all be {patch.mode.value}")
                if k != first:
                    continue
                starts[first] = len(row_contact)
                for vertex, kind in patch.row_terms(planar):
                    if kind == TRANSVERSE:
                        transverse.append((len(row_contact), first + patch.basis[0], first + vertex))
                    elif patch.mode is Mode.SLIDING:
                        normal_row[first + vertex] = len(row_contact)
                    row_contact.append(first + vertex)
                    row_kind.append(0 if kind == TRANSVERSE else kind)
                continue
            normal_row[k] = len(row_contact)
            count = rows_per_contact(mode, planar)
            if mode is not Mode.SLIDING:
                tangent_rows.append(list(range(len(row_contact) + 1, len(row_contact) + count)))
            row_contact += [k] * count
            row_kind += list(range(count))
        tangents = 1 if planar else 2
        sliding = np.array([k for k, m in enumerate(modes) if m is Mode.SLIDING], dtype=int)
        normal_row = np.array(normal_row, dtype=int)
        edge_pick = np.flatnonzero(normal_row[sliding] >= 0)
        return cls(
            tuple(modes),
            np.asarray(mu, dtype=float),
            planar,
            np.array(row_contact, dtype=int),
            np.array(row_kind, dtype=int),
            sliding,
            normal_row,
            np.array([k for k, m in enumerate(modes) if m is not Mode.SLIDING and k not in owner], dtype=int),
            np.array(tangent_rows, dtype=int).reshape(-1, tangents),
            tuple((first, starts[first], patch) for first, patch in patches),
            np.array([k for k in range(len(modes)) if k not in owner], dtype=int),
            normal_row[sliding[edge_pick]],
            as_slice(edge_pick) if len(edge_pick) else edge_pick,
            tuple(transverse),
        )

    @property
    def rows(self) -> int:
        """Number of constraint rows m."""
        return len(self.row_contact)

    @cached_property
    def normal_only(self) -> bool:
        """True when every row is along its point's normal (no rolling contact)."""
        return not (self.row_kind.any() or self.transverse)

    @cached_property
    def row_take(self) -> slice | np.ndarray:
        """``row_contact`` as a slice where it is a contiguous range (a view, not a copy)."""
        return as_slice(self.row_contact)

    @cached_property
    def normal_take(self) -> slice | np.ndarray:
        """``normal_row`` as a slice where it is a contiguous range (every contact sliding)."""
        return as_slice(self.normal_row)

    @cached_property
    def sliding_take(self) -> slice | np.ndarray:
        """``sliding`` as a slice where it is a contiguous range."""
        return as_slice(self.sliding)

    @cached_property
    def wrench_columns(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For :func:`stacked_wrenches`: μ of the sliding points, the cone-edge rows, column points."""
        extra = 1 if self.planar else 2
        contacts = np.concatenate([self.row_contact, *([self.sliding] * extra)]) if len(self.sliding) else self.row_contact
        edge_rows = self.normal_row[self.sliding] if self.edge_rows is None else self.edge_rows
        return self.mu[self.sliding], edge_rows, contacts

    @property
    def columns(self) -> int:
        """Number of conversion columns Φʸᶻ: n_y + n_z."""
        return len(self.sliding) * (1 if self.planar else 2)

    def intensity_labels(self, names: Sequence[str]) -> tuple[str, ...]:
        """Labels of the reported intensities, in row order (``names`` per point)."""
        if not self.patches:
            return intensity_labels(names, self.modes, self.planar)
        carried = np.flatnonzero(self.normal_row >= 0)
        labels = list(intensity_labels([names[k] for k in carried], [self.modes[k] for k in carried], self.planar))
        for _, row, patch in self.patches:
            labels[row : row + patch.rows] = [f"{patch.name}:{suffix}" for suffix in patch.suffixes]
        return tuple(labels)

    def reported(self, intensities: np.ndarray, faces: Sequence = ()) -> np.ndarray:
        """Intensities as reported, (B, m): a face's ``c_j`` become ``[N, N·a, N·b]``.

        ``faces``: :func:`jampin.patch.all_face_states` at these configurations.
        """
        if not self.patches:
            return intensities
        out = intensities.copy()
        for (_, row, patch), state in zip(self.patches, faces):
            part = slice(row, row + patch.rows)
            out[:, part] = (state.report @ intensities[:, part, None])[..., 0]
        return out


def row_vectors(
    normals: np.ndarray, layout: ContactLayout, plane: np.ndarray | None, points: np.ndarray | None = None
) -> np.ndarray:
    """The unit row directions ``[n, t₁, t₂]`` of every row, shape (B, m, 3).

    A rolling face's torsion row is along ``n × (p_b − p_a)``, from ``points`` (B, k, 3).
    """
    if layout.normal_only:
        return normals[:, layout.row_take]
    candidates = np.concatenate([normals[..., None, :], tangent_bases(normals, plane)], axis=-2)
    directions = candidates[:, layout.row_contact, layout.row_kind]
    for row, a, b in layout.transverse:
        across = cross(normals[:, b], points[:, b] - points[:, a])
        directions[:, row] = across / np.sqrt((across * across).sum(axis=-1, keepdims=True))
    return directions


def stacked_constraints(
    jacobians: np.ndarray, row_directions: np.ndarray, layout: ContactLayout
) -> np.ndarray:
    """The constraint matrices A of eq. (1) of a stack, shape (B, m, nv): rows ``uᵀ D``."""
    return (row_directions[:, :, None, :] @ jacobians[:, layout.row_take])[:, :, 0]


def stacked_planar_violations(
    normals: np.ndarray, jacobians: np.ndarray, plane: np.ndarray
) -> np.ndarray:
    """Per configuration and contact: True where the normal or the motion leaves the plane, (B, k)."""
    along = plane @ jacobians
    out = np.sqrt((along * along).sum(axis=-1))
    size = np.sqrt((jacobians * jacobians).sum(axis=(-2, -1)))
    return (np.abs(normals @ plane) > 1e-9) | (out > 1e-9 * np.maximum(size, 1e-300))


def planar_error(name: str, plane: np.ndarray) -> PlanarSystemError:
    """The error of a planar analysis whose contact ``name`` leaves the plane."""
    return PlanarSystemError(
        f"contact {name!r} is not planar: its normal or its relative motion has a "
        f"component along the plane normal {plane.tolist()}; analyse in 3D (plane=None)",
        plane,
    )


def detect_planar(kinematics: ContactKinematics) -> np.ndarray | None:
    """A world direction that every contact's normal and motion is orthogonal to, if any."""
    stacked = np.hstack(list(kinematics.jacobians))
    left, singular, _ = np.linalg.svd(stacked)
    if singular[0] == 0.0 or singular[-1] > 1e-10 * singular[0]:
        return None
    direction = left[:, -1]
    if np.max(np.abs(kinematics.normals @ direction)) > 1e-9:
        return None
    return direction


def constraint_matrix(
    kinematics: ContactKinematics, modes: Sequence[Mode], plane: np.ndarray | None
) -> np.ndarray:
    """The kinematic constraint matrix A of eq. (1), shape (m, nv).

    Rows: ``Bᵀ D`` with ``B = [n, tangents]`` for a rolling contact (the
    relative velocity vanishes), ``nᵀ D`` for a sliding one (no separation).
    """
    layout = ContactLayout.build(modes, np.zeros(len(modes)), plane is not None)
    row_directions = row_vectors(kinematics.normals[None], layout, plane)
    return stacked_constraints(kinematics.jacobians[None], row_directions, layout)[0]


def equilibration(
    matrices: np.ndarray, coordinate_scale: np.ndarray | None = None, coordinates: str = "columns"
) -> tuple[np.ndarray, np.ndarray]:
    """Row and column scales ``(R, C)`` that make ``R⁻¹ M C⁻¹`` unit-free, for a stack.

    Without ``coordinate_scale``: rows, then columns, to unit 2-norm. With it
    (shape (B, n), the size of each velocity coordinate's effect at the contacts,
    e.g. ``max_k ‖D_k[:, j]‖``), the coordinate side (``"columns"`` for ``A_I``,
    ``"rows"`` for ``Φ_I``) is divided by that natural scale and only the other
    side is normalized, so a coordinate whose entries are rounding noise stays
    noise instead of being scaled up to look healthy.

    Returns:
        ``R`` shape (B, n) and ``C`` shape (B, n); zeros where a row or column is zero.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return _equilibration(matrices, coordinate_scale, coordinates)


def _equilibration(
    matrices: np.ndarray, coordinate_scale: np.ndarray | None, coordinates: str
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`equilibration` without its ``np.errstate`` (the caller has one)."""
    if coordinate_scale is not None and coordinates == "columns":
        cols = coordinate_scale
        rows = np.sqrt(_finite_square_sum(matrices / cols[..., None, :], -1))
    elif coordinate_scale is not None:
        rows = coordinate_scale
        cols = np.sqrt(_finite_square_sum(matrices / rows[..., :, None], -2))
    else:
        rows = np.sqrt((matrices * matrices).sum(axis=-1))
        cols = np.sqrt(_finite_square_sum(matrices / rows[..., :, None], -2))
    return rows, cols


def _finite_square_sum(ratios: np.ndarray, axis: int) -> np.ndarray:
    """``np.nan_to_num(ratios ** 2).sum(axis)``, without ``nan_to_num`` where nothing needs it.

    The squares are nonnegative, so a NaN or infinite square makes its sum
    non-finite; where every sum is finite, ``nan_to_num`` would change nothing.
    """
    squares = ratios**2
    total = squares.sum(axis=axis)
    if np.isfinite(total).all():
        return total
    return np.nan_to_num(squares).sum(axis=axis)


def equilibrated_condition(
    matrix: np.ndarray, coordinate_scale: np.ndarray | None = None, coordinates: str = "columns"
) -> float:
    """2-norm condition number of ``R⁻¹ M C⁻¹`` (see :func:`equilibration`).

    The scaling makes the figure independent of the units of rows and columns
    (lengths, angles, forces); a zero row or column gives ``inf``.
    """
    if matrix.size == 0:
        return np.inf
    scale = None if coordinate_scale is None else coordinate_scale[None]
    rows, cols = equilibration(matrix[None], scale, coordinates)
    if not (rows.all() and cols.all()):
        return np.inf
    return float(np.linalg.cond(matrix / rows[0][:, None] / cols[0][None, :]))


def condition_screen(matrices: np.ndarray, threshold: float) -> tuple[np.ndarray, np.ndarray]:
    """Which square matrices of a stack are singular by :func:`equilibrated_condition`.

    See :func:`equilibrated_solve`, which does the same while solving.

    Args:
        matrices: shape (B, n, n).
        threshold: the singular-condition tolerance.

    Returns:
        ``(condition, singular)``, shapes (B,).
    """
    _, condition, singular = equilibrated_solve(matrices, np.zeros(matrices.shape[:2] + (0,)), threshold)
    return condition, singular


def equilibrated_solve(
    matrices: np.ndarray,
    rhs: np.ndarray,
    threshold: float,
    coordinate_scale: np.ndarray | None = None,
    coordinates: str = "columns",
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Solve ``M x = b`` for a stack and decide which ``M`` are singular, with one LU each.

    Decides ``κ₂ > threshold`` exactly as :func:`equilibrated_condition` would,
    without an SVD where a cheap bound settles it. One batched LU solve of
    ``M [x | Y] = [b | I]`` gives the solution (the same LAPACK arithmetic as
    ``np.linalg.solve(M, b)``) and ``Y = M⁻¹``. With the scales of
    :func:`equilibration`, ``Â = R⁻¹ M C⁻¹`` and ``Â⁻¹ = C Y R``, so
    ``κ₁ = ‖Â‖₁‖Â⁻¹‖₁`` costs no SVD, and ``κ₁/n ≤ κ₂ ≤ n·κ₁`` for n × n
    matrices. Where ``2n·κ₁ ≤ threshold`` the matrix is regular; elsewhere (near
    or past the threshold, or exactly singular) the SVD-based ``κ₂`` decides.

    Args:
        matrices: shape (B, n, n).
        rhs: right-hand sides, shape (B, n, r).
        threshold: the singular-condition tolerance.
        coordinate_scale, coordinates: see :func:`equilibration`.

    Returns:
        ``(x, condition, singular)``: solutions (B, n, r) (meaningless where
        singular), the equilibrated condition number (``κ₂`` where it was
        computed, else the 1-norm ``κ₁``), and the decision, shapes (B,).
    """
    count, n = matrices.shape[0], matrices.shape[-1]
    if n == 0:
        return rhs.copy(), np.full(count, np.inf), np.ones(count, dtype=bool)
    width = rhs.shape[-1]
    augmented = np.empty((count, n, width + n))
    augmented[..., :width] = rhs
    augmented[..., width:] = _identity(n)
    with np.errstate(divide="ignore", invalid="ignore"):  # as equilibration() (zero rows or columns)
        rows, cols = _equilibration(matrices, coordinate_scale, coordinates)
        scaled = matrices / rows[..., :, None] / cols[..., None, :]
    # A finite Â has no zero row or column and comes from a finite M: all usable.
    usable = None if np.isfinite(scaled).all() else (
        rows.all(axis=-1) & cols.all(axis=-1) & np.isfinite(matrices).all(axis=(-2, -1))
    )
    if usable is None or usable.all():  # the usual case: no zero row or column
        factored = matrices
    else:
        safe_rows = np.where(usable[:, None], rows, 1.0)
        safe_cols = np.where(usable[:, None], cols, 1.0)
        scaled = np.where(usable[:, None, None], matrices / safe_rows[..., :, None] / safe_cols[..., None, :], _identity(n))
        factored = np.where(usable[:, None, None], matrices, _identity(n))
    try:
        solved = np.linalg.solve(factored, augmented)
    except np.linalg.LinAlgError:
        solved = np.empty_like(augmented)
        for i in range(count):
            try:
                solved[i] = np.linalg.solve(factored[i], augmented[i])
            except np.linalg.LinAlgError:
                solved[i] = np.inf
    with np.errstate(invalid="ignore", over="ignore"):
        inverse = np.abs(solved[..., width:]) * cols[..., :, None] * rows[..., None, :]
        condition = np.abs(scaled).sum(axis=-2).max(axis=-1) * inverse.sum(axis=-2).max(axis=-1)
    unsure = ~(condition <= threshold / (2.0 * n))
    if usable is not None:
        condition[~usable] = np.inf
        unsure &= usable
    if unsure.any():
        for i in np.flatnonzero(unsure):
            scale = None if coordinate_scale is None else coordinate_scale[i]
            condition[i] = equilibrated_condition(matrices[i], scale, coordinates)
    return solved[..., :width], condition, condition > threshold


_IDENTITIES: dict[int, np.ndarray] = {}


def _identity(n: int) -> np.ndarray:
    if n not in _IDENTITIES:
        _IDENTITIES[n] = np.eye(n)
        _IDENTITIES[n].flags.writeable = False
    return _IDENTITIES[n]


def _guarded(operation, *arrays):
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return operation(*arrays)


def stacked_slip(
    jacobians: np.ndarray,
    normals: np.ndarray,
    velocity: np.ndarray,
    layout: ContactLayout,
    slip_tolerance: float,
    column_norms: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Sliding directions of a stack and where a sliding contact fails to slip.

    ``s`` is the tangential part of ``D v``, normalized. A sliding contact whose
    tangential speed is below ``slip_tolerance`` times the plan's speed scale
    does not slip. The scale is the largest over all contacts of
    ``Σ_j ‖D[:, j]‖ |v_j|``: one scale for the whole plan, so that a contact that
    only rounding noise moves is not taken for a sliding one.

    Args:
        column_norms: ``‖D[:, j]‖`` per contact and coordinate, (B, k, nv), if
            the caller has them (computed here otherwise).

    Returns:
        ``(directions (B, k, 3), stuck (B, k_s) bool, speed (B, k_s), scale (B, k_s))``;
        zero direction rows for rolling contacts.
    """
    count, k = normals.shape[:2]
    sliding = layout.sliding_take
    if len(layout.sliding) == 0:
        empty = np.zeros((count, 0))
        return np.zeros((count, k, 3)), empty.astype(bool), empty, empty
    jac = jacobians[:, sliding]
    normal = normals[:, sliding]
    relative = (jac @ velocity[:, None, :, None])[..., 0]
    tangential = relative - normal * (normal * relative).sum(axis=-1, keepdims=True)
    speed = np.sqrt((tangential * tangential).sum(axis=-1))
    if column_norms is None:
        column_norms = np.sqrt((jacobians * jacobians).sum(axis=-2))
    every = (column_norms @ np.abs(velocity)[:, :, None])[..., 0]
    scale = np.empty_like(speed)
    scale[...] = every.max(axis=1, keepdims=True)
    stuck = (speed <= slip_tolerance * scale) | (speed == 0.0)
    if len(layout.sliding) == k:  # every contact slides: no zero rows to keep
        result = _guarded(np.divide, tangential, speed[..., None]) if stuck.any() else tangential / speed[..., None]
        return result, stuck, speed, scale
    result = np.zeros((count, k, 3))
    if stuck.any():
        result[:, sliding] = _guarded(np.divide, tangential, speed[..., None])
    else:
        result[:, sliding] = tangential / speed[..., None]
    return result, stuck, speed, scale


def sliding_directions(
    kinematics: ContactKinematics,
    velocity: np.ndarray,
    modes: Sequence[Mode],
    names: Sequence[str],
    slip_tolerance: float,
) -> np.ndarray:
    """Unit sliding directions s of B relative to A, shape (k, 3); zero rows for rolling.

    The one-configuration view of :func:`stacked_slip`; a sliding contact that
    does not slip raises :class:`NoSlipError`.
    """
    layout = ContactLayout.build(modes, np.zeros(len(modes)), False)
    result, stuck, speed, scale = stacked_slip(
        kinematics.jacobians[None], kinematics.normals[None], velocity[None], layout, slip_tolerance
    )
    if stuck.any():
        first = int(np.argmax(stuck[0]))
        raise NoSlipError(names[layout.sliding[first]], float(speed[0, first]), float(scale[0, first]))
    return result[0]


def stacked_wrenches(
    jacobians: np.ndarray,
    row_directions: np.ndarray,
    normals: np.ndarray,
    slip: np.ndarray,
    layout: ContactLayout,
    difference: bool = False,
) -> np.ndarray:
    """``[Φ | Φʸᶻ]`` of a stack, shape (B, nv, m + n_y + n_z) (eqs. 2 and 9).

    Columns of Φ: ``Dᵀ u`` for a rolling contact's row directions u,
    ``Dᵀ(n − μ s)`` for a sliding one (the force on the cone edge that opposes
    sliding). Then Φʸᶻ: all ``Dᵀ s⊥`` with ``s⊥ = n × s`` (3D only), then all
    ``Dᵀ(n + μ s)``.

    With ``difference=True`` the z columns are ``Dᵀ(2μ s)`` instead, the
    difference between the two cone edges. Since the edge ``Dᵀ(n − μ s)`` is a
    column of Φ, ``Φ_II Φ_I⁻¹`` maps its group-I part exactly onto its group-II
    part, so both choices give the same jamming matrix in exact arithmetic; the
    difference form avoids the cancellation (μ = 0 gives an exactly zero column).
    """
    vectors = row_directions
    contacts = layout.row_take
    if len(layout.sliding):
        sliding = layout.sliding_take
        mu, edge_rows, contacts = layout.wrench_columns
        normal, s = normals[:, sliding], slip[:, sliding]
        friction = mu[None, :, None] * s
        vectors = row_directions.copy()
        edges = normal - friction
        vectors[:, edge_rows] = edges if layout.edge_pick is None else edges[:, layout.edge_pick]
        inward = 2.0 * friction if difference else normal + friction
        extra = [inward] if layout.planar else [cross(normal, s), inward]
        vectors = np.concatenate([vectors, *extra], axis=1)
    return (vectors[:, :, None, :] @ jacobians[:, contacts])[:, :, 0].transpose(0, 2, 1)


def wrench_matrix(
    kinematics: ContactKinematics,
    modes: Sequence[Mode],
    mu: np.ndarray,
    directions: np.ndarray,
    plane: np.ndarray | None,
) -> np.ndarray:
    """The applicable wrench matrix Φ of eq. (2), shape (nv, m).

    Columns: ``Dᵀn, Dᵀt…`` for a rolling contact; ``Dᵀ(n − μ s)`` for a sliding
    one (the force on the cone edge that opposes sliding).
    """
    layout = ContactLayout.build(modes, mu, plane is not None)
    row_directions = row_vectors(kinematics.normals[None], layout, plane)
    stacked = stacked_wrenches(
        kinematics.jacobians[None], row_directions, kinematics.normals[None], directions[None], layout
    )
    return stacked[0, :, : layout.rows]


def stacked_cones(
    intensities: np.ndarray, layout: ContactLayout, tolerance: float, faces: Sequence = ()
) -> tuple[np.ndarray, np.ndarray]:
    """Condition 3 over a stack: ``(pulls, outside)``, each (B, k) bool.

    ``pulls``: the normal intensity is ``≤ tolerance · max|c|``; ``outside``: a
    rolling contact's ``‖c_t‖ ≥ μ c_n − tolerance · max|c|`` (not strictly inside
    its cone), or a face's centre of pressure not strictly inside its patch
    (some edge's ``N·h_e(CoP)/w_e ≤ tolerance · max|c|``). A face's entries sit
    at its first vertex (``faces``: :func:`jampin.patch.all_face_states`); a rolling
    face's wrench must be strictly inside its contact wrench cone (:mod:`jampin.wrench_cone`).
    The margin makes a force on the boundary up to rounding fail, and a NaN
    intensity fails both tests.
    """
    margin = tolerance * np.abs(intensities).max(axis=-1, initial=0.0)
    if layout.patches:
        return face_cones(intensities, layout, margin, faces)
    normal = intensities[:, layout.normal_take]
    with np.errstate(invalid="ignore", over="ignore"):  # NaN-safe: a NaN never passes a test
        pulls = ~(normal > margin[:, None])
        outside = np.zeros_like(pulls)
        if len(layout.rolling):
            tangential = intensities[:, layout.tangent_rows]
            size = np.sqrt((tangential * tangential).sum(axis=-1))
            bound = layout.mu[layout.rolling] * normal[:, layout.rolling] - margin[:, None]
            outside[:, layout.rolling] = ~pulls[:, layout.rolling] & ~(size < bound)
    return pulls, outside
