"""Contact frames: the plane of a planar analysis and the tangent bases at contacts (world frame)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from jampin.contacts.kinematics import SKEW
from jampin.exceptions import InputError
from jampin.inputs import numeric_array
from jampin.tolerances import UNIT_LENGTH

PLANES = {"xy": (0.0, 0.0, 1.0), "yz": (1.0, 0.0, 0.0), "zx": (0.0, 1.0, 0.0)}

_AXES = np.eye(3)
_AXES.flags.writeable = False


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
    if abs(np.linalg.norm(normal) - 1.0) > UNIT_LENGTH:
        raise InputError("plane", f"normal {normal.tolist()} is not unit length")
    return normal / np.linalg.norm(normal)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross products ``a × b`` over the last axis (size 3), broadcasting, as ``[a]× b``."""
    skew = (a @ SKEW).reshape(a.shape[:-1] + (3, 3))
    return (skew @ b[..., None])[..., 0]


def tangent_bases(normals: np.ndarray, plane: np.ndarray | None) -> np.ndarray:
    """Unit tangent directions of a stack of normals, shape (..., r, 3), r = 1 (plane) or 2.

    In a plane the tangent is ``plane × n``; in 3D ``t₁`` is ``n`` crossed with
    the world axis least aligned with ``n`` and ``t₂ = n × t₁``
    (compiled: :func:`jampin.contacts.frame_kernel.tangent_bases`, imported on first use).
    """
    from jampin.contacts import frame_kernel

    flat = np.ascontiguousarray(normals, dtype=float).reshape(-1, 3)
    planar = plane is not None
    bases = frame_kernel.tangent_bases(flat, np.asarray(plane, dtype=float) if planar else _AXES[0], planar)
    return bases.reshape(np.shape(normals)[:-1] + bases.shape[1:])


def tangent_basis(normal: np.ndarray, plane: np.ndarray | None) -> np.ndarray:
    """Unit tangent directions at a contact, shape (3, 2) in 3D or (3, 1) in a plane.

    The one-contact view of :func:`tangent_bases`.
    """
    return tangent_bases(np.asarray(normal, dtype=float), plane).T
