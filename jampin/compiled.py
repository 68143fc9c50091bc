"""numba kernels compiled once and cached on disk, with a cache that cannot break a run.

Every kernel of the package is declared with :func:`kernel` (``numba.njit`` with its
options) instead of ``njit(cache=True)``. Its disk cache is numba's own per-function cache
(the same folders: ``__pycache__`` next to the module, or ``NUMBA_CACHE_DIR``), with two
changes (:class:`CheckedCache`):

* every index and data file starts with the SHA-256 of the rest, checked before anything in
  it is unpickled, so a truncated, overwritten or bit-flipped file is never loaded (numba's
  own files have no check: a flipped bit in object code would run);
* a file that cannot be read, for any reason, is a cache miss: the function's index is
  removed, the kernel is compiled again and saved, and one :class:`CacheWarning` per process
  says so (the command prints it as one line, ``jampin: warning: ...``). The verdicts are those of a fresh compile; only the run is slower.

The files are named ``<function>-<line>.pyXY.jampin.nbi`` / ``.jampin.<n>.nbc``, so numba's
unchecked files of the same functions are never read.

A kernel called from another kernel is compiled for the plain types of its arguments, never for
their literal values (:func:`plain_calls`): numba would otherwise compile one more
specialisation per constant a call site passes (``True`` and ``False``, ``1`` and ``-1``), and
a fresh install pays for each (``benchmarks/first_run.py`` lists them). For the
same reason the kernels copy arrays element by element, never ``a[i] = b`` or ``a[:, :k] = b``
from an array: numba compiles an error message for a slice copy of mismatched shapes, in its
string machinery, for each caller — seconds of a fresh install, for an error that cannot occur.
"""

from __future__ import annotations

import hashlib
import io
import os
import pickle
import warnings
from collections.abc import Callable
from typing import Any

from numba import njit
from numba.core import types
from numba.core.caching import FunctionCache, IndexDataCacheFile

DIGEST = hashlib.sha256().digest_size  # bytes of SHA-256 in front of every cache file

_warned: list[str] = []  # the first unreadable cache folder of this process (one warning per process)


class CacheWarning(RuntimeWarning):
    """A compiled-kernel cache file could not be read (the kernel was compiled again) or written."""


class CorruptCacheFile(Exception):
    """A cache file whose SHA-256 does not match its content (truncated or altered)."""


def kernel(**options: Any) -> Callable[[Callable], Any]:
    """``numba.njit(**options)`` with the checked disk cache of :class:`CheckedCache`."""

    def decorate(function: Callable) -> Any:
        dispatcher = njit(**options)(function)
        dispatcher._cache = CheckedCache(dispatcher.py_func)  # what cache=True sets, checked
        dispatcher.get_call_template = plain_calls(dispatcher.get_call_template)
        return dispatcher

    return decorate


def plain_calls(get_call_template: Callable) -> Callable:
    """A dispatcher's ``get_call_template`` (how a kernel's call from another kernel is typed and
    compiled) on the arguments' plain types: ``Literal[bool](True)`` becomes ``bool``,
    ``Literal[int](1)`` ``int64``, so one compiled specialisation serves every constant."""

    def plain(args: tuple, kws: dict) -> Any:
        return get_call_template(tuple(types.unliteral(a) for a in args),
                                 {name: types.unliteral(a) for name, a in kws.items()})

    return plain


def _checked(content: bytes, path: str) -> bytes:
    """``content`` without its leading SHA-256, or :class:`CorruptCacheFile` if it does not match."""
    digest, body = content[:DIGEST], content[DIGEST:]
    if len(digest) != DIGEST or hashlib.sha256(body).digest() != digest:
        raise CorruptCacheFile(f"{path}: SHA-256 does not match its content")
    return body


class CheckedFiles(IndexDataCacheFile):
    """numba's index and data files of one function, each prefixed by the SHA-256 of its content."""

    def __init__(self, cache_path: str, filename_base: str, source_stamp: object) -> None:
        super().__init__(cache_path=cache_path, filename_base=filename_base, source_stamp=source_stamp)
        self._index_name = f"{filename_base}.jampin.nbi"
        self._index_path = os.path.join(cache_path, self._index_name)
        self._data_name_pattern = f"{filename_base}.jampin.{{number:d}}.nbc"

    def _write(self, path: str, body: bytes) -> None:
        with self._open_for_write(path) as file:  # numba's: a temporary file, then os.replace
            file.write(hashlib.sha256(body).digest() + body)

    def _read(self, path: str) -> bytes:
        with open(path, "rb") as file:
            return _checked(file.read(), path)

    def _save_index(self, overloads: dict) -> None:
        self._write(self._index_path, pickle.dumps(self._version, protocol=-1)
                    + self._dump((self._source_stamp, overloads)))

    def _load_index(self) -> dict:
        try:
            body = self._read(self._index_path)
        except FileNotFoundError:
            return {}
        version, stamp, overloads = _index_parts(body)
        if version != self._version or stamp != self._source_stamp:
            return {}  # another numba, or an edited source: stale, overwritten later
        return overloads

    def _save_data(self, name: str, data: object) -> None:
        self._write(self._data_path(name), self._dump(data))

    def _load_data(self, name: str) -> object:
        return pickle.loads(self._read(self._data_path(name)))

    def discard(self) -> None:
        """Remove the index (its data files are then unreferenced, and overwritten later)."""
        try:
            os.unlink(self._index_path)
        except FileNotFoundError:
            pass


def _index_parts(body: bytes) -> tuple[object, object, dict]:
    """The numba version, the source stamp and the overloads of a checked index file's body."""
    stream = io.BytesIO(body)
    version = pickle.load(stream)
    stamp, overloads = pickle.loads(stream.read())
    return version, stamp, overloads


class CheckedCache(FunctionCache):
    """numba's per-function cache on :class:`CheckedFiles`; an unreadable file is a cache miss."""

    def __init__(self, py_func: Callable) -> None:
        super().__init__(py_func)
        self._cache_file = CheckedFiles(
            self._cache_path, self._impl.filename_base, self._impl.locator.get_source_stamp()
        )

    def load_overload(self, sig: object, target_context: object) -> object:
        try:
            return super().load_overload(sig, target_context)
        except Exception as error:  # any unreadable file (not an interrupt): compile again
            self._unusable(error, "could not be read", "compiled again")
            return None

    def save_overload(self, sig: object, data: object) -> None:
        try:
            super().save_overload(sig, data)
        except Exception as error:  # e.g. an index made unreadable since it was loaded, a full disk
            self._unusable(error, "could not be written", "compiled, not cached")

    def _unusable(self, error: Exception, what: str, then: str) -> None:
        self._cache_file.discard()
        if not _warned:
            _warned.append(self._cache_path)
            warnings.warn(
                f"the compiled-kernel cache in {self._cache_path} {what} "
                f"({type(error).__name__}); its kernels are {then}",
                CacheWarning,
                stacklevel=2,
            )
