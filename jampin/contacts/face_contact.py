"""Face contacts: a planar patch of one body flat on a plane of another, sliding or stuck.

A :class:`FaceContact` is one contact between the convex patch of body B with
vertices ``r_1 … r_k`` (coplanar, the corners of a convex polygon in any order,
:mod:`jampin.contacts.face_polygon`) and a plane of body A whose unit normal ``n`` is the
direction of the force on B (docs/theory.md §8). A sliding patch translates on
A's plane (it may not turn about ``n``):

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

A rolling patch sticks: 6 rows (the full relative twist; 3 for an edge in a
planar analysis) and its wrench strictly inside the contact wrench cone
(:mod:`jampin.analysis.wrench_cone`). A point contact is a sliding face with one vertex
(d = 0), which is how :class:`jampin.contacts.layout.ContactLayout` treats both.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from jampin.contacts.contact import (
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
from jampin.contacts.patch import build_patch
from jampin.exceptions import ContactError
from jampin.tolerances import TOUCH


@dataclass(frozen=True)
class FaceContact:
    """A planar patch of one body flat on a plane (face) of another, sliding or stuck.

    Body A is the face's body and body B the patch's; the normal is the face's
    outward normal (the force on B pushes it out of the face), as for
    :class:`jampin.VertexFaceContact`.

    Attributes:
        name: contact name; its vertices are the points ``"<name>[i]"``, i the
            index in ``vertices``.
        vertex_body: frame or joint name of the body carrying the patch (B).
        vertices: patch vertices in that frame [m], shape (k, 3): k ≥ 3 coplanar
            points, each a corner of their convex hull, in any order (a polygon),
            or k = 2 (an edge). They keep their indices; the patch axis e₁ runs
            from vertex 0 to its hull neighbour of lower index (the first edge
            of a polygon given in convex order).
        face_body: frame or joint name of the body carrying the face (A).
        face_normal: outward unit normal of the face in that frame, shape (3,).
        face_point: optional point of the face in the face frame [m]; when given,
            every vertex must lie on the face within ``touch_tolerance``.
        mode: ``"sliding"`` (the patch slips on the face without turning about
            its normal: d + 1 rows, reports ``N`` and its first moments) or
            ``"rolling"`` (the patch sticks: 6 rows, reports the contact wrench;
            an edge rolls only in a planar analysis).
        mu: Coulomb friction coefficient, dimensionless, ≥ 0.
        touch_tolerance: allowed distance of a vertex from the face (and from the
            patch's plane) [m].
        basis: optional indices (into ``vertices``) of the d + 1 vertices carrying
            the rows and Φ columns (default: the edge's ends; the largest triangle
            up to 12 vertices, else one with at least 1/4 of the patch's area,
            :func:`jampin.contacts.face_polygon.default_basis`); the verdict does not depend on it.
    """

    name: str
    vertex_body: str
    vertices: Sequence[Sequence[float]] | np.ndarray
    face_body: str
    face_normal: Sequence[float]
    face_point: Sequence[float] | None = None
    mode: Mode | str = "sliding"
    mu: float = 0.5
    touch_tolerance: float = TOUCH
    basis: Sequence[int] | None = None

    def bind(self, model: pin.Model) -> BoundContacts:
        """Validate the face against ``model`` (its vertices once, in B's frame).

        Raises:
            ContactError: naming the contact (and the vertex, by its index) for
                malformed vertices (:func:`jampin.contacts.face_polygon.patch_frame`), an
                invalid ``basis``, mode, μ or tolerance, or unknown bodies.
        """
        where = f"contact {self.name!r}"
        face = resolve_body(model, self.face_body, where)
        body = resolve_body(model, self.vertex_body, where)
        check_bodies(self.name, face, body, (self.face_body, self.vertex_body))
        mode = parse_mode(self.mode, self.name)
        try:
            local = np.asarray(self.vertices, dtype=float)
        except (TypeError, ValueError):
            raise ContactError(self.name, f"vertices {self.vertices!r} are not a (k, 3) array of numbers") from None
        if local.ndim != 2 or local.shape[1] != 3 or not np.isfinite(local).all():
            raise ContactError(self.name, f"vertices must be a finite (k, 3) array, got shape {local.shape}")
        tolerance = check_tolerance(self.touch_tolerance, self.name)
        patch = build_patch(self.name, local, tolerance, self.basis, mode)  # validates the vertices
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
                    f"(tolerance {tolerance:g} m, set by the contact's touch_tolerance): the patch does "
                    "not lie flat on the face",
                )
            return points, np.broadcast_to(normal, (k, 3)).copy()

        return BoundContacts(
            tuple(f"{name}[{i}]" for i in range(k)),
            (face.joint,) * k,
            (body.joint,) * k,
            (mode,) * k,
            np.full(k, check_mu(self.mu, self.name)),
            locate,
            patches=(patch,),
        )
