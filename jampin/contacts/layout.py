"""The contact layout: where each contact's constraint rows, intensities and Φ columns go."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from jampin.contacts.contact import Mode
from jampin.contacts.kinematics import as_slice
from jampin.contacts.patch import TRANSVERSE
from jampin.exceptions import InputError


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
    * a sliding face (:mod:`jampin.contacts.face_contact`): rows ``nᵀD_j`` and Φ columns
      ``D_jᵀ(n − μ s)`` at its d + 1 basis vertices; its patch's edge test;
    * a rolling face: the 6 rows (3 in a plane) of :meth:`jampin.contacts.patch.Patch.row_terms`,
      Φ columns along them; its wrench strictly inside the contact wrench cone.

    Every sliding point (face vertices included) has a y and a z column (both
    zero when it is frictionless: it cannot stick). Rows of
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
                if k != first:
                    continue
                if any(modes[first + i] is not patch.mode for i in range(patch.points)):  # once per face
                    raise InputError("contacts", f"the vertices of face {patch.name!r} must all be {patch.mode.value}")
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
    def sticks(self) -> np.ndarray:
        """1.0 for each sliding point with friction (μ > 0), 0.0 for a frictionless one, shape (k_s,).

        A frictionless sliding point cannot convert to rolling, so its y column is zero.
        """
        return (self.mu[self.sliding] > 0.0).astype(float)

    @cached_property
    def wrench_columns(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For :func:`jampin.analysis.statics.stacked_wrenches`: μ of the sliding points, the cone-edge rows, column points."""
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

        ``faces``: :func:`jampin.contacts.patch.all_face_states` at these configurations.
        """
        if not self.patches:
            return intensities
        out = intensities.copy()
        for (_, row, patch), state in zip(self.patches, faces):
            part = slice(row, row + patch.rows)
            out[:, part] = (state.report @ intensities[:, part, None])[..., 0]
        return out
