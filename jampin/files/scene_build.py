"""Building a scene file's analyzer: contacts, contact pairs, roles and ``[analysis]``.

:func:`build_scene` reads everything but ``[plan]`` and ``[sweep]`` at given
parameter values and returns the :class:`BuiltScene` (analyzer and model);
errors of the core are attributed to the section they are about.
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from jampin.analysis.analyzer import JamAnalyzer
from jampin.contacts.contact import Contact, ContactSource, Mode, VertexFaceContact, resolve_body
from jampin.contacts.frames import PLANES
from jampin.exceptions import ContactError, JampinError, RoleError, SceneFileError
from jampin.files.scene_reader import Reader
from jampin.files.scene_robot import read_robot
from jampin.geometry.geometry_contacts import (
    MAX_PAIR_POINTS,
    MESH_POLICIES,
    ContactPair,
    GeometryContacts,
)
from jampin.robots.models import Robot
from jampin.roles import Role
from jampin.tolerances import TOUCH, Tolerances

CONTACT_KINDS = ("vertex-face", "fixed")


@dataclass(frozen=True)
class BuiltScene:
    """What a scene file builds at given parameter values.

    Attributes:
        analyzer: the analyzer of the scene.
        robot: the composed model with its collision geometry and reference configurations.
    """

    analyzer: JamAnalyzer
    robot: Robot


def build_scene(top: Reader, name: str) -> BuiltScene:
    """The analyzer of the document ``top`` (a reader with the parameter values set).

    Args:
        top: reader of the whole document; its ``used`` set collects the parameters read.
        name: the scene's name.

    Raises:
        SceneFileError: a key of ``robot``, ``workpieces``, ``environment``,
            ``contacts``, ``contact_pairs``, ``roles`` or ``analysis`` is wrong.
    """
    analysis = top.child("analysis", {})
    analysis.check_keys(
        ("plane", "touch_tolerance", "meshes", "tolerances", "check_undeclared", "ignored_pairs")
    )
    plane = read_plane(analysis)
    robot = read_robot(top, name)
    model = robot.model
    contacts = read_contacts(top, model)
    pairs = read_pairs(top)
    if pairs:
        meshes = analysis.string("meshes", MESH_POLICIES, "refuse")
        if meshes == "refuse":
            refuse_meshes(top, pairs, robot.geometry)
        origin = f"[analysis] touch_tolerance of {top.file.name}"
        if "touch_tolerance" not in analysis.table:
            origin += f" (absent: the default {TOUCH:g} m)"
        contacts.append(
            GeometryContacts(
                robot.geometry,
                pairs,
                touch_tolerance(analysis, TOUCH),
                plane,
                meshes,
                check_undeclared=analysis.boolean("check_undeclared", True),
                ignored_pairs=read_ignored_pairs(analysis, robot.geometry),
                tolerance_origin=origin,
            )
        )
    if not contacts:
        raise top.error(
            "contacts", "the scene has no contact; add [[contacts]] or [[contact_pairs]]"
        )
    roles = read_roles(top.child("roles"), model)
    tolerances = read_tolerances(analysis.child("tolerances", {}))
    try:
        analyzer = JamAnalyzer(model, contacts, roles, plane, tolerances)
    except JampinError as error:
        section = section_of(error, {pair.name for pair in pairs})
        raise SceneFileError(top.file, section, str(error)) from None
    return BuiltScene(analyzer, robot)


def touch_tolerance(reader: Reader, default: float | None) -> float | None:
    """``touch_tolerance`` of a table [m]: a finite length > 0 (``default`` if absent)."""
    if "touch_tolerance" not in reader.table:
        return default
    value = reader.number("touch_tolerance")
    if not value > 0.0:
        raise reader.number_error("touch_tolerance", "must be a length > 0 [m]", value)
    return value


def read_ignored_pairs(analysis: Reader, geometry: pin.GeometryModel) -> tuple[tuple[str, str], ...]:
    """``ignored_pairs = ["A/B", ...]``: collision object pairs left out of the undeclared-pair check."""
    names = {g.name for g in geometry.geometryObjects}
    pairs = []
    listed = analysis.raw("ignored_pairs", [])
    if not isinstance(listed, list):
        raise analysis.error("ignored_pairs", "must be an array of 'objectA/objectB' strings", listed)
    for i, text in enumerate(listed):
        key = f"ignored_pairs[{i}]"
        parts = text.split("/") if isinstance(text, str) else []
        if len(parts) != 2:
            raise analysis.error(key, f"must be a string 'objectA/objectB', got {text!r}")
        for part in parts:
            if part not in names:
                raise analysis.error(key, f"unknown collision object {part!r}; known: {', '.join(sorted(names))}")
        pairs.append((parts[0], parts[1]))
    return tuple(pairs)


def read_pairs(top: Reader) -> list[ContactPair]:
    """The ``[[contact_pairs]]``: contacts that coal finds between two collision objects."""
    pairs = []
    for entry in top.children("contact_pairs"):
        entry.check_keys(
            ("name", "a", "b", "mu", "mode", "points", "point_names", "anchors", "touch_tolerance"),
            required=("name", "a", "b", "mu", "mode"),
        )
        modes = [m.value for m in Mode]
        raw_mode = entry.raw("mode")
        if isinstance(raw_mode, list):
            mode = tuple(entry.child_value_string(raw_mode, "mode", modes))
        else:
            mode = entry.string("mode", modes)
        mu = friction_coefficient(entry)
        points = entry.raw("points", None)
        if points is not None and points != "face" and (
            isinstance(points, bool) or not isinstance(points, int) or not 1 <= points <= MAX_PAIR_POINTS
        ):
            raise entry.error("points", f'must be an integer from 1 to {MAX_PAIR_POINTS} or "face"', points)
        names = entry.raw("point_names", None)
        if names is not None and (
            not isinstance(names, list) or not all(isinstance(n, str) for n in names)
        ):
            raise entry.error("point_names", "must be an array of strings", names)
        anchors = None
        if "anchors" in entry.table:
            raw = entry.raw("anchors")
            if not isinstance(raw, list):
                raise entry.error(
                    "anchors", "must be an array of [x, y, z] points in object b's frame", raw
                )
            anchors = np.array(
                [entry.numbers_value(a, f"anchors[{i}]", 3) for i, a in enumerate(raw)]
            )
        pairs.append(
            ContactPair(
                entry.string("name"),
                entry.string("a"),
                entry.string("b"),
                mu,
                mode,
                points,
                None if names is None else tuple(names),
                anchors,
                touch_tolerance(entry, None),
            )
        )
    return pairs


def refuse_meshes(top: Reader, pairs: list[ContactPair], geometry: pin.GeometryModel) -> None:
    """Refuse a contact pair on a mesh object, telling how a scene file allows its convex hull."""
    for i, pair in enumerate(pairs):
        for side, name in (("a", pair.object_a), ("b", pair.object_b)):
            if not geometry.existGeometryName(name):
                continue  # reported by the analyzer, with the names there are
            shape = geometry.geometryObjects[geometry.getGeometryId(name)].geometry
            if isinstance(shape, coal.BVHModelBase):
                raise top.error(
                    f"contact_pairs[{i}].{side}",
                    f"object {name!r} is a mesh ({type(shape).__name__}); coal gives meshes no "
                    "signed distance, so penetration cannot be checked. Add meshes = "
                    '"convex-hull" to [analysis] to use its convex hull (only right for a '
                    "convex part), or model the part with primitives (box, sphere, cylinder)",
                    name,
                )


def read_contacts(top: Reader, model: pin.Model) -> list[ContactSource]:
    """The explicit ``[[contacts]]``, with distinct names."""
    contacts: list[ContactSource] = []
    names: dict[str, str] = {}
    for entry in top.children("contacts"):
        contact = read_contact(entry, model)
        if contact.name in names:
            raise entry.error("name", f"repeats the name of {names[contact.name]}", contact.name)
        names[contact.name] = entry.key
        contacts.append(contact)
    return contacts


def read_contact(entry: Reader, model: pin.Model) -> ContactSource:
    """One ``[[contacts]]`` entry: a vertex-face contact or a fixed contact point [m]."""
    kind = entry.string("kind", CONTACT_KINDS)
    common = ("name", "kind", "mode", "mu")
    if kind == "vertex-face":
        entry.check_keys(
            common
            + (
                "vertex_body",
                "vertex",
                "face_body",
                "face_normal",
                "face_point",
                "touch_tolerance",
            ),
            required=common + ("vertex_body", "vertex", "face_body", "face_normal"),
        )
    else:
        entry.check_keys(
            common + ("body_a", "body_b", "point", "normal"),
            required=common + ("body_a", "body_b", "point", "normal"),
        )
    name = entry.string("name")
    mode = entry.string("mode", [m.value for m in Mode])
    mu = friction_coefficient(entry)
    if kind == "vertex-face":
        for key in ("vertex_body", "face_body"):
            check_body(model, entry, key)
        return VertexFaceContact(
            name,
            entry.string("vertex_body"),
            tuple(entry.numbers("vertex", 3)),
            entry.string("face_body"),
            tuple(entry.unit("face_normal")),
            mode,
            mu,
            None if "face_point" not in entry.table else tuple(entry.numbers("face_point", 3)),
            entry.number("touch_tolerance", TOUCH),
        )
    for key in ("body_a", "body_b"):
        check_body(model, entry, key)
    return Contact(
        name,
        entry.string("body_a"),
        entry.string("body_b"),
        tuple(entry.numbers("point", 3)),
        tuple(entry.unit("normal")),
        mode,
        mu,
    )


def friction_coefficient(entry: Reader) -> float:
    """The friction coefficient μ ≥ 0 at ``mu`` of a contact entry."""
    mu = entry.number("mu")
    if mu < 0:
        raise entry.number_error("mu", "a friction coefficient must be >= 0", mu)
    return mu


def check_body(model: pin.Model, reader: Reader, key: str) -> None:
    """Refuse a body name at ``key`` that is no joint or frame of ``model``."""
    name = reader.string(key)
    try:
        resolve_body(model, name, reader.where(key))
    except JampinError as error:
        raise reader.error(
            key, "no body (joint or frame) of this name", name, error.valid
        ) from None


def read_roles(roles: Reader, model: pin.Model) -> dict[str, str]:
    """``[roles]``: the role of each named joint (passive, effort or position)."""
    joints = [model.names[j] for j in range(1, model.njoints) if model.joints[j].nv > 0]
    choices = [r.value for r in Role]
    for name in roles.table:
        if name not in joints:
            raise roles.error(name, "no joint with velocity coordinates of this name", name, joints)
    return {name: roles.string(name, choices) for name in roles.table}


def read_plane(analysis: Reader) -> str | tuple[float, ...] | None:
    """``[analysis] plane``: a named plane, a unit normal, or None for a 3D analysis."""
    if "plane" not in analysis.table:
        return None
    value = analysis.raw("plane")
    if isinstance(value, str):
        return analysis.string("plane", sorted(PLANES))
    return tuple(analysis.unit("plane"))


def read_tolerances(reader: Reader) -> Tolerances:
    """``[analysis.tolerances]``: any field of :class:`Tolerances`."""
    fields = list(Tolerances.__dataclass_fields__)
    reader.check_keys(fields)
    values = {}
    for key in reader.table:
        if key == "require_exact":
            values[key] = reader.boolean(key)
        else:
            values[key] = reader.number(key)
    try:
        return Tolerances(**values)
    except ValueError as error:  # a relation between tolerances (e.g. residual < margin)
        raise reader.error(next(iter(values), ""), str(error), dict(reader.table)) from None


def section_of(error: JampinError, pair_names: set[str]) -> str:
    """The section of the scene file an error of the core is about."""
    if isinstance(error, RoleError):
        return "roles"
    if isinstance(error, ContactError):
        return "contact_pairs" if error.contact in pair_names else "contacts"
    if "contact pair" in getattr(error, "where", ""):
        return "contact_pairs"
    return "scene"
