"""Errors raised by jampin for bad input.

A verdict is never an exception (see :class:`jampin.result.JamResult`); these
errors mean the question itself was malformed. Every error keeps the offending
values as attributes and its message names them.
"""

from __future__ import annotations

from collections.abc import Iterable


class JampinError(Exception):
    """Base class of every error jampin raises on purpose.

    Errors pickle with their fields, so that an error raised in a worker
    process (see :mod:`jampin.executor`) reaches the caller unchanged.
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


class ContactError(JampinError, ValueError):
    """A contact is malformed or inconsistent with the configuration.

    Attributes:
        contact: the name of the contact at fault.
    """

    def __init__(self, contact: str, message: str) -> None:
        self.contact = contact
        super().__init__(f"contact {contact!r}: {message}")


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


def note_configuration(error: Exception, configuration: int | None) -> Exception:
    """``error``, with a note naming the batch configuration it is about (if any)."""
    if configuration is not None and hasattr(error, "add_note"):
        error.add_note(f"(in configuration {configuration} of the batch)")
    return error
