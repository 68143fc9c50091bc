"""What every batch of one analyzer shares (:class:`BatchContext`: names, labels, layout,
tolerances) and where each result field lives in a batch's buffer (:func:`field_layout`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import NamedTuple

import numpy as np

from jampin.analysis.jammed import REASONS
from jampin.contacts.layout import ContactLayout
from jampin.decision.decision_record import STABILITY
from jampin.tolerances import Tolerances
from jampin.verdict import NOT_STABLE


class BlankFields(NamedTuple):
    """The fields of one configuration before any analysis, shape (1, ...) each."""

    buffer: np.ndarray
    codes: np.ndarray
    conditioning: np.ndarray
    pulls: np.ndarray
    centres: np.ndarray


@dataclass(frozen=True)
class BatchContext:
    """What a batch needs of its analyzer to build results: names, labels, layout, tolerances.

    Made once per analyzer (:class:`jampin.JamAnalyzer`); immutable and picklable.

    Attributes:
        layout: the contact layout.
        contact_names: contact point names, in order.
        intensity_labels: labels of the intensities, in row order.
        position_labels: labels of the group-II coordinates.
        column_labels: labels of the conversion columns (``"<contact>:y"``, ``":z"``).
        coordinate_labels: labels of all velocity coordinates.
        group_two: the group-II coordinates, shape (n_II,).
        nv: number of velocity coordinates.
        tolerances: the analysis' tolerances.
    """

    layout: ContactLayout
    contact_names: tuple[str, ...]
    intensity_labels: tuple[str, ...]
    position_labels: tuple[str, ...]
    column_labels: tuple[str, ...]
    coordinate_labels: tuple[str, ...]
    group_two: np.ndarray
    nv: int
    tolerances: Tolerances
    _labels: dict = field(default_factory=dict, compare=False, repr=False)  # E_J bytes -> row labels

    @cached_property
    def fields(self) -> dict[str, tuple[int, int, tuple[int, ...]]]:
        """Where each float field of a batch lives in its buffer: name -> ``(start, stop, shape)``."""
        return {name: (start, stop, shape) for name, start, stop, shape in field_layout(self)[0]}

    @cached_property
    def blank(self) -> BlankFields:
        """One configuration's fields before any analysis: NaN floats, ``not-stable``, inf conditioning."""
        layout = self.layout
        return BlankFields(
            np.full((1, field_layout(self)[1]), np.nan),
            np.array([[NOT_STABLE, 0, STABILITY]]),
            np.full((1, 2), np.inf),
            np.zeros((1, len(layout.modes)), dtype=bool),
            np.full((1, len(layout.patches), 3), np.nan),
        )

    @property
    def n_y(self) -> int:
        """Number of free (``c_y``) columns of the jamming matrix."""
        return 0 if self.layout.planar else len(self.layout.sliding)

    def left_out_labels(self, codes: np.ndarray) -> dict[str, str]:
        """The group-II coordinates not in E_J, by label, with their reasons, for codes (n_II,) int8
        (remembered per pattern)."""
        key = b"left" + codes.tobytes()
        left = self._labels.get(key)
        if left is None:
            left = {self.position_labels[j]: REASONS[int(codes[j])] for j in np.flatnonzero(codes)}
            if len(self._labels) < 256:
                self._labels[key] = left
        return dict(left)  # each result its own (results pickle; a read-only proxy would not)

    def row_labels(self, jammed: np.ndarray) -> tuple[str, ...]:
        """Labels of the jammed group-II coordinates, for E_J as a (n_II,) bool mask."""
        key = jammed.tobytes()
        labels = self._labels.get(key)
        if labels is None:
            labels = tuple(self.coordinate_labels[c] for c in self.group_two[jammed])
            if len(self._labels) < 256:
                self._labels[key] = labels
        return labels


_LAYOUTS: dict[tuple[int, ...], tuple[tuple[tuple[str, int, int, tuple[int, ...]], ...], int]] = {}


def field_layout(context: BatchContext) -> tuple[tuple[tuple[str, int, int, tuple[int, ...]], ...], int]:
    """Where each float field lives in the result buffer: ``(name, start, stop, shape)``, width."""
    layout = context.layout
    n_two, n_c, nv, k = len(context.position_labels), layout.columns, context.nv, len(layout.modes)
    key = (n_two, n_c, nv, k, layout.rows)
    if key not in _LAYOUTS:
        shapes = {
            "velocity": (nv,), "slip": (k, 3), "intensities": (layout.rows,), "efforts": (n_two,),
            "values": (n_two, n_c), "row_scale": (n_two,), "margin": (), "proof_value": (),
            "witness": (n_c,), "certificate": (n_two,),
        }
        fields, start = [], 0
        for name, shape in shapes.items():
            size = int(np.prod(shape))
            fields.append((name, start, start + size, shape))
            start += size
        _LAYOUTS[key] = tuple(fields), start
    return _LAYOUTS[key]
