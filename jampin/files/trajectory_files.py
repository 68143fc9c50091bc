"""Trajectory files: a planner's samples ``t, q`` in a CSV or ``.npz`` file.

* **CSV**: a header ``t,<coordinate names>`` then one row per sample. A
  1-coordinate joint is named by its joint name; a joint with several
  configuration coordinates as ``name[0]``, ``name[1]``, … in Pinocchio's
  order (a free-flyer: x, y, z, qx, qy, qz, qw; a planar joint: x, y, cos θ,
  sin θ). Columns may come in any order; every coordinate must be there.
  Blank lines and lines starting with ``#`` are skipped.
* **NPZ** (``numpy.savez``): arrays ``t`` (T,), ``q`` (T, n) and ``names``
  (n,), the coordinate names of the columns of ``q`` as in the CSV header.

Limits (file size, samples, numbers) are in :mod:`jampin.files.trajectory_csv` and
:mod:`jampin.files.trajectory_npz`. Every malformation raises :class:`TrajectoryFileError` naming the file, the
line (CSV) or array entry (NPZ) and the column.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from jampin.exceptions import InputError, TrajectoryFileError
from jampin.files.output_files import atomic_file, write_text
from jampin.files.trajectory_csv import (
    MAX_CSV_BYTES,
    check_count,
    csv_rows,
    decode,
    find_header,
    parse_body,
    parse_rows,
    read_limited,
    simple,
    unix_lines,
)
from jampin.files.trajectory_npz import MAX_NPZ_BYTES, read_npz_arrays
from jampin.tolerances import NORMALIZED_Q

SUFFIXES = (".csv", ".npz")


def coordinate_names(model: pin.Model) -> list[str]:
    """The trajectory-file name of every configuration coordinate, in Pinocchio's order, length nq."""
    names = []
    for j in range(1, model.njoints):
        joint, name = model.joints[j], model.names[j]
        names += [name] if joint.nq == 1 else [f"{name}[{k}]" for k in range(joint.nq)]
    return names


@dataclass(frozen=True)
class TrajectoryFile:
    """A trajectory file as read once: its samples and the SHA-256 of the bytes they came from.

    Attributes:
        path: the file.
        times: sample times [s], shape (T,).
        q: configurations, shape (T, nq).
        sha256: the SHA-256 of the bytes read, as hex (what a manifest records).
    """

    path: Path
    times: np.ndarray
    q: np.ndarray
    sha256: str


def read_trajectory(path: str | Path, model: pin.Model) -> tuple[np.ndarray, np.ndarray]:
    """Times [s], shape (T,), and configurations, shape (T, nq), from a CSV or NPZ file.

    Raises:
        TrajectoryFileError: the file is missing, unreadable or malformed.
    """
    read = load_trajectory(path, model)
    return read.times, read.q


def load_trajectory(path: str | Path, model: pin.Model) -> TrajectoryFile:
    """:func:`read_trajectory`, with the SHA-256 of the very bytes parsed (the file is read once,
    after its size is checked against the limit of its kind).

    Raises:
        TrajectoryFileError: the file is missing, unreadable, over its limits or malformed.
    """
    path = Path(path)
    if path.suffix.lower() not in SUFFIXES:
        raise TrajectoryFileError(path, f"unknown trajectory file type {path.suffix!r}; valid: {', '.join(SUFFIXES)}")
    if not path.is_file():
        raise TrajectoryFileError(path, "no such file")
    csv_file = path.suffix.lower() == ".csv"
    data = read_limited(path, MAX_CSV_BYTES if csv_file else MAX_NPZ_BYTES)
    times, q, place = _read_csv(path, data, model) if csv_file else _read_npz(path, data, model)
    _check_samples(path, model, times, q, place)
    return TrajectoryFile(path, times, q, hashlib.sha256(data).hexdigest())


def _read_csv(path: Path, raw: bytes, model: pin.Model):
    data = unix_lines(raw)
    if simple(data):
        found = find_header(path, data)
        if found is None:
            raise TrajectoryFileError(path, "is empty: expected a header 't,<coordinate names>' and samples")
        header_line, header, body = found
        order = _columns(path, model, header, lambda column: dict(line=header_line, column=column))
        values, lines = parse_body(path, header, data, body, header_line + 1)
    else:  # quoted fields or other line breaks: the csv module reads the whole file
        rows = csv_rows(path, decode(path, data))
        del data
        if not rows:
            raise TrajectoryFileError(path, "is empty: expected a header 't,<coordinate names>' and samples")
        header_line, header = rows[0][0], [cell.strip() for cell in rows[0][1]]
        order = _columns(path, model, header, lambda column: dict(line=header_line, column=column))
        check_count(path, len(rows) - 1, len(header))
        values, lines = parse_rows(path, header, rows[1:]), np.array([n for n, _ in rows[1:]], dtype=np.int64)
    return values[:, 0], values[:, order], lambda i, c=None: dict(line=int(lines[i]), column=c)


def _read_npz(path: Path, data: bytes, model: pin.Model):
    arrays = read_npz_arrays(path, data)
    t, q, names = arrays["t"], arrays["q"], arrays["names"]
    if names.ndim != 1 or names.dtype.kind not in "US":
        raise TrajectoryFileError(path, f"must be a 1-D array of strings, got {names.dtype} of shape {names.shape}", entry="names")
    header = ["t"] + [str(n).strip() for n in names]
    order = _columns(path, model, header, lambda column: dict(entry="names", column=column))
    if t.ndim != 1:
        raise TrajectoryFileError(path, f"must have shape (T,), got {t.shape}", entry="t")
    if q.ndim != 2 or q.shape != (len(t), len(names)):
        raise TrajectoryFileError(path, f"must have shape ({len(t)}, {len(names)}) (len(t), len(names)), got {q.shape}", entry="q")
    if t.dtype.kind not in "iuf" or q.dtype.kind not in "iuf":
        raise TrajectoryFileError(path, f"must be numbers, got t: {t.dtype}, q: {q.dtype}", entry="t, q")
    values = np.column_stack([t.astype(float), q.astype(float)])
    return values[:, 0], values[:, order], lambda i, c=None: dict(entry=f"t[{i}]" if c == "t" else f"q[{i}]", column=c)


def _columns(path: Path, model: pin.Model, header: list[str], where) -> list[int]:
    """Positions of the model's coordinates among the header's columns (the first is ``t``)."""
    if header[0] != "t":
        raise TrajectoryFileError(path, f"the first column must be 't' (time in seconds), got {header[0]!r}", **where(header[0]))
    valid = coordinate_names(model)
    seen: dict[str, int] = {}
    for c, name in enumerate(header[1:], start=1):
        if name not in valid:
            raise TrajectoryFileError(path, f"is not a coordinate of the model; valid: {', '.join(valid)}", **where(name))
        if name in seen:
            raise TrajectoryFileError(path, "appears twice", **where(name))
        seen[name] = c
    missing = [n for n in valid if n not in seen]
    if missing:
        raise TrajectoryFileError(path, f"no column for coordinates {missing}", **where(None))
    return [seen[n] for n in valid]


def _check_samples(path: Path, model: pin.Model, t: np.ndarray, q: np.ndarray, place) -> None:
    """The checks of every sample, vectorised; the first failing sample is named as a sample-by-sample check would."""
    if len(t) < 2:
        raise TrajectoryFileError(path, f"has {len(t)} sample(s); a trajectory needs at least 2")
    suspect = ~np.isfinite(t) | ~np.isfinite(q).all(axis=1)
    suspect[1:] |= ~(t[1:] > t[:-1])
    unit = _unit_norm_deviation(model, q)
    if unit is None:  # a joint kind whose normalization only Pinocchio knows: every sample
        suspect[:] = True
    else:  # a quarter of the tolerance: Pinocchio decides each suspect sample
        suspect |= ~(unit <= NORMALIZED_Q / 4)
    for i in np.flatnonzero(suspect):
        _check_sample(path, model, t, q, int(i), place)


def _check_sample(path: Path, model: pin.Model, t: np.ndarray, q: np.ndarray, i: int, place) -> None:
    """Sample ``i``'s checks, in the order their errors are reported."""
    names = coordinate_names(model)
    if not math.isfinite(t[i]):
        raise TrajectoryFileError(path, f"time is {float(t[i])!r}", **place(i, "t"))
    if i and t[i] <= t[i - 1]:
        raise TrajectoryFileError(
            path, f"times must increase strictly: {float(t[i])!r} s follows {float(t[i - 1])!r} s", **place(i, "t")
        )
    bad = np.flatnonzero(~np.isfinite(q[i]))
    if bad.size:
        raise TrajectoryFileError(path, f"value is {float(q[i, bad[0]])!r}", **place(i, names[bad[0]]))
    if not pin.isNormalized(model, q[i], NORMALIZED_Q):
        joint = _unnormalized_joint(model, q[i])
        raise TrajectoryFileError(
            path, f"joint {joint!r} is not normalized (a quaternion or (cos, sin) must have unit norm)",
            **place(i, None),
        )


def _unit_norm_deviation(model: pin.Model, q: np.ndarray) -> np.ndarray | None:
    """Per sample, the largest ``|norm - 1|`` of a unit quaternion or (cos, sin) pair, shape (T,).

    None if a joint has more configuration than velocity coordinates and is none of the kinds of
    ``_UNIT_PARTS`` (a composite joint, say): then only Pinocchio can tell.
    """
    deviation = np.zeros(len(q))
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if joint.nq == joint.nv:
            continue
        kind = joint.shortname().removeprefix("JointModel")
        part = next((p for prefix, p in _UNIT_PARTS.items() if kind.startswith(prefix)), None)
        if part is None:
            return None
        block = q[:, joint.idx_q : joint.idx_q + joint.nq][:, part]
        np.fmax(deviation, np.abs(np.sqrt(np.einsum("ij,ij->i", block, block)) - 1.0), out=deviation)
    return deviation


_UNIT_PARTS = {"FreeFlyer": slice(3, 7), "Planar": slice(2, 4), "Spherical": slice(0, 4), "RUB": slice(0, 2)}


def _unnormalized_joint(model: pin.Model, q: np.ndarray) -> str:
    """The first joint whose unit quaternion or (cos, sin) pair is not of unit norm."""
    for j in range(1, model.njoints):
        joint = model.joints[j]
        kind = joint.shortname().removeprefix("JointModel")
        part = next((p for prefix, p in _UNIT_PARTS.items() if kind.startswith(prefix)), None)
        if part is not None and abs(np.linalg.norm(q[joint.idx_q :][part]) - 1.0) > NORMALIZED_Q:
            return model.names[j]
    return "?"


def write_trajectory(path: str | Path, model: pin.Model, times: Sequence[float] | np.ndarray, q: np.ndarray) -> Path:
    """Write samples as a trajectory file (CSV or NPZ by suffix) that :func:`read_trajectory` reads back."""
    path = Path(path)
    times, q = np.asarray(times, dtype=float), np.asarray(q, dtype=float)
    names = coordinate_names(model)
    if path.suffix.lower() not in SUFFIXES:
        raise TrajectoryFileError(path, f"unknown trajectory file type {path.suffix!r}; valid: {', '.join(SUFFIXES)}")
    if q.shape != (len(times), len(names)):
        raise InputError("q", f"expected shape ({len(times)}, {len(names)}), got {q.shape}")
    if path.suffix.lower() == ".npz":
        with atomic_file(path, "wb") as handle:  # savez would append .npz to a path
            np.savez(handle, t=times, q=q, names=np.array(names))
        return path
    lines = [",".join(["t", *names])]
    lines += [",".join(repr(float(x)) for x in (t, *row)) for t, row in zip(times, q)]
    return write_text(path, "\n".join(lines) + "\n")
