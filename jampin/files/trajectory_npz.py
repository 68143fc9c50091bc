"""The arrays ``t``, ``q`` and ``names`` of a trajectory ``.npz`` file, checked before they are read.

Only the three named members are opened, never the others. For each, the zip
member's declared uncompressed size and the ``.npy`` header (shape, dtype) are
checked against the limits and against each other before its data is read; then
exactly the bytes the header claims are read (zipfile stops at the declared size
and checks the CRC), so neither a forged header nor a zip bomb allocates more
than the limits. Object (pickled) arrays are never loaded.
"""

from __future__ import annotations

import io
import math
import struct
import zipfile
import zlib
from pathlib import Path

import numpy as np
from numpy.lib import format as npy

from jampin.exceptions import TrajectoryFileError
from jampin.files.trajectory_csv import MAX_SAMPLES, MAX_VALUES

MAX_NPZ_BYTES = 256 * 2**20
"""Largest NPZ trajectory file [bytes] (256 MiB: the :data:`MAX_VALUES` numbers as float64, and room)."""
MAX_DIRECTORY_BYTES = 2**20
"""Largest zip central directory [bytes]: zipfile makes one object per entry it lists."""
MAX_NAMES_BYTES = 2**20
"""Largest ``names`` array [bytes of data]."""
ARRAYS = ("t", "q", "names")
_LIMITS = {"t": MAX_SAMPLES, "q": MAX_VALUES}  # elements
_HEADERS = {(1, 0): npy.read_array_header_1_0, (2, 0): npy.read_array_header_2_0}
_END = b"PK\x05\x06"  # end of central directory record (22 bytes, then a comment of up to 65535)
_ZIP64_LOCATOR = b"PK\x06\x07"
_UNREADABLE = (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError, NotImplementedError, RuntimeError)


def read_npz_arrays(path: Path, data: bytes) -> dict[str, np.ndarray]:
    """The arrays ``t``, ``q``, ``names`` of the ``.npz`` file ``path`` whose bytes are ``data``
    (at most ``MAX_NPZ_BYTES``; each array as stored: shape and dtype are unchecked).

    Raises:
        TrajectoryFileError: not a readable zip, an array missing, or a header over the limits.
    """
    if not data:
        raise TrajectoryFileError(path, "is empty: expected a .npz archive with arrays t, q, names")
    _check_directory(path, data)
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            members = {info.filename.removesuffix(".npy"): info for info in archive.infolist()}
            missing = [key for key in ARRAYS if key not in members]
            if missing:
                raise TrajectoryFileError(
                    path, f"has no array(s) {missing}; it has {sorted(members)}; expected {', '.join(ARRAYS)}"
                )
            return {key: _read_member(path, archive, members[key], key) for key in ARRAYS}
    except TrajectoryFileError:  # a ValueError too
        raise
    except _UNREADABLE as error:
        raise TrajectoryFileError(path, f"is not a readable .npz archive ({error})") from None


def _check_directory(path: Path, data: bytes) -> None:
    """Refuse a file without a zip end record, or whose central directory is over the limit."""
    tail = data[max(0, len(data) - 22 - 65535):]
    at = tail.rfind(_END)
    if at < 0 or len(tail) - at < 22:
        raise TrajectoryFileError(path, "is not a readable .npz archive (no zip end record: not a zip file, or truncated)")
    directory = struct.unpack_from("<L", tail, at + 12)[0]
    if directory > MAX_DIRECTORY_BYTES or tail[max(0, at - 20) : at - 16] == _ZIP64_LOCATOR:
        raise TrajectoryFileError(
            path, f"is not a readable .npz archive (its zip directory is over the limit of {MAX_DIRECTORY_BYTES} bytes)"
        )


def _read_member(path: Path, archive: zipfile.ZipFile, info: zipfile.ZipInfo, key: str) -> np.ndarray:
    """One member's array, its header checked against the limits and the member's size first."""
    limit = MAX_NAMES_BYTES if key == "names" else 16 * _LIMITS[key]
    if info.file_size > limit + 65536:  # data, and the largest .npy header
        raise TrajectoryFileError(
            path, f"declares {info.file_size} bytes uncompressed, more than the limit of {limit} bytes", entry=key
        )
    try:
        with archive.open(info) as member:
            version = npy.read_magic(member)
            if version not in _HEADERS:
                raise TrajectoryFileError(path, f"has .npy format version {version}; readable: 1.0, 2.0", entry=key)
            shape, fortran, dtype = _HEADERS[version](member)
            start = member.tell()
            count = _check_header(path, key, shape, dtype)
            claimed = count * dtype.itemsize
            if claimed != info.file_size - start:
                raise TrajectoryFileError(
                    path, f"its header claims shape {shape} of {dtype} ({claimed} bytes), the member holds "
                    f"{info.file_size - start} bytes", entry=key,
                )
            data = member.read(claimed)
    except TrajectoryFileError:
        raise
    except _UNREADABLE as error:
        raise TrajectoryFileError(path, f"is not a readable .npy array ({error})", entry=key) from None
    if len(data) != claimed:
        raise TrajectoryFileError(path, f"is truncated: {len(data)} of {claimed} bytes", entry=key)
    return np.frombuffer(data, dtype=dtype).reshape(shape, order="F" if fortran else "C")


def _check_header(path: Path, key: str, shape: tuple[int, ...], dtype: np.dtype) -> int:
    """The number of elements of a header's array, refused if over the limits, pickled or without size."""
    if dtype.hasobject:
        raise TrajectoryFileError(path, "holds Python objects (pickled data), which are never loaded", entry=key)
    if any(n < 0 for n in shape) or dtype.itemsize == 0:
        raise TrajectoryFileError(path, f"has an invalid header: shape {shape}, dtype {dtype}", entry=key)
    count = math.prod(shape)
    if key == "names":
        if count * dtype.itemsize > MAX_NAMES_BYTES:
            raise TrajectoryFileError(path, f"holds {count * dtype.itemsize} bytes, more than the limit of {MAX_NAMES_BYTES}", entry=key)
    elif count > _LIMITS[key]:
        raise TrajectoryFileError(
            path, f"its header claims {count} elements (shape {shape}), more than the limit of {_LIMITS[key]}", entry=key
        )
    return count
