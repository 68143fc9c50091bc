"""Condition 1, kinematics (eq. 1): the constraint matrix ``A`` and the sliding directions.

Rows of ``A`` are ordered by contact (:class:`jampin.contacts.layout.ContactLayout`); a
rolling contact has the normal then its tangent directions (2 in 3D, 1 in a
planar analysis), a sliding contact one row along its normal.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from jampin.contacts.contact import Mode
from jampin.contacts.frames import cross, tangent_bases
from jampin.contacts.kinematics import ContactKinematics
from jampin.contacts.layout import ContactLayout
from jampin.exceptions import NoSlipError, PlanarSystemError
from jampin.tolerances import OFF_PLANE, RANK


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
    return (np.abs(normals @ plane) > OFF_PLANE) | (out > OFF_PLANE * np.maximum(size, 1e-300))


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
    if singular[0] == 0.0 or singular[-1] > RANK * singular[0]:
        return None
    direction = left[:, -1]
    if np.max(np.abs(kinematics.normals @ direction)) > OFF_PLANE:
        return None
    return direction


def refuse_planar_system(kinematics: ContactKinematics, planar: bool) -> None:
    """Raise :class:`PlanarSystemError` if a 3D analysis (``planar`` False) has contacts
    that move and push only in a plane (:func:`detect_planar`)."""
    if planar:
        return
    direction = detect_planar(kinematics)
    if direction is not None:
        raise PlanarSystemError(
            "the contacts move and push only in a plane with world normal "
            f"{np.round(direction, 12).tolist()}, so a 3D analysis cannot be first-order "
            "stable; pass plane= to JamAnalyzer for a planar analysis",
            direction,
        )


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
