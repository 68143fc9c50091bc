"""Compiled kernels (numba) of the contact frames: unit tangents of contact normals (world frame).

One rule, :func:`tangent_pair`, gives the two tangents of a 3D normal; the stacked
tangent bases of :func:`jampin.contacts.frames.tangent_bases` and the face patches of
:mod:`jampin.geometry.contact_kernel` both use it. Imported on first use (numba takes
~0.5 s to import); compiled once and cached on disk (``cache=True``).
"""

from __future__ import annotations

import math

import numpy as np

from jampin.compiled import kernel


@kernel()
def tangent_pair(n0, n1, n2):
    """The tangents of the unit normal (n0, n1, n2) as six floats: ``t₁ = n × e`` for the world
    axis e least aligned with n (the first of equals), normalized, then ``t₂ = n × t₁``."""
    m0, m1, m2 = abs(n0), abs(n1), abs(n2)
    if m0 <= m1 and m0 <= m2:
        t0, t1, t2 = 0.0, n2, -n1
    elif m1 <= m2:
        t0, t1, t2 = -n2, 0.0, n0
    else:
        t0, t1, t2 = n1, -n0, 0.0
    length = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
    t0, t1, t2 = t0 / length, t1 / length, t2 / length
    return t0, t1, t2, n1 * t2 - n2 * t1, n2 * t0 - n0 * t2, n0 * t1 - n1 * t0


@kernel()
def plane_basis(normal):
    """The two tangents of :func:`tangent_pair` as arrays (3,), (3,)."""
    t0, t1, t2, s0, s1, s2 = tangent_pair(normal[0], normal[1], normal[2])
    return np.array([t0, t1, t2]), np.array([s0, s1, s2])


@kernel()
def tangent_bases(normals, plane, planar):
    """Unit tangents of unit normals (N, 3): (N, 1, 3) ``plane × n`` in a plane, else (N, 2, 3)
    by :func:`tangent_pair`."""
    count = normals.shape[0]
    if planar:
        out = np.empty((count, 1, 3))
        p0, p1, p2 = plane[0], plane[1], plane[2]
        for k in range(count):
            n0, n1, n2 = normals[k, 0], normals[k, 1], normals[k, 2]
            out[k, 0, 0], out[k, 0, 1], out[k, 0, 2] = p1 * n2 - p2 * n1, p2 * n0 - p0 * n2, p0 * n1 - p1 * n0
        return out
    out = np.empty((count, 2, 3))
    for k in range(count):
        t0, t1, t2, s0, s1, s2 = tangent_pair(normals[k, 0], normals[k, 1], normals[k, 2])
        out[k, 0, 0], out[k, 0, 1], out[k, 0, 2] = t0, t1, t2
        out[k, 1, 0], out[k, 1, 1], out[k, 1, 2] = s0, s1, s2
    return out
