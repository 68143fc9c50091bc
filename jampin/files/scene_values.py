"""Values in scene files: sweep values, configurations and per-joint values.

A configuration is an array of nq numbers or a table by joint name in each
joint's natural coordinates; velocities and efforts are tables by joint name.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from jampin.files.scene_reader import Reader, stack_numbers
from jampin.tolerances import NORMALIZED_Q

CONFIGURATION = "configuration"
MAX_SAMPLES = 1_000_000
"""Most values a sweep may have (block-in-palm: its arrays take about 0.1 GB; streamed in batches)."""


@dataclass(frozen=True)
class SweepSpec:
    """What ``jampin sweep`` varies; the values are made only when asked for.

    Attributes:
        parameter: a parameter name, or ``"configuration"`` for a list of configurations.
        samples: number of values, 1 to :data:`MAX_SAMPLES`.
        span: ``(low, high)`` of evenly spaced values, endpoints included; None otherwise.
        listed: the values given one by one; None otherwise (neither: configuration indices).
        unit: the parameter's unit, e.g. ``"m"`` (the file's ``[sweep] unit``), for axis labels; None if not given.
    """

    parameter: str
    samples: int
    span: tuple[float, float] | None = None
    listed: tuple[float, ...] | None = None
    unit: str | None = None

    def label(self, parameter: str | None = None) -> str:
        """``parameter`` (default: the swept one) with the unit, ``"x [m]"``, if it is the swept
        parameter and the file gives a unit; else the bare name."""
        name = self.parameter if parameter is None else parameter
        return f"{name} [{self.unit}]" if self.unit and name == self.parameter else name

    @property
    def values(self) -> np.ndarray:
        """The parameter values (configuration indices for a list), shape (samples,)."""
        if self.listed is not None:
            return np.array(self.listed, dtype=float)
        if self.span is None:
            return np.arange(self.samples, dtype=float)
        return np.linspace(self.span[0], self.span[1], self.samples)


def check_count(count: int, what: str) -> str | None:
    """Why ``count`` values of ``what`` are refused (more than :data:`MAX_SAMPLES`), or None."""
    if count > MAX_SAMPLES:
        return f"{count} {what} are more than the {MAX_SAMPLES} a sweep may have"
    return None


def sweep_spec(
    reader: Reader, parameter: str, range_key: str, samples_key: str, values_key: str
) -> SweepSpec:
    """The sweep of ``parameter`` from ``range`` + ``samples`` (default 50) or from ``values``."""
    if values_key in reader.table:
        if range_key in reader.table or samples_key in reader.table:
            raise reader.error(
                values_key, f"give either {values_key} or {range_key} (+ {samples_key}), not both"
            )
        raw = reader.raw(values_key)
        if isinstance(raw, list) and check_count(len(raw), "values"):
            raise reader.error(values_key, check_count(len(raw), "values"))
        values = reader.numbers(values_key)
        if values.size == 0:
            raise reader.error(values_key, "must not be empty", [])
        return SweepSpec(parameter, len(values), listed=tuple(values.tolist()))
    lo, hi = reader.numbers(range_key, 2)
    if not lo < hi:
        raise reader.error(range_key, "must be [low, high] with low < high", reader.raw(range_key))
    samples = reader.raw(samples_key, 50)
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 2:
        raise reader.error(samples_key, "must be an integer >= 2", samples)
    if check_count(samples, "samples"):
        raise reader.error(samples_key, check_count(samples, "samples"), samples)
    return SweepSpec(parameter, samples, span=(float(lo), float(hi)))


def configuration_vector(
    reader: Reader, key: str, value: Any, model: pin.Model, neutral: np.ndarray | None = None
) -> np.ndarray:
    """A configuration from a scene file: an array of nq numbers, or a table by joint name.

    In a table, each joint takes its natural coordinates: one number for a
    revolute or prismatic joint (an angle [rad] for a continuous one),
    ``[x, y, θ]`` for a planar joint, ``[x, y, z, roll, pitch, yaw]`` or
    ``[x, y, z, qx, qy, qz, qw]`` for a free-flyer, or the joint's raw nq
    coordinates. Joints not listed take their value in ``neutral`` (the SRDF
    ``default`` configuration of a robot that has one, else ``pin.neutral``).

    Shape (nq,); (B, nq) when the reader's parameters hold a chunk of B sweep
    values (:attr:`Reader.batch`), each row what that value alone gives.
    """
    batch = reader.batch
    if isinstance(value, list):
        q = reader.numbers_value(value, key, model.nq)
        if q.ndim == 1 and batch is not None:
            q = np.tile(q, (batch, 1))
        if not normalized(model, q):
            raise reader.error(
                key,
                "is not a normalized configuration (a quaternion or a planar cos/sin pair "
                "is not unit); give the joints by name in a table to use angles instead",
                value,
            )
        return q
    if not isinstance(value, Mapping):
        raise reader.error(
            key, f"must be an array of {model.nq} numbers or a table by joint name", value
        )
    q = (pin.neutral(model) if neutral is None else neutral).copy()
    if batch is not None:
        q = np.tile(q, (batch, 1))
    names = [model.names[j] for j in range(1, model.njoints) if model.joints[j].nq > 0]
    table = Reader(reader.file, reader.where(key), value, reader.parameters, reader.used)
    for name, entry in value.items():
        if name not in names:
            raise table.error(name, "no joint of this name", name, names)
        joint = model.joints[model.getJointId(name)]
        q[..., joint.idx_q : joint.idx_q + joint.nq] = joint_coordinates(table, name, entry, joint)
    return q


def normalized(model: pin.Model, q: np.ndarray) -> bool:
    """``pin.isNormalized`` (within 1e-9) of q, shape (nq,), or of every row of q, shape (B, nq).

    Only the coordinates of joints with nq > nv matter (a planar joint's cos,
    sin; a free-flyer's quaternion; all of any other such joint), so each
    distinct row of those is checked once.
    """
    if q.ndim == 1:
        return bool(pin.isNormalized(model, q, NORMALIZED_Q))
    columns = []
    for joint in list(model.joints)[1:]:
        if joint.nq > joint.nv:
            tail = {"JointModelPlanar": 2, "JointModelFreeFlyer": 4}.get(joint.shortname(), joint.nq)
            columns += range(joint.idx_q + joint.nq - tail, joint.idx_q + joint.nq)
    row, part = q[0].copy(), q[:, columns]
    distinct = part[:1] if bool(np.all(part == part[0])) else np.unique(part, axis=0)
    for values in distinct:
        row[columns] = values
        if not pin.isNormalized(model, row, NORMALIZED_Q):
            return False
    return True


def joint_coordinates(reader: Reader, key: str, value: Any, joint: pin.JointModel) -> np.ndarray:
    """The nq coordinates of ``joint`` from its natural coordinates in a scene file.

    Shape (nq,), or (B, nq) when ``value`` reads a chunk of B sweep values.
    """
    kind = joint.shortname()
    numbers = (
        stack_numbers([reader.number_value(value, key)])
        if not isinstance(value, list)
        else reader.numbers_value(value, key)
    )
    count = numbers.shape[-1]
    if count == joint.nq:
        if kind == "JointModelFreeFlyer":
            for quaternion in _rows(numbers[..., 3:]):
                norm = np.linalg.norm(quaternion)
                if abs(norm - 1.0) > NORMALIZED_Q:
                    raise reader.error(
                        key, f"the quaternion [qx, qy, qz, qw] has norm {norm:.6g}, not 1", value
                    )
        if kind == "JointModelPlanar" and any(
            abs(np.hypot(*pair) - 1.0) > NORMALIZED_Q for pair in _rows(numbers[..., 2:]).tolist()
        ):
            raise reader.error(
                key, "cos, sin of a planar joint are not unit; give [x, y, theta]", value
            )
        return numbers
    if kind == "JointModelPlanar" and count == 3:
        return _per_row(numbers, lambda n: [n[0], n[1], math.cos(n[2]), math.sin(n[2])])
    if kind == "JointModelFreeFlyer" and count == 6:
        return _per_row(
            numbers,
            lambda n: n[:3] + pin.Quaternion(pin.rpy.rpyToMatrix(*n[3:])).coeffs().tolist(),
        )
    if joint.nq == 2 and joint.nv == 1 and count == 1:
        return _per_row(numbers, lambda n: [math.cos(n[0]), math.sin(n[0])])
    forms = {
        "JointModelPlanar": "[x, y, theta] or [x, y, cos, sin]",
        "JointModelFreeFlyer": "[x, y, z, roll, pitch, yaw] or [x, y, z, qx, qy, qz, qw]",
    }
    expected = forms.get(
        kind, "an angle" if joint.nq == 2 and joint.nv == 1 else f"{joint.nq} number(s)"
    )
    raise reader.error(key, f"a {kind.removeprefix('JointModel')} joint takes {expected}", value)


def _rows(numbers: np.ndarray) -> np.ndarray:
    """``numbers`` as rows: shape (n,) gives one row, (B, n) its B rows."""
    return numbers.reshape(-1, numbers.shape[-1])


def _per_row(numbers: np.ndarray, convert) -> np.ndarray:
    """``convert(row)`` (a list of floats to a list) of each row, shaped like ``numbers``' rows."""
    rows = np.array([convert(row) for row in _rows(numbers).tolist()], dtype=float)
    return rows if numbers.ndim == 2 else rows[0]


def joint_values(reader: Reader, model: pin.Model) -> dict[str, float | np.ndarray]:
    """Per-joint values (velocities or efforts) by joint name: a number, or nv numbers.

    When the reader's parameters hold a chunk of B sweep values
    (:attr:`Reader.batch`), every value is given per sweep value: shape (B,)
    or (B, nv).
    """
    names = [model.names[j] for j in range(1, model.njoints) if model.joints[j].nv > 0]
    values: dict[str, float | np.ndarray] = {}
    batch = reader.batch
    for name, value in reader.table.items():
        if name not in names:
            raise reader.error(name, "no joint with velocity coordinates of this name", name, names)
        if isinstance(value, list):
            numbers = reader.numbers_value(value, name)
            values[name] = numbers if batch is None or numbers.ndim == 2 else np.tile(numbers, (batch, 1))
        else:
            number = reader.number_value(value, name)
            values[name] = number if batch is None or isinstance(number, np.ndarray) else np.full(batch, number)
    return values
