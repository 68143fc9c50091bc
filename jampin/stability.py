"""First-order stability of a planned contact mode (the paper's §3, DESIGN.md §3).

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

import numpy as np

from .contact import Mode
from .exceptions import InputError, NoSlipError, PlanarSystemError
from .kinematics import ContactKinematics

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
    normal = np.asarray(plane, dtype=float)
    if normal.shape != (3,) or not np.all(np.isfinite(normal)):
        raise InputError("plane", f"expected a unit vector of shape (3,), got {plane!r}")
    if abs(np.linalg.norm(normal) - 1.0) > 1e-6:
        raise InputError("plane", f"normal {normal.tolist()} is not unit length")
    return normal / np.linalg.norm(normal)


def tangent_basis(normal: np.ndarray, plane: np.ndarray | None) -> np.ndarray:
    """Unit tangent directions at a contact, shape (3, 2) in 3D or (3, 1) in a plane.

    In a plane the tangent is ``plane × n``; in 3D ``t₁`` is ``n`` crossed with
    the world axis least aligned with ``n`` and ``t₂ = n × t₁``.
    """
    if plane is not None:
        return np.cross(plane, normal).reshape(3, 1)
    axis = np.eye(3)[int(np.argmin(np.abs(normal)))]
    t1 = np.cross(normal, axis)
    t1 /= np.linalg.norm(t1)
    return np.column_stack([t1, np.cross(normal, t1)])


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


def check_planar(kinematics: ContactKinematics, names: Sequence[str], plane: np.ndarray) -> None:
    """Refuse a planar analysis of contacts that leave the plane."""
    for name, normal, jacobian in zip(names, kinematics.normals, kinematics.jacobians):
        out_of_plane = np.linalg.norm(plane @ jacobian)
        if abs(plane @ normal) > 1e-9 or out_of_plane > 1e-9 * max(np.linalg.norm(jacobian), 1e-300):
            raise PlanarSystemError(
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
    rows = []
    for mode, normal, jacobian in zip(modes, kinematics.normals, kinematics.jacobians):
        if mode is Mode.SLIDING:
            rows.append(normal @ jacobian)
        else:
            basis = np.column_stack([normal, tangent_basis(normal, plane)])
            rows.extend(basis.T @ jacobian)
    return np.array(rows)


def equilibrated_condition(matrix: np.ndarray) -> float:
    """2-norm condition number after scaling rows, then columns, to unit norm.

    The scaling makes the figure independent of the units of rows and columns
    (lengths, angles, forces); a zero row or column gives ``inf``.
    """
    rows = np.linalg.norm(matrix, axis=1)
    if matrix.size == 0 or np.any(rows == 0.0):
        return np.inf
    scaled = matrix / rows[:, None]
    cols = np.linalg.norm(scaled, axis=0)
    if np.any(cols == 0.0):
        return np.inf
    return float(np.linalg.cond(scaled / cols))


def weakest_entries(matrix: np.ndarray, labels: Sequence[str], side: str) -> tuple[str, ...]:
    """Labels of the largest entries of the (near-)null vector of ``matrix``.

    ``side="right"`` looks at the null space of ``matrix`` (columns), ``"left"``
    at that of its transpose (rows).
    """
    left, _, right_t = np.linalg.svd(matrix)
    vector = np.abs(right_t[-1] if side == "right" else left[:, -1])
    return tuple(labels[i] for i in np.flatnonzero(vector > 0.3 * vector.max()))


def sliding_directions(
    kinematics: ContactKinematics,
    velocity: np.ndarray,
    modes: Sequence[Mode],
    names: Sequence[str],
    slip_tolerance: float,
) -> np.ndarray:
    """Unit sliding directions s of B relative to A, shape (k, 3); zero rows for rolling.

    ``s`` is the tangential part of ``D v``, normalized. A sliding contact whose
    tangential speed is below ``slip_tolerance`` times its speed scale
    ``Σ_j ‖D[:, j]‖ |v_j|`` raises :class:`NoSlipError`.
    """
    directions = np.zeros((len(modes), 3))
    for k, (mode, normal, jacobian) in enumerate(
        zip(modes, kinematics.normals, kinematics.jacobians)
    ):
        if mode is not Mode.SLIDING:
            continue
        relative = jacobian @ velocity
        tangential = relative - normal * (normal @ relative)
        speed = float(np.linalg.norm(tangential))
        scale = float(np.linalg.norm(jacobian, axis=0) @ np.abs(velocity))
        if speed <= slip_tolerance * scale or speed == 0.0:
            raise NoSlipError(names[k], speed, scale)
        directions[k] = tangential / speed
    return directions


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
    columns = []
    for mode, m, normal, s, jacobian in zip(
        modes, mu, kinematics.normals, directions, kinematics.jacobians
    ):
        if mode is Mode.SLIDING:
            columns.append(jacobian.T @ (normal - m * s))
        else:
            basis = np.column_stack([normal, tangent_basis(normal, plane)])
            columns.extend((jacobian.T @ basis).T)
    return np.column_stack(columns)


def cone_failures(
    intensities: np.ndarray,
    modes: Sequence[Mode],
    mu: np.ndarray,
    names: Sequence[str],
    planar: bool,
    tolerance: float,
) -> StabilityFailure | None:
    """Condition 3: rolling forces strictly inside their cones, sliding ones compressive.

    Strictness is enforced with a margin of ``tolerance · max|c|``, so a force
    on the boundary up to rounding counts as failing (the safe side).
    """
    margin = tolerance * float(np.max(np.abs(intensities), initial=0.0))
    bad, details = [], []
    start = 0
    for name, mode, m in zip(names, modes, mu):
        count = rows_per_contact(mode, planar)
        normal_force, tangential = intensities[start], intensities[start + 1 : start + count]
        start += count
        if normal_force <= margin:
            bad.append(name)
            details.append(f"{name} pulls (normal intensity {normal_force:.6g} N)")
        elif mode is Mode.ROLLING and np.linalg.norm(tangential) >= m * normal_force - margin:
            bad.append(name)
            details.append(
                f"{name} is not strictly inside its friction cone "
                f"(|c_t| = {np.linalg.norm(tangential):.6g} N, mu c_n = {m * normal_force:.6g} N)"
            )
    if not bad:
        return None
    return StabilityFailure(3, tuple(bad), "; ".join(details))
