"""Errors raised by jampin for bad input: every one of them, in this module.

A verdict is never an exception (see :class:`jampin.analysis.result.JamResult`); these
errors mean the question itself was malformed. Every error keeps the offending
values as attributes and its message names them. (Two signals never reach a user
as such: a scene-file expression's ``ExpressionError`` becomes a :class:`SceneFileError`,
and the command's ``UsageError`` becomes exit 2 with one line.)
"""

from __future__ import annotations

import reprlib
from collections.abc import Iterable
from pathlib import Path


class JampinError(Exception):
    """Base class of every error jampin raises on purpose.

    Errors pickle with their fields, so that an error raised in a worker
    process (see :mod:`jampin.plan.executor`) reaches the caller unchanged.
    """

    def __reduce__(self) -> tuple[object, ...]:
        return _rebuild, (type(self), self.args, self.__dict__)


def _rebuild(cls: type, args: tuple, fields: dict) -> JampinError:
    """An error of class ``cls`` with ``args`` and ``fields``, without calling its ``__init__``."""
    error = cls.__new__(cls)
    error.args = args
    error.__dict__.update(fields)
    return error


class UnknownNameError(JampinError, KeyError):
    """A frame, joint, geometry or contact name that does not exist.

    Attributes:
        kind: what was looked up ("joint", "frame or joint", "geometry", ...).
        name: the name that was given.
        valid: the names that would have been accepted.
    """

    def __init__(self, kind: str, name: str, valid: Iterable[str], where: str = "") -> None:
        self.kind = kind
        self.name = name
        self.valid = sorted(valid)
        self.where = where
        place = f" in {where}" if where else ""
        super().__init__(
            f"unknown {kind} {name!r}{place}; valid names are: {', '.join(self.valid)}"
        )

    def __str__(self) -> str:  # KeyError would quote the message otherwise
        return str(self.args[0])


class RoleError(JampinError):
    """The role partition of the velocity coordinates is incomplete or inconsistent."""


class InputError(JampinError, ValueError):
    """A vector, scalar or option has the wrong size, sign or value.

    Attributes:
        what: the argument or item at fault.
    """

    def __init__(self, what: str, message: str) -> None:
        self.what = what
        super().__init__(f"{what}: {message}")


class OutputError(InputError):
    """An output folder (``--out``) that cannot take the run's files: a file, not a folder;
    unwritable; or full.

    Attributes:
        path: the folder (or the file in it) at fault.
        reason: what is wrong, e.g. ``No space left on device``.
    """

    def __init__(self, path: Path | str, reason: str) -> None:
        self.path, self.reason = str(path), reason
        super().__init__(f"--out {self.path}", reason)


class ContactError(JampinError, ValueError):
    """A contact is malformed or inconsistent with the configuration.

    Attributes:
        contact: the name of the contact at fault.
    """

    def __init__(self, contact: str, message: str) -> None:
        self.contact = contact
        super().__init__(f"contact {contact!r}: {message}")


class NotTouchingError(ContactError):
    """The two objects of a contact are apart, or penetrate, by more than the touch tolerance.

    Attributes:
        contact: the contact (or contact pair) name.
        distance: signed distance [m] (negative: penetration).
        tolerance: the touch tolerance it exceeds [m].
        setting: the parameter that sets that tolerance, as the message names it.
    """

    def __init__(self, contact: str, message: str, distance: float, tolerance: float, setting: str) -> None:
        self.distance, self.tolerance, self.setting = distance, tolerance, setting
        super().__init__(contact, message)


class NoSlipError(ContactError):
    """A contact declared sliding does not slip under the plan (docs/theory.md §3).

    Attributes:
        contact: the contact's name.
        tangential_speed: relative tangential speed at the contact in [m/s].
    """

    def __init__(self, contact: str, tangential_speed: float, speed_scale: float) -> None:
        self.tangential_speed = tangential_speed
        self.speed_scale = speed_scale
        super().__init__(
            contact,
            f"declared sliding but the plan gives it a tangential speed of "
            f"{tangential_speed:.3g} m/s (speed scale {speed_scale:.3g} m/s): it does not slip; "
            "declare it rolling or change the plan",
        )


class PlanarSystemError(JampinError):
    """A planar system was asked for a 3D analysis, or a 3D one for a planar analysis.

    Attributes:
        plane_normal: the world direction the motion is confined against, shape (3,).
    """

    def __init__(self, message: str, plane_normal: object = None) -> None:
        self.plane_normal = plane_normal
        super().__init__(message)


class UrdfError(InputError):
    """A URDF that jampin refuses to hand to Pinocchio (too large, unsound numbers, missing meshes).

    Attributes:
        path: the URDF file.
    """

    def __init__(self, path: object, message: str) -> None:
        self.path = path
        super().__init__(f"URDF {str(path)!r}", message)


class PenetrationError(JampinError, ValueError):
    """Two collision objects that no contact declares penetrate: the geometry contradicts the contacts.

    Attributes:
        object_a, object_b: the geometry object names.
        depth: penetration depth [m] (> 0).
        tolerance: the touch tolerance it exceeds [m].
    """

    def __init__(self, object_a: str, object_b: str, depth: float, tolerance: float) -> None:
        self.object_a, self.object_b = object_a, object_b
        self.depth, self.tolerance = depth, tolerance
        super().__init__(
            f"collision objects {object_a!r} and {object_b!r} penetrate by {depth:.6g} m (touch "
            f"tolerance {tolerance:g} m) but are not a declared contact: the analysis would ignore "
            "the force between them; declare the contact, move the bodies apart, or list the pair "
            "in ignored_pairs if it is not a real contact"
        )


class WorkerError(JampinError):
    """Work sent to an executor was lost: a worker process died and could not be replaced.

    Attributes:
        chunk: index of the chunk that was lost.
        done: how many chunks had completed.
        total: how many chunks there were.
    """

    def __init__(self, chunk: int, done: int, total: int, cause: str) -> None:
        self.chunk = chunk
        self.done = done
        self.total = total
        super().__init__(
            f"chunk {chunk} of {total} was lost ({done} done): {cause}"
        )


MISSING = object()


def quoting() -> reprlib.Repr:
    """How an offending value is quoted in a message: bounded in length and depth, whatever the value."""
    shown = reprlib.Repr()
    shown.maxlevel, shown.maxlist, shown.maxtuple, shown.maxdict = 3, 8, 8, 8
    shown.maxstring, shown.maxlong, shown.maxother = 120, 40, 120
    return shown


SHOWN = quoting()


class SceneFileError(InputError):
    """A scene file that cannot be read, or whose content is wrong.

    Attributes:
        file: path of the scene file.
        key: dotted key at fault, e.g. ``contacts[2].mu`` (empty for the whole file).
        message: what is wrong, with the value and the valid choices.
        value: the offending value (None if the key is missing).
        valid: the valid choices, if there is a finite list of them.
    """

    def __init__(
        self,
        file: Path | str,
        key: str,
        message: str,
        value: object = MISSING,
        valid: Iterable[str] | None = None,
    ) -> None:
        self.file = str(file)
        self.key = key
        self.value = None if value is MISSING else value
        self.valid = None if valid is None else list(valid)
        text = message
        if value is not MISSING:
            text += f" (got {SHOWN.repr(value)})"
        if self.valid is not None:
            text += f"; valid: {', '.join(self.valid)}"
        self.message = text
        super().__init__(f"{self.file}: {key}" if key else self.file, text)


class SceneTextError(SceneFileError):
    """A scene file's text whose SHA-256 is not the one it was read with: refused, never analysed.

    The text of a scene file travels to the workers of a sweep with the SHA-256 of the
    bytes read (:class:`jampin.files.scene_source.SceneSource`); a text altered on its way
    (or by hand) is refused.

    Attributes:
        file: path of the scene file the text was read from.
        expected: the SHA-256 of the bytes read, as hex.
        actual: the SHA-256 of the text received, as hex.
    """

    def __init__(self, file: Path | str, expected: str, actual: str) -> None:
        self.expected, self.actual = expected, actual
        super().__init__(
            file, "", f"the scene text received has SHA-256 {actual}, not the {expected} of the "
            "file as read: it was altered on its way, refused",
        )


class TrajectoryFileError(InputError):
    """A trajectory file that cannot be read, or whose content is wrong.

    Attributes:
        file: path of the file.
        line: 1-based line of a CSV file (None for the whole file or an NPZ file).
        column: the column (coordinate name, or ``t``) at fault, or None.
        entry: the NPZ array entry at fault, e.g. ``q[3, 2]``, or None.
    """

    def __init__(
        self, file: Path | str, message: str, line: int | None = None, column: str | None = None,
        entry: str | None = None,
    ) -> None:
        self.file, self.line, self.column, self.entry = str(file), line, column, entry
        where = [self.file]
        if line is not None:
            where.append(f"line {line}")
        if entry is not None:
            where.append(entry)
        if column is not None:
            where.append(f"column {column!r}")
        super().__init__(", ".join(where), message)


class ViewerUnavailableError(JampinError, ImportError):
    """The browser view needs packages that are not installed (the ``view`` extra)."""

    def __init__(self, missing: str) -> None:
        self.missing = missing
        super().__init__(
            f"the browser view needs {missing}, which is not installed: "
            "pip install 'jampin[view]' (viser)"
        )


def note_configuration(error: Exception, configuration: int | None) -> Exception:
    """``error``, with a note naming the batch configuration it is about (if any)."""
    if configuration is not None and hasattr(error, "add_note"):
        error.add_note(f"(in configuration {configuration} of the batch)")
    return error
