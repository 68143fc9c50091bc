"""Compiled twins (numba) of :mod:`jampin.analysis.constraints` for one configuration: the
directions of the constraint rows and the planar check, for :mod:`jampin.analysis.pipeline_kernel`."""

from __future__ import annotations

import numpy as np

from jampin.analysis.equilibration_kernel import cross
from jampin.contacts.frame_kernel import tangent_pair
from jampin.compiled import kernel
from jampin.tolerances import OFF_PLANE


@kernel(error_model="numpy")  # x / 0 is inf or NaN, as in numpy
def leaves_plane(jac: np.ndarray, normal: np.ndarray, plane: np.ndarray) -> bool:
    """Whether a contact leaves the plane of a planar analysis (normal or motion off it), as
    :func:`jampin.analysis.constraints.stacked_planar_violations`."""
    bad = False
    for c in range(jac.shape[0]):
        total, size = 0.0, 0.0
        for j in range(jac.shape[2]):
            along = plane[0] * jac[c, 0, j] + plane[1] * jac[c, 1, j] + plane[2] * jac[c, 2, j]
            total += along * along
            for a in range(3):
                size += jac[c, a, j] * jac[c, a, j]
        if (abs(normal[c, 0] * plane[0] + normal[c, 1] * plane[1] + normal[c, 2] * plane[2]) > OFF_PLANE
                or np.sqrt(total) > OFF_PLANE * max(np.sqrt(size), 1e-300)):
            bad = True
    return bad


@kernel(error_model="numpy")  # x / 0 is inf or NaN, as in numpy
def row_directions(normals: np.ndarray, row_contact: np.ndarray, row_kind: np.ndarray,
                   planar: bool, plane: np.ndarray, out: np.ndarray) -> None:
    """``[n, t₁, t₂]`` of each row into ``out`` (m, 3), as :func:`jampin.analysis.constraints.row_vectors`:
    in a plane ``plane × n``, in 3D the tangents of :func:`jampin.contacts.frame_kernel.tangent_pair`."""
    for r in range(len(row_contact)):
        n = normals[row_contact[r]]
        kind = row_kind[r]
        if kind == 0:
            out[r, 0], out[r, 1], out[r, 2] = n[0], n[1], n[2]  # not a slice copy: see jampin.compiled
        elif planar:
            cross(plane, n, out[r])
        else:
            t0, t1, t2, s0, s1, s2 = tangent_pair(n[0], n[1], n[2])
            if kind == 1:
                out[r, 0], out[r, 1], out[r, 2] = t0, t1, t2
            else:
                out[r, 0], out[r, 1], out[r, 2] = s0, s1, s2
