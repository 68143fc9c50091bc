"""Checks of the numbers a caller hands to jampin: arrays, scalars and the model.

Everything here turns a malformed value into an :class:`~jampin.exceptions.InputError`
naming what is wrong, instead of a numpy or Pinocchio error (or a silent
conversion: a complex number losing its imaginary part, ``True`` becoming 1).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import pinocchio as pin

from jampin.exceptions import InputError, UnknownNameError
from jampin.roles import Role, RolePartition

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


def iterable(values: object, what: str) -> object:
    """``values`` if it can be iterated, else an :class:`InputError` naming ``what``."""
    try:
        iter(values)
    except TypeError:
        raise InputError(what, f"expected a sequence, got {values!r}") from None
    return values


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


_FLOATS = (float, np.float64)


class CoordinateValues:
    """Per-coordinate values of a plan, given by joint name or as arrays, checked.

    Velocities of the position-controlled coordinates (group II, every such
    joint named) and efforts of the passive and effort-controlled ones (group I,
    unnamed joints 0). Names are validated against the role partition.

    Args:
        model: the analysed model.
        partition: its role partition.
    """

    def __init__(self, model: pin.Model, partition: RolePartition) -> None:
        self.model = model
        self.partition = partition
        self._joint_columns = {  # joint name -> (first velocity column, nv), looked up once
            name: (model.joints[model.getJointId(name)].idx_v, model.joints[model.getJointId(name)].nv)
            for name in partition.joint_roles
        }
        self._names_by_role = {
            role: [n for n, r in partition.joint_roles.items() if r in wanted]
            for role, wanted in (
                (Role.POSITION, {Role.POSITION}), (Role.EFFORT, {Role.PASSIVE, Role.EFFORT})
            )
        }
        self._name_sets = {role: frozenset(names) for role, names in self._names_by_role.items()}

    def one(
        self, values: Mapping[str, object] | Sequence[float] | np.ndarray | None, role: Role, what: str
    ) -> np.ndarray:
        """Per-coordinate values for group II (``role`` position) or group I (None: efforts 0)."""
        indices = self.partition.group_two if role is Role.POSITION else self.partition.group_one
        if values is None and role is not Role.POSITION:
            return np.zeros(len(indices))
        if type(values) is not dict and not isinstance(values, Mapping):  # (a dict skips the ABC check)
            return finite_vector(values, len(indices), what)
        self._check_names(values, role, what)
        full = np.zeros(self.model.nv)
        for name, value in values.items():
            start, nv = self._joint_columns[name]
            if nv == 1 and type(value) in _FLOATS and math.isfinite(value):  # what finite_vector accepts
                full[start] = value
                continue
            full[start : start + nv] = finite_vector(
                np.atleast_1d(numeric_array(value, f"{what}[{name!r}]")), nv, f"{what}[{name!r}]"
            )
        return full[indices]

    def stacked(
        self, values: np.ndarray | Mapping[str, float | np.ndarray], role: Role, what: str, count: int
    ) -> np.ndarray:
        """Per-coordinate values of a stack for group II (``role`` position) or group I, (B, n)."""
        indices = self.partition.group_two if role is Role.POSITION else self.partition.group_one
        if not isinstance(values, Mapping):
            array = numeric_array(values, what)
            if array.shape == (len(indices),):
                array = np.broadcast_to(array, (count, len(indices)))
            if array.shape != (count, len(indices)):
                raise InputError(
                    what, f"expected shape ({count}, {len(indices)}) or ({len(indices)},), got {array.shape}"
                )
            if not np.all(np.isfinite(array)):
                raise InputError(what, "contains NaN or infinite values")
            return np.ascontiguousarray(array)
        self._check_names(values, role, what)
        full = np.zeros((count, self.model.nv))
        for name, value in values.items():
            joint = self.model.joints[self.model.getJointId(name)]
            array = numeric_array(value, f"{what}[{name!r}]")
            if array.ndim == 1 and array.shape == (count,) and joint.nv == 1 or array.ndim == 0:
                array = np.broadcast_to(array.reshape(-1, 1), (count, joint.nv))
            elif array.shape == (joint.nv,):
                array = np.broadcast_to(array, (count, joint.nv))
            if array.shape != (count, joint.nv):
                raise InputError(
                    f"{what}[{name!r}]",
                    f"expected a scalar or shape ({count},) or ({count}, {joint.nv}), got {array.shape}",
                )
            if not np.all(np.isfinite(array)):
                raise InputError(f"{what}[{name!r}]", "contains NaN or infinite values")
            full[:, joint.idx_v : joint.idx_v + joint.nv] = array
        return full[:, indices]

    def _check_names(self, values: Mapping[str, object], role: Role, what: str) -> None:
        key = Role.POSITION if role is Role.POSITION else Role.EFFORT
        known = self._name_sets[key]
        if values.keys() == known if role is Role.POSITION else values.keys() <= known:
            return  # every name known (and, for velocities, every position joint given)
        names = self._names_by_role[key]
        for name in values:
            if name not in names:
                raise UnknownNameError(
                    f"{'position-controlled' if role is Role.POSITION else 'passive or effort'} joint",
                    name,
                    names,
                    what,
                )
        if role is Role.POSITION:
            missing = [n for n in names if n not in values]
            if missing:
                raise InputError(
                    what, f"no planned velocity for position-controlled joints {missing} (give 0 for a held joint)"
                )
