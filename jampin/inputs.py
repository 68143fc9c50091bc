"""Checks of the numbers a caller hands to jampin: arrays, scalars and the model.

Everything here turns a malformed value into an :class:`~jampin.exceptions.InputError`
naming what is wrong, instead of a numpy or Pinocchio error (or a silent
conversion: a complex number losing its imaginary part, ``True`` becoming 1).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from .exceptions import InputError

NOT_NUMBERS = (bool, np.bool_, complex, np.complexfloating, str, bytes)


def short_repr(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def numeric_array(values: object, what: str, expected: str = "numbers") -> np.ndarray:
    """``values`` as a float array of any shape, or an :class:`InputError` naming ``what``.

    Strings, booleans and complex numbers are refused, not converted (a complex
    value would lose its imaginary part, ``True`` would become 1).
    """
    if isinstance(values, (list, tuple)) and any(isinstance(v, NOT_NUMBERS) for v in values):
        raise InputError(what, f"expected {expected}, got {short_repr(values)}")
    try:
        array = np.asarray(values)
        kind = array.dtype.kind
        if kind == "O" and any(isinstance(v, NOT_NUMBERS) for v in array.flat):
            raise TypeError
        if kind not in "iufO":
            raise TypeError
        return array.astype(float, copy=False)
    except (TypeError, ValueError):
        raise InputError(what, f"expected {expected}, got {short_repr(values)}") from None


def finite_vector(vector: Sequence[float] | np.ndarray, size: int, what: str) -> np.ndarray:
    """Return ``vector`` as a float array of shape (size,), or raise naming ``what``."""
    array = numeric_array(vector, what, f"{size} numbers")
    if array.shape != (size,):
        raise InputError(what, f"expected shape ({size},), got {array.shape}")
    if not np.isfinite(array).all():
        raise InputError(what, f"contains NaN or infinite values: {array.tolist()}")
    return array


def check_model(model: pin.Model) -> None:
    """Refuse a model that is not a ``pin.Model`` or has NaN or infinite gravity, placements or inertias."""
    if not isinstance(model, pin.Model):
        raise InputError("model", f"expected a pinocchio.Model, got {type(model).__name__}")
    if not np.isfinite(model.gravity.vector).all():
        raise InputError("model.gravity", f"must be finite, got {model.gravity.linear.tolist()}")
    for j in range(1, model.njoints):
        inertia = model.inertias[j]
        numbers = (model.jointPlacements[j].homogeneous, inertia.mass, inertia.lever, inertia.inertia)
        if not all(np.isfinite(a).all() for a in numbers):
            part = "placement" if not np.isfinite(numbers[0]).all() else "inertia (mass, centre, inertia)"
            raise InputError(f"model joint {model.names[j]!r}", f"its {part} has NaN or infinite entries")
