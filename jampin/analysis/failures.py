"""What a failed first-order stability condition says: which condition, where, and why.

The conditions themselves are computed in :mod:`jampin.analysis.constraints`, :mod:`jampin.analysis.statics`
and :mod:`jampin.analysis.stability`; the functions
here turn a failure of one configuration into a :class:`StabilityFailure` whose
sentence names the contacts or coordinates at fault.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from jampin.analysis.stability import StabilityFailure
from jampin.contacts.layout import ContactLayout, rows_per_contact
from jampin.contacts.patch import patch_failure


def nonfinite_failure(
    condition: int, quantities: Sequence[tuple[str, np.ndarray, Sequence[str]]]
) -> StabilityFailure | None:
    """The failure of a configuration whose data is NaN or infinite (e.g. after an overflow).

    Args:
        condition: the condition whose data it is (1 kinematics, 2 statics).
        quantities: ``(what, values, labels)``: ``values`` has one entry (or row)
            per label; the first quantity with a non-finite entry is named.

    Returns:
        None if every value is finite.
    """
    for what, values, labels in quantities:
        if len(labels) == 0:
            continue
        bad = ~np.isfinite(np.asarray(values)).reshape(len(labels), -1).all(axis=1)
        if bad.any():
            where = tuple(labels[i] for i in np.flatnonzero(bad))
            detail = f"non-finite {what} (NaN or infinite, e.g. an overflow) at {', '.join(where)}"
            return StabilityFailure(condition, where, detail + "; nothing is decided on such data")
    return None


def weakest_entries(matrix: np.ndarray, labels: Sequence[str], side: str) -> tuple[str, ...]:
    """Labels of the largest entries of the (near-)null vector of ``matrix``.

    ``side="right"`` looks at the null space of ``matrix`` (columns), ``"left"``
    at that of its transpose (rows).
    """
    left, _, right_t = np.linalg.svd(matrix)
    vector = np.abs(right_t[-1] if side == "right" else left[:, -1])
    return tuple(labels[i] for i in np.flatnonzero(vector > 0.3 * vector.max()))


def cone_failure(
    intensities: np.ndarray,
    pulls: np.ndarray,
    outside: np.ndarray,
    layout: ContactLayout,
    names: Sequence[str],
) -> StabilityFailure | None:
    """The condition-3 failure of one configuration from its :func:`jampin.analysis.stability.stacked_cones` rows.

    ``intensities`` as reported (:meth:`jampin.contacts.layout.ContactLayout.reported`).
    """
    faces = {first: (row, patch) for first, row, patch in layout.patches}
    bad, details = [], []
    for k, name in enumerate(names):
        if k in faces and (pulls[k] or outside[k]):
            row, patch = faces[k]
            bad.append(patch.name)
            details.append(patch_failure(patch, intensities[row : row + patch.rows], float(layout.mu[k])))
            continue
        normal_force = intensities[layout.normal_row[k]]
        if pulls[k]:
            bad.append(name)
            details.append(f"{name} pulls (normal intensity {normal_force:.6g} N)")
        elif outside[k]:
            count = rows_per_contact(layout.modes[k], layout.planar)
            row = layout.normal_row[k]
            tangential = intensities[row + 1 : row + count]
            bad.append(name)
            details.append(
                f"{name} is not strictly inside its friction cone "
                f"(|c_t| = {np.linalg.norm(tangential):.6g} N, "
                f"mu c_n = {layout.mu[k] * normal_force:.6g} N)"
            )
    if not bad:
        return None
    return StabilityFailure(3, tuple(bad), "; ".join(details))
