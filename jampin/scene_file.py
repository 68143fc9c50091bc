"""Scene files: a whole jamming question in one TOML file.

A scene file names the robot (a URDF, a URDF bundled with jampin, or an
example-robot-data robot), the contacts and their modes and friction, the
role of every joint, the plan (configuration, planned velocities, efforts)
and optionally a sweep. ``docs/cli.md`` describes every section and key;
the bundled files in ``jampin/scenes/files/`` are worked examples.

Any numeric value may be a number or a string with arithmetic over the
file's ``[parameters]`` (see :mod:`jampin.scene_expression`), so one file
describes a family of plans: ``jampin sweep`` varies one parameter.

Every mistake is a :class:`SceneFileError` that quotes the file and the key,
gives the offending value and lists the valid choices.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import coal
import numpy as np
import pinocchio as pin

from .analyzer import JamAnalyzer
from .contact import Contact, ContactSource, Mode, VertexFaceContact, resolve_body
from .exceptions import ContactError, InputError, JampinError, RoleError
from .geometry import MESH_POLICIES, ContactPair, GeometryContacts
from .result import JamResult
from . import robots
from .robots import (
    JOINT_TYPES,
    Obstacle,
    Primitive,
    Robot,
    Workpiece,
    compose_scene,
    load_robot,
    load_urdf,
)
from .roles import Role
from .scene_expression import RESERVED, ExpressionError, evaluate
from .scenes.scene import PlanPoint, urdf_path
from .stability import PLANES
from .tolerances import Tolerances

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

FORMAT = 1
CONFIGURATION = "configuration"
SECTIONS = {
    "scene": "name, description and format of the file",
    "parameters": "named numbers that values elsewhere may use",
    "robot": "the model: urdf, bundled_urdf or example_robot_data; placement, gravity",
    "workpieces": "bodies on free-flyer or planar joints ([[workpieces]]: a shape or a URDF)",
    "environment": "fixed geometry ([[environment]]: box, cylinder, sphere or halfspace)",
    "contacts": "explicit contacts ([[contacts]], kind vertex-face or fixed)",
    "contact_pairs": "contacts found by coal on collision geometry ([[contact_pairs]])",
    "roles": "role of each joint: passive, effort or position",
    "analysis": "plane of a planar analysis; touch_tolerance, meshes; tolerances",
    "plan": "configuration q, planned velocities v, efforts tau, jammed joints",
    "sweep": "a parameter and its range or values, or a list of configurations",
}
CONTACT_KINDS = ("vertex-face", "fixed")
PLAN_KEYS = ("q", "v", "tau", "jammed")
SHAPES = {
    "box": "size = [lx, ly, lz]",
    "cylinder": "size = [radius, length]",
    "sphere": "size = [radius]",
}
ENVIRONMENT_SHAPES = tuple(SHAPES) + ("halfspace",)
_MISSING = object()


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
        value: object = _MISSING,
        valid: Iterable[str] | None = None,
    ) -> None:
        self.file = str(file)
        self.key = key
        self.value = None if value is _MISSING else value
        self.valid = None if valid is None else list(valid)
        text = message
        if value is not _MISSING:
            text += f" (got {value!r})"
        if self.valid is not None:
            text += f"; valid: {', '.join(self.valid)}"
        self.message = text
        super().__init__(f"{self.file}: {key}" if key else self.file, text)


@dataclass
class Reader:
    """Typed access to one table of a scene file; every error quotes file and key.

    Attributes:
        file: the scene file's path.
        key: dotted key of this table ("" for the document).
        table: the table's content.
        parameters: parameter values for expressions.
        used: names of the parameters read so far (added to).
    """

    file: Path
    key: str
    table: Mapping[str, Any]
    parameters: Mapping[str, float]
    used: set[str]

    def where(self, key: str) -> str:
        """The dotted key of ``key`` in this table."""
        if not self.key:
            return key
        return f"{self.key}{key}" if key.startswith("[") else f"{self.key}.{key}"

    def error(self, key: str, message: str, value: object = _MISSING, valid=None) -> SceneFileError:
        """A :class:`SceneFileError` at ``key`` of this table."""
        return SceneFileError(self.file, self.where(key), message, value, valid)

    def check_keys(self, allowed: Iterable[str], required: Iterable[str] = ()) -> None:
        """Refuse keys not in ``allowed`` and missing ``required`` ones."""
        allowed = list(allowed)
        for key in self.table:
            if key not in allowed:
                raise self.error(key, "unknown key", valid=allowed)
        for key in required:
            if key not in self.table:
                raise self.error(key, "missing required key", valid=allowed)

    def raw(self, key: str, default: object = _MISSING) -> Any:
        """The value at ``key`` as parsed, or ``default``."""
        if key in self.table:
            return self.table[key]
        if default is _MISSING:
            raise self.error(key, "missing required key")
        return default

    def child(self, key: str, default: object = _MISSING) -> Reader:
        """A reader for the sub-table at ``key``."""
        value = self.raw(key, {} if default is _MISSING else default)
        if key not in self.table and default is _MISSING:
            raise self.error(key, "missing required table")
        if not isinstance(value, Mapping):
            raise self.error(key, "must be a table", value)
        return Reader(self.file, self.where(key), value, self.parameters, self.used)

    def children(self, key: str) -> list[Reader]:
        """Readers for an array of tables (``[[key]]``), empty if absent."""
        value = self.raw(key, [])
        if not isinstance(value, list) or not all(isinstance(v, Mapping) for v in value):
            raise self.error(key, f"must be an array of tables ([[{key}]] entries)", value)
        return [
            Reader(self.file, self.where(f"{key}[{i}]"), v, self.parameters, self.used)
            for i, v in enumerate(value)
        ]

    def number_value(self, value: Any, key: str) -> float:
        """``value`` (a number or an expression string) as a float."""
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise self.error(key, "must be a number or an arithmetic expression string", value)
        if isinstance(value, str):
            try:
                return evaluate(value, self.parameters, self.used)
            except ExpressionError as error:
                raise self.error(key, f"expression {error}", value) from None
        if not math.isfinite(value):
            raise self.error(key, "must be finite", value)
        return float(value)

    def number(self, key: str, default: object = _MISSING) -> float:
        """The number at ``key`` (``default`` if absent and given)."""
        if key not in self.table and default is not _MISSING:
            return default
        return self.number_value(self.raw(key), key)

    def numbers(self, key: str, size: int | None = None, default: object = _MISSING) -> np.ndarray:
        """The array of numbers at ``key``, shape (size,) if ``size`` is given (``default`` if absent)."""
        if key not in self.table and default is not _MISSING:
            return default
        return self.numbers_value(self.raw(key), key, size)

    def numbers_value(self, value: Any, key: str, size: int | None = None) -> np.ndarray:
        """``value`` as an array of numbers, shape (size,) if ``size`` is given."""
        if not isinstance(value, list):
            raise self.error(key, f"must be an array of {size or 'some'} numbers", value)
        if size is not None and len(value) != size:
            raise self.error(key, f"must have {size} numbers, has {len(value)}", value)
        return np.array(
            [self.number_value(v, f"{key}[{i}]") for i, v in enumerate(value)], dtype=float
        )

    def child_value_string(self, values: list, key: str, choices: Sequence[str]) -> list[str]:
        """Each element of the array at ``key`` as one of ``choices``."""
        for i, value in enumerate(values):
            if value not in choices:
                raise self.error(f"{key}[{i}]", "is not a valid choice", value, choices)
        return list(values)

    def string(
        self, key: str, choices: Sequence[str] | None = None, default: object = _MISSING
    ) -> str:
        """The string at ``key``, one of ``choices`` if given (``default`` if absent)."""
        if key not in self.table:
            if default is not _MISSING:
                return default
            raise self.error(key, "missing required key", valid=choices)
        value = self.raw(key)
        if not isinstance(value, str):
            raise self.error(key, "must be a string", value, choices)
        if choices is not None and value not in choices:
            raise self.error(key, "is not a valid choice", value, choices)
        return value


@dataclass(frozen=True)
class SweepSpec:
    """What ``jampin sweep`` varies.

    Attributes:
        parameter: a parameter name, or ``"configuration"`` for a list of configurations.
        values: the parameter values (configuration indices for a list), shape (N,).
    """

    parameter: str
    values: np.ndarray


@dataclass(frozen=True)
class BuiltScene:
    """What a scene file builds at given parameter values.

    Attributes:
        analyzer: the analyzer of the scene.
        robot: the composed model with its collision geometry and reference configurations.
    """

    analyzer: JamAnalyzer
    robot: Robot


class SceneFile:
    """A parsed and checked scene file; builds analyzers and plans from it.

    Args:
        path: where the file is (relative paths inside it are relative to its folder).
        document: the parsed TOML.

    Raises:
        SceneFileError: a section, key or value is wrong.
    """

    def __init__(self, path: Path, document: Mapping[str, Any]) -> None:
        self.path = Path(path)
        self.document = document
        top = self._reader(document, {})
        top.check_keys(SECTIONS, required=("robot", "roles", "plan"))
        scene = top.child("scene", {})
        scene.check_keys(("name", "description", "format"))
        self.name = scene.string("name", default=self.path.stem)
        self.description = scene.string("description", default="")
        version = scene.raw("format", FORMAT)
        if version != FORMAT:
            raise scene.error(
                "format", f"this jampin reads scene files of format {FORMAT}", version
            )
        self.parameters = self._parameters(top.child("parameters", {}))
        with_parameters = self._reader(document, self.parameters)
        self.sweep = (
            self._sweep(with_parameters.child("sweep"), self.parameters)
            if "sweep" in document
            else None
        )
        self.model_parameters: set[str] = set()

    # -- reading ---------------------------------------------------------------

    def _reader(
        self, table: Mapping[str, Any], parameters: Mapping[str, float], used=None
    ) -> Reader:
        return Reader(self.path, "", table, parameters, set() if used is None else used)

    def _parameters(self, reader: Reader) -> dict[str, float]:
        values = {}
        for name, value in reader.table.items():
            if not name.isidentifier() or name in RESERVED or name == CONFIGURATION:
                raise reader.error(
                    name,
                    "a parameter name must be an identifier and not a function, constant or "
                    f"{CONFIGURATION!r}",
                    name,
                    sorted(RESERVED),
                )
            if isinstance(value, (str, bool)) or not isinstance(value, (int, float)):
                raise reader.error(name, "a parameter's default must be a plain number", value)
            values[name] = reader.number_value(value, name)
        return values

    def _sweep(self, reader: Reader, parameters: Mapping[str, float]) -> SweepSpec:
        reader.check_keys(("parameter", "range", "samples", "values", "configurations"))
        if "configurations" in reader.table:
            if set(reader.table) - {"configurations"}:
                raise reader.error(
                    "configurations",
                    "a list of configurations takes no other sweep key",
                    sorted(reader.table),
                )
            configurations = reader.raw("configurations")
            if not isinstance(configurations, list) or not configurations:
                raise reader.error(
                    "configurations", "must be a non-empty array of configurations", configurations
                )
            return SweepSpec(CONFIGURATION, np.arange(len(configurations), dtype=float))
        name = reader.string("parameter", sorted(parameters))
        return SweepSpec(name, sweep_values(reader, "range", "samples", "values"))

    def values(self, overrides: Mapping[str, float] | None = None) -> dict[str, float]:
        """The parameter values: the file's defaults with ``overrides`` applied.

        Raises:
            SceneFileError: an override names no parameter of the file.
        """
        values = dict(self.parameters)
        for name, value in (overrides or {}).items():
            if name not in values:
                raise SceneFileError(
                    self.path, f"parameters.{name}", "no such parameter", name, sorted(values)
                )
            values[name] = float(value)
        return values

    # -- building --------------------------------------------------------------

    def build(self, overrides: Mapping[str, float] | None = None) -> BuiltScene:
        """Load the model and build the analyzer at the given parameter values.

        Records in :attr:`model_parameters` the parameters the analyzer depends on.

        Raises:
            SceneFileError: a key of ``robot``, ``workpieces``, ``environment``,
                ``contacts``, ``contact_pairs``, ``roles`` or ``analysis`` is wrong.
        """
        used: set[str] = set()
        top = self._reader(self.document, self.values(overrides), used)
        analysis = top.child("analysis", {})
        analysis.check_keys(("plane", "touch_tolerance", "meshes", "tolerances"))
        plane = self._plane(analysis)
        robot = self._robot(top)
        model = robot.model
        contacts = self._contacts(top, model)
        pairs = self._pairs(top)
        if pairs:
            contacts.append(
                GeometryContacts(
                    robot.geometry,
                    pairs,
                    analysis.number("touch_tolerance", 1e-6),
                    plane,
                    analysis.string("meshes", MESH_POLICIES, "refuse"),
                )
            )
        if not contacts:
            raise top.error(
                "contacts", "the scene has no contact; add [[contacts]] or [[contact_pairs]]"
            )
        roles = self._roles(top.child("roles"), model)
        tolerances = self._tolerances(analysis.child("tolerances", {}))
        try:
            analyzer = JamAnalyzer(model, contacts, roles, plane, tolerances)
        except JampinError as error:
            section = _section_of(error, {pair.name for pair in pairs})
            raise SceneFileError(self.path, section, str(error)) from None
        self.model_parameters = used
        return BuiltScene(analyzer, robot)

    def analyzer(self, overrides: Mapping[str, float] | None = None) -> JamAnalyzer:
        """The analyzer of :meth:`build`."""
        return self.build(overrides).analyzer

    def _robot(self, top: Reader) -> Robot:
        robot_reader = top.child("robot")
        robot = self._model(robot_reader)
        workpieces = [self._workpiece(entry) for entry in top.children("workpieces")]
        environment = [self._obstacle(entry) for entry in top.children("environment")]
        placement = (
            placement_value(robot_reader, "placement")
            if "placement" in robot_reader.table
            else None
        )
        if workpieces or environment or placement is not None:
            base = robot if placement is None else (robot, placement)
            try:
                robot = compose_scene([base], workpieces, environment, self.name)
            except JampinError as error:
                raise top.error("workpieces", str(error)) from None
        if "locked_joints" in robot_reader.table:
            robot = lock_joints(robot, robot_reader)
        if "gravity" in robot_reader.table:
            robot.model.gravity = pin.Motion(robot_reader.numbers("gravity", 3), np.zeros(3))
        return robot

    def _model(self, robot: Reader) -> Robot:
        sources = ("urdf", "bundled_urdf", "example_robot_data")
        robot.check_keys(
            sources
            + ("package_dirs", "srdf", "root_joint", "placement", "locked_joints", "gravity")
        )
        given = [s for s in sources if s in robot.table]
        if len(given) != 1:
            raise robot.error(
                "", f"give exactly one of {', '.join(sources)}", given or None, sources
            )
        root_joint = robot.string("root_joint", list(JOINT_TYPES), None)
        source = given[0]
        if source == "example_robot_data":
            for key in ("package_dirs", "srdf"):
                if key in robot.table:
                    raise robot.error(
                        key, "only for urdf = ...: example-robot-data robots come with theirs"
                    )
            name = robot.string("example_robot_data")
            try:
                return load_robot(name, root_joint)
            except JampinError as error:
                valid = getattr(error, "valid", None)
                raise robot.error(
                    "example_robot_data", "no such example-robot-data robot", name, valid
                ) from None
        if source == "urdf":
            path = self._file(robot, "urdf")
        else:
            name = robot.string("bundled_urdf")
            try:
                path = urdf_path(name)
            except FileNotFoundError:
                bundled = sorted(
                    p.name
                    for p in resources.files("jampin.urdf").iterdir()
                    if p.name.endswith(".urdf")
                )
                raise robot.error("bundled_urdf", "no such bundled URDF", name, bundled) from None
        dirs = [
            self._folder(robot, f"package_dirs[{i}]", d)
            for i, d in enumerate(robot.raw("package_dirs", []))
        ]
        srdf = self._file(robot, "srdf") if "srdf" in robot.table else None
        try:
            return load_urdf(path, dirs, root_joint, srdf)
        except (RuntimeError, ValueError, FileNotFoundError) as cause:
            raise robot.error(source, f"cannot be loaded: {cause}", robot.raw(source)) from None

    def _file(self, reader: Reader, key: str) -> Path:
        """An existing file named at ``key``, relative to the scene file's folder."""
        path = self.path.parent / reader.string(key)
        if not path.is_file():
            raise reader.error(
                key,
                f"no such file {str(path)!r} (paths are relative to the scene file)",
                reader.raw(key),
            )
        return path

    def _folder(self, reader: Reader, key: str, value: Any) -> Path:
        if not isinstance(value, str):
            raise reader.error(key, "must be a folder path string", value)
        path = self.path.parent / value
        if not path.is_dir():
            raise reader.error(
                key, f"no such folder {str(path)!r} (paths are relative to the scene file)", value
            )
        return path

    def _workpiece(self, entry: Reader) -> Workpiece:
        entry.check_keys(
            ("name", "joint", "placement", "shape", "size", "mass", "urdf", "package_dirs"),
            required=("name",),
        )
        name = entry.string("name")
        joint = entry.string("joint", list(JOINT_TYPES), "free-flyer")
        placement = (
            placement_value(entry, "placement")
            if "placement" in entry.table
            else pin.SE3.Identity()
        )
        if ("urdf" in entry.table) == ("shape" in entry.table):
            raise entry.error(
                "",
                "give either shape (+ size, mass) or urdf",
                sorted(entry.table),
                ["shape", "urdf"],
            )
        if "urdf" in entry.table:
            for key in ("size", "mass"):
                if key in entry.table:
                    raise entry.error(key, "a URDF workpiece takes its size and mass from the URDF")
            dirs = [
                self._folder(entry, f"package_dirs[{i}]", d)
                for i, d in enumerate(entry.raw("package_dirs", []))
            ]
            return Workpiece(name, self._file(entry, "urdf"), joint, placement, dirs)
        return Workpiece(name, primitive(entry), joint, placement)

    def _obstacle(self, entry: Reader) -> Obstacle:
        entry.check_keys(
            ("name", "shape", "size", "normal", "offset", "placement"), required=("name", "shape")
        )
        shape = entry.string("shape", ENVIRONMENT_SHAPES)
        placement = (
            placement_value(entry, "placement")
            if "placement" in entry.table
            else pin.SE3.Identity()
        )
        if shape == "halfspace":
            for key in ("size",):
                if key in entry.table:
                    raise entry.error(key, "a halfspace has normal and offset, not size")
            geometry = coal.Halfspace(_unit(entry, "normal"), entry.number("offset", 0.0))
        else:
            for key in ("normal", "offset"):
                if key in entry.table:
                    raise entry.error(
                        key, f"only for shape = 'halfspace'; a {shape} has {SHAPES[shape]}"
                    )
            size = entry.numbers("size")
            geometry = primitive_geometry(entry, shape, size)
        return Obstacle(entry.string("name"), geometry, placement)

    def _pairs(self, top: Reader) -> list[ContactPair]:
        pairs = []
        for entry in top.children("contact_pairs"):
            entry.check_keys(
                ("name", "a", "b", "mu", "mode", "points", "point_names", "anchors"),
                required=("name", "a", "b", "mu", "mode"),
            )
            modes = [m.value for m in Mode]
            raw_mode = entry.raw("mode")
            if isinstance(raw_mode, list):
                mode = tuple(entry.child_value_string(raw_mode, "mode", modes))
            else:
                mode = entry.string("mode", modes)
            mu = entry.number("mu")
            if mu < 0:
                raise entry.error("mu", "a friction coefficient must be >= 0", entry.raw("mu"))
            points = entry.raw("points", None)
            if points is not None and (
                isinstance(points, bool) or not isinstance(points, int) or points < 1
            ):
                raise entry.error("points", "must be a positive integer", points)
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
                )
            )
        return pairs

    def _contacts(self, top: Reader, model: pin.Model) -> list[ContactSource]:
        contacts: list[ContactSource] = []
        names: dict[str, str] = {}
        for entry in top.children("contacts"):
            contact = self._contact(entry, model)
            if contact.name in names:
                raise entry.error(
                    "name", f"repeats the name of {names[contact.name]}", contact.name
                )
            names[contact.name] = entry.key
            contacts.append(contact)
        return contacts

    def _contact(self, entry: Reader, model: pin.Model) -> ContactSource:
        kind = entry.string("kind", CONTACT_KINDS)
        common = ("name", "kind", "mode", "mu")
        name = entry.string("name")
        mode = entry.string("mode", [m.value for m in Mode])
        mu = entry.number("mu")
        if mu < 0:
            raise entry.error("mu", "a friction coefficient must be >= 0", entry.raw("mu"))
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
                required=("vertex_body", "vertex", "face_body", "face_normal"),
            )
            for key in ("vertex_body", "face_body"):
                _check_body(model, entry, key)
            return VertexFaceContact(
                name,
                entry.string("vertex_body"),
                tuple(entry.numbers("vertex", 3)),
                entry.string("face_body"),
                tuple(_unit(entry, "face_normal")),
                mode,
                mu,
                None if "face_point" not in entry.table else tuple(entry.numbers("face_point", 3)),
                entry.number("touch_tolerance", 1e-6),
            )
        entry.check_keys(
            common + ("body_a", "body_b", "point", "normal"),
            required=("body_a", "body_b", "point", "normal"),
        )
        for key in ("body_a", "body_b"):
            _check_body(model, entry, key)
        return Contact(
            name,
            entry.string("body_a"),
            entry.string("body_b"),
            tuple(entry.numbers("point", 3)),
            tuple(_unit(entry, "normal")),
            mode,
            mu,
        )

    def _roles(self, roles: Reader, model: pin.Model) -> dict[str, str]:
        joints = [model.names[j] for j in range(1, model.njoints) if model.joints[j].nv > 0]
        choices = [r.value for r in Role]
        for name in roles.table:
            if name not in joints:
                raise roles.error(
                    name, "no joint with velocity coordinates of this name", name, joints
                )
        return {name: roles.string(name, choices) for name in roles.table}

    def _plane(self, analysis: Reader) -> str | tuple[float, ...] | None:
        if "plane" not in analysis.table:
            return None
        value = analysis.raw("plane")
        if isinstance(value, str):
            return analysis.string("plane", sorted(PLANES))
        return tuple(_unit(analysis, "plane"))

    def _tolerances(self, reader: Reader) -> Tolerances:
        fields = list(Tolerances.__dataclass_fields__)
        reader.check_keys(fields)
        values = {}
        for key in reader.table:
            if key == "require_exact":
                flag = reader.raw(key)
                if not isinstance(flag, bool):
                    raise reader.error(key, "must be true or false", flag, ["true", "false"])
                values[key] = flag
            else:
                values[key] = reader.number(key)
        try:
            return Tolerances(**values)
        except ValueError as error:  # a relation between tolerances (e.g. residual < margin)
            raise reader.error(next(iter(values), ""), str(error), dict(reader.table)) from None

    def plan(
        self,
        built: BuiltScene,
        overrides: Mapping[str, float] | None = None,
        configuration: int | None = None,
    ) -> PlanPoint:
        """The plan point at the given parameter values.

        Args:
            built: what :meth:`build` made of this file (joint names, sizes, reference q).
            overrides: parameter values replacing the file's defaults.
            configuration: index into ``[sweep] configurations``, replacing ``[plan] q``
                (and ``v``, ``tau``, ``jammed`` if the entry is a table with ``q``).

        Raises:
            SceneFileError: a key of ``plan`` (or of the configuration list) is wrong.
        """
        top = self._reader(self.document, self.values(overrides))
        plan = top.child("plan")
        plan.check_keys(PLAN_KEYS, required=("q", "v"))
        model, neutral = built.analyzer.model, built.robot.neutral()
        point = plan
        if configuration is None:
            q = configuration_vector(plan, "q", plan.raw("q"), model, neutral)
        else:
            sweep = top.child("sweep")
            key = f"configurations[{configuration}]"
            raw = sweep.raw("configurations")[configuration]
            if isinstance(raw, Mapping) and "q" in raw:
                point = Reader(self.path, sweep.where(key), raw, top.parameters, top.used)
                point.check_keys(PLAN_KEYS, required=("q",))
                q = configuration_vector(point, "q", raw["q"], model, neutral)
            else:
                q = configuration_vector(sweep, key, raw, model, neutral)

        def source(key: str) -> Reader:
            return point if key in point.table else plan

        v = joint_values(source("v").child("v"), model)
        tau = (
            joint_values(source("tau").child("tau"), model)
            if "tau" in source("tau").table
            else None
        )
        jammed = None
        if "jammed" in source("jammed").table:
            reader = source("jammed")
            jammed = reader.raw("jammed")
            if not isinstance(jammed, list) or not all(isinstance(j, str) for j in jammed):
                raise reader.error("jammed", "must be an array of joint names", jammed)
        return PlanPoint(q, v, tau, jammed)

    def analyze(self, overrides: Mapping[str, float] | None = None) -> JamResult:
        """Analyse the file's ``[plan]`` at the given parameter values."""
        built = self.build(overrides)
        return self.analyze_plan(built, self.plan(built, overrides))

    def analyze_plan(self, built: BuiltScene, point: PlanPoint) -> JamResult:
        """Analyse ``point``; input errors become :class:`SceneFileError` at ``plan``."""
        try:
            return built.analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)
        except JampinError as error:
            raise SceneFileError(self.path, "plan", str(error)) from None

    def sweep_function(
        self, parameter: str, overrides: Mapping[str, float] | None = None
    ) -> Callable[[float], JamResult]:
        """``analyze(s)``: the plan with ``parameter`` set to s (or configuration number s).

        The analyzer is built once when it does not depend on ``parameter``
        (a plan parameter), and again for every value otherwise (e.g. μ).

        Raises:
            SceneFileError: ``parameter`` is neither a parameter of the file nor
                ``"configuration"`` with a configuration list.
        """
        fixed = self.values(overrides)
        if parameter == CONFIGURATION:
            if self.sweep is None or self.sweep.parameter != CONFIGURATION:
                raise SceneFileError(
                    self.path,
                    "sweep.configurations",
                    "the file has no list of configurations to sweep",
                )
            built = self.build(fixed)
            return lambda s: self.analyze_plan(built, self.plan(built, fixed, round(s)))
        if parameter not in fixed:
            raise SceneFileError(
                self.path, "parameters", "no such parameter to sweep", parameter, sorted(fixed)
            )
        base = self.build(fixed)
        if parameter not in self.model_parameters:
            return lambda s: self.analyze_plan(base, self.plan(base, {**fixed, parameter: s}))

        def analyze(s: float) -> JamResult:
            values = {**fixed, parameter: s}
            built = self.build(values)
            return self.analyze_plan(built, self.plan(built, values))

        return analyze


def sweep_values(reader: Reader, range_key: str, samples_key: str, values_key: str) -> np.ndarray:
    """Parameter values from ``range`` + ``samples`` (default 50) or from ``values``."""
    if values_key in reader.table:
        if range_key in reader.table or samples_key in reader.table:
            raise reader.error(
                values_key, f"give either {values_key} or {range_key} (+ {samples_key}), not both"
            )
        values = reader.numbers(values_key)
        if values.size == 0:
            raise reader.error(values_key, "must not be empty", [])
        return values
    lo, hi = reader.numbers(range_key, 2)
    if not lo < hi:
        raise reader.error(range_key, "must be [low, high] with low < high", reader.raw(range_key))
    samples = reader.raw(samples_key, 50)
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 2:
        raise reader.error(samples_key, "must be an integer >= 2", samples)
    return np.linspace(lo, hi, samples)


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
    """
    if isinstance(value, list):
        q = reader.numbers_value(value, key, model.nq)
        if not pin.isNormalized(model, q, 1e-9):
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
    names = [model.names[j] for j in range(1, model.njoints) if model.joints[j].nq > 0]
    table = Reader(reader.file, reader.where(key), value, reader.parameters, reader.used)
    for name, entry in value.items():
        if name not in names:
            raise table.error(name, "no joint of this name", name, names)
        joint = model.joints[model.getJointId(name)]
        q[joint.idx_q : joint.idx_q + joint.nq] = joint_coordinates(table, name, entry, joint)
    return q


def joint_coordinates(reader: Reader, key: str, value: Any, joint: pin.JointModel) -> np.ndarray:
    """The nq coordinates of ``joint`` from its natural coordinates in a scene file."""
    kind = joint.shortname()
    numbers = (
        np.array([reader.number_value(value, key)])
        if not isinstance(value, list)
        else reader.numbers_value(value, key)
    )
    if len(numbers) == joint.nq:
        if kind == "JointModelFreeFlyer":
            norm = np.linalg.norm(numbers[3:])
            if abs(norm - 1.0) > 1e-9:
                raise reader.error(
                    key, f"the quaternion [qx, qy, qz, qw] has norm {norm:.6g}, not 1", value
                )
        if kind == "JointModelPlanar" and abs(np.hypot(*numbers[2:]) - 1.0) > 1e-9:
            raise reader.error(
                key, "cos, sin of a planar joint are not unit; give [x, y, theta]", value
            )
        return numbers
    if kind == "JointModelPlanar" and len(numbers) == 3:
        return np.array([numbers[0], numbers[1], math.cos(numbers[2]), math.sin(numbers[2])])
    if kind == "JointModelFreeFlyer" and len(numbers) == 6:
        quaternion = pin.Quaternion(pin.rpy.rpyToMatrix(*numbers[3:])).coeffs()
        return np.concatenate([numbers[:3], quaternion])
    if joint.nq == 2 and joint.nv == 1 and len(numbers) == 1:
        return np.array([math.cos(numbers[0]), math.sin(numbers[0])])
    forms = {
        "JointModelPlanar": "[x, y, theta] or [x, y, cos, sin]",
        "JointModelFreeFlyer": "[x, y, z, roll, pitch, yaw] or [x, y, z, qx, qy, qz, qw]",
    }
    expected = forms.get(
        kind, "an angle" if joint.nq == 2 and joint.nv == 1 else f"{joint.nq} number(s)"
    )
    raise reader.error(key, f"a {kind.removeprefix('JointModel')} joint takes {expected}", value)


def joint_values(reader: Reader, model: pin.Model) -> dict[str, float | np.ndarray]:
    """Per-joint values (velocities or efforts) by joint name: a number, or nv numbers."""
    names = [model.names[j] for j in range(1, model.njoints) if model.joints[j].nv > 0]
    values: dict[str, float | np.ndarray] = {}
    for name, value in reader.table.items():
        if name not in names:
            raise reader.error(name, "no joint with velocity coordinates of this name", name, names)
        values[name] = (
            reader.numbers_value(value, name)
            if isinstance(value, list)
            else reader.number_value(value, name)
        )
    return values


def lock_joints(robot: Robot, reader: Reader) -> Robot:
    """The robot with the joints of ``locked_joints`` fixed at the given values (``pin.buildReducedModel``).

    ``locked_joints`` is a table by joint name of values in natural coordinates
    (as in ``plan.q``); the other joints keep their names and order.
    """
    table = reader.child("locked_joints")
    model = robot.model
    q = configuration_vector(reader, "locked_joints", dict(table.table), model, robot.neutral())
    return robots.lock_joints(robot, list(table.table), q)


def placement_value(reader: Reader, key: str) -> pin.SE3:
    """A placement ``{ xyz = [x, y, z], rpy = [roll, pitch, yaw] }`` [m], [rad] (both optional)."""
    table = reader.child(key)
    table.check_keys(("xyz", "rpy"))
    xyz = table.numbers("xyz", 3, np.zeros(3))
    rpy = table.numbers("rpy", 3, np.zeros(3))
    return pin.SE3(pin.rpy.rpyToMatrix(*rpy), np.asarray(xyz, dtype=float))


def primitive(entry: Reader) -> Primitive:
    """A workpiece primitive from ``shape``, ``size`` [m] and ``mass`` [kg]."""
    shape = entry.string("shape", list(SHAPES))
    size = entry.numbers("size")
    primitive_geometry(entry, shape, size)
    mass = entry.number("mass")
    if not mass > 0:
        raise entry.error("mass", "must be > 0 [kg]", entry.raw("mass"))
    return Primitive(shape, tuple(size), mass)


def primitive_geometry(entry: Reader, shape: str, size: np.ndarray) -> coal.CollisionGeometry:
    """The coal shape of a box, cylinder or sphere, after checking ``size``."""
    counts = {"box": 3, "cylinder": 2, "sphere": 1}
    if len(size) != counts[shape] or not np.all(size > 0):
        raise entry.error(
            "size", f"a {shape} takes {SHAPES[shape]}, all > 0 [m]", entry.raw("size")
        )
    if shape == "box":
        return coal.Box(*size)
    if shape == "cylinder":
        return coal.Cylinder(*size)
    return coal.Sphere(size[0])


def _unit(reader: Reader, key: str) -> np.ndarray:
    vector = reader.numbers(key, 3)
    norm = float(np.linalg.norm(vector))
    if abs(norm - 1.0) > 1e-6:
        raise reader.error(key, f"must be a unit vector, has norm {norm:.6g}", reader.raw(key))
    return vector


def _check_body(model: pin.Model, reader: Reader, key: str) -> None:
    name = reader.string(key)
    try:
        resolve_body(model, name, reader.where(key))
    except JampinError as error:
        raise reader.error(
            key, "no body (joint or frame) of this name", name, error.valid
        ) from None


def _section_of(error: JampinError, pair_names: set[str]) -> str:
    """The section of the scene file an error of the core is about."""
    if isinstance(error, RoleError):
        return "roles"
    if isinstance(error, ContactError):
        return "contact_pairs" if error.contact in pair_names else "contacts"
    if "contact pair" in getattr(error, "where", ""):
        return "contact_pairs"
    return "scene"


def load(path: str | Path) -> SceneFile:
    """Read and check a scene file.

    Raises:
        SceneFileError: the file is missing, is not valid TOML, or its content is wrong.
    """
    path = Path(path)
    if not path.is_file():
        hint = f"; bundled scenes: {', '.join(bundled_names())}" if not path.suffix else ""
        raise SceneFileError(path, "", f"no such scene file{hint}")
    try:
        with path.open("rb") as handle:
            document = tomllib.load(handle)
    except tomllib.TOMLDecodeError as error:
        raise SceneFileError(path, "", f"is not valid TOML: {error}") from None
    return SceneFile(path, document)


def bundled_files() -> dict[str, Path]:
    """The scene files bundled with jampin, by name (file stem)."""
    folder = resources.files("jampin.scenes").joinpath("files")
    return {
        Path(str(p)).stem: Path(str(p))
        for p in sorted(folder.iterdir(), key=lambda p: p.name)
        if p.name.endswith(".toml")
    }


def bundled_names() -> list[str]:
    """Names of the bundled scene files."""
    return list(bundled_files())


def resolve(scene: str | Path) -> Path:
    """The path of ``scene``: a file path, or the name of a bundled scene file.

    Raises:
        SceneFileError: neither a file nor a bundled name (bundled names listed).
    """
    path = Path(scene)
    if path.is_file():
        return path
    bundled = bundled_files()
    if str(scene) in bundled:
        return bundled[str(scene)]
    raise SceneFileError(path, "", "no such scene file or bundled scene", valid=sorted(bundled))
