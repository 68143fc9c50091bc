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

import numpy as np
import pinocchio as pin

from .analyzer import JamAnalyzer
from .contact import Contact, ContactSource, Mode, VertexFaceContact, resolve_body
from .exceptions import InputError, JampinError
from .result import JamResult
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
    "robot": "the model: urdf, bundled_urdf or example_robot_data; gravity",
    "contacts": "explicit contacts ([[contacts]], kind vertex-face or fixed)",
    "roles": "role of each joint: passive, effort or position",
    "analysis": "plane of a planar analysis; tolerances",
    "plan": "configuration q, planned velocities v, efforts tau, jammed joints",
    "sweep": "a parameter and its range or values, or a list of configurations",
}
CONTACT_KINDS = ("vertex-face", "fixed")
_MISSING = object()


class SceneFileError(InputError):
    """A scene file that cannot be read, or whose content is wrong.

    Attributes:
        file: path of the scene file.
        key: dotted key at fault, e.g. ``contacts[2].mu`` (empty for the whole file).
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
            raise self.error(key, "missing required key", valid=sorted(self.table) or None)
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
        """The number at ``key``."""
        value = self.raw(key, default)
        return value if value is default and default is not _MISSING else self.number_value(value, key)

    def numbers(self, key: str, size: int | None = None, default: object = _MISSING) -> np.ndarray:
        """The array of numbers at ``key``, shape (size,) if ``size`` is given."""
        value = self.raw(key, default)
        if value is default and default is not _MISSING:
            return value
        return self.numbers_value(value, key, size)

    def numbers_value(self, value: Any, key: str, size: int | None = None) -> np.ndarray:
        """``value`` as an array of numbers, shape (size,) if ``size`` is given."""
        if not isinstance(value, list):
            raise self.error(key, f"must be an array of {size or 'some'} numbers", value)
        if size is not None and len(value) != size:
            raise self.error(key, f"must have {size} numbers, has {len(value)}", value)
        return np.array(
            [self.number_value(v, f"{key}[{i}]") for i, v in enumerate(value)], dtype=float
        )

    def string(self, key: str, choices: Sequence[str] | None = None, default: object = _MISSING) -> str:
        """The string at ``key``, one of ``choices`` if given."""
        value = self.raw(key, default)
        if value is default and default is not _MISSING:
            return value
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
            raise scene.error("format", f"this jampin reads scene files of format {FORMAT}", version)
        self.parameters = self._parameters(top.child("parameters", {}))
        self.sweep = self._sweep(top.child("sweep", {}), self.parameters) if "sweep" in document else None
        self.model_parameters: set[str] = set()

    # -- reading ---------------------------------------------------------------

    def _reader(self, table: Mapping[str, Any], parameters: Mapping[str, float], used=None) -> Reader:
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
            if isinstance(value, str) or isinstance(value, bool) or not isinstance(value, (int, float)):
                raise reader.error(name, "a parameter's default must be a plain number", value)
            values[name] = reader.number_value(value, name)
        return values

    def _sweep(self, reader: Reader, parameters: Mapping[str, float]) -> SweepSpec:
        reader.check_keys(("parameter", "range", "samples", "values", "configurations"))
        if "configurations" in reader.table:
            if set(reader.table) - {"configurations"}:
                raise reader.error(
                    "configurations", "a list of configurations takes no other sweep key",
                    sorted(reader.table),
                )
            configurations = reader.raw("configurations")
            if not isinstance(configurations, list) or not configurations:
                raise reader.error("configurations", "must be a non-empty array of configurations", configurations)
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

    def analyzer(self, overrides: Mapping[str, float] | None = None) -> JamAnalyzer:
        """Load the model and build the analyzer at the given parameter values.

        Records in :attr:`model_parameters` the parameters the analyzer depends on.

        Raises:
            SceneFileError: a key of ``robot``, ``contacts``, ``roles`` or ``analysis`` is wrong.
        """
        used: set[str] = set()
        top = self._reader(self.document, self.values(overrides), used)
        model = self._model(top.child("robot"))
        contacts = self._contacts(top, model)
        if not contacts:
            raise top.error("contacts", "the scene has no contact; add [[contacts]] entries")
        roles = self._roles(top.child("roles"), model)
        analysis = top.child("analysis", {})
        analysis.check_keys(("plane", "tolerances"))
        plane = self._plane(analysis)
        tolerances = self._tolerances(analysis.child("tolerances", {}))
        try:
            analyzer = JamAnalyzer(model, contacts, roles, plane, tolerances)
        except JampinError as error:
            raise SceneFileError(self.path, _section_of(error), str(error)) from None
        self.model_parameters = used
        return analyzer

    def _model(self, robot: Reader) -> pin.Model:
        sources = ("urdf", "bundled_urdf", "example_robot_data")
        robot.check_keys(sources + ("gravity",))
        given = [s for s in sources if s in robot.table]
        if len(given) != 1:
            raise robot.error(
                "", f"give exactly one of {', '.join(sources)}", given or None, sources
            )
        source = given[0]
        if source == "urdf":
            path = self.path.parent / robot.string("urdf")
            if not path.is_file():
                raise robot.error("urdf", f"no such file {str(path)!r}", robot.raw("urdf"))
            model = _load_urdf(path, robot.error("urdf", "cannot be loaded by Pinocchio"))
        elif source == "bundled_urdf":
            name = robot.string("bundled_urdf")
            try:
                path = urdf_path(name)
            except FileNotFoundError:
                bundled = sorted(p.name for p in resources.files("jampin.urdf").iterdir() if p.name.endswith(".urdf"))
                raise robot.error("bundled_urdf", "no such bundled URDF", name, bundled) from None
            model = _load_urdf(path, robot.error("bundled_urdf", "cannot be loaded by Pinocchio"))
        else:
            raise robot.error(
                "example_robot_data",
                "example-robot-data robots need jampin.robots, which this jampin does not have yet",
                robot.raw("example_robot_data"),
            )
        if "gravity" in robot.table:
            model.gravity = pin.Motion(robot.numbers("gravity", 3), np.zeros(3))
        return model

    def _contacts(self, top: Reader, model: pin.Model) -> list[ContactSource]:
        contacts: list[ContactSource] = []
        names: dict[str, str] = {}
        for entry in top.children("contacts"):
            contact = self._contact(entry, model)
            if contact.name in names:
                raise entry.error("name", f"repeats the name of {names[contact.name]}", contact.name)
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
                common + ("vertex_body", "vertex", "face_body", "face_normal", "face_point", "touch_tolerance"),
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
        entry.check_keys(common + ("body_a", "body_b", "point", "normal"),
                         required=("body_a", "body_b", "point", "normal"))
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
                raise roles.error(name, "no joint with velocity coordinates of this name", name, joints)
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
        try:
            return Tolerances(**{key: reader.number(key) for key in reader.table})
        except ValueError as error:
            raise reader.error("", str(error), dict(reader.table)) from None

    def plan(
        self,
        analyzer: JamAnalyzer,
        overrides: Mapping[str, float] | None = None,
        configuration: int | None = None,
    ) -> PlanPoint:
        """The plan point at the given parameter values.

        Args:
            analyzer: the analyzer built from this file (for joint names and sizes).
            overrides: parameter values replacing the file's defaults.
            configuration: index into ``[sweep] configurations``, replacing ``[plan] q``.

        Raises:
            SceneFileError: a key of ``plan`` (or of the configuration list) is wrong.
        """
        top = self._reader(self.document, self.values(overrides))
        plan = top.child("plan")
        plan.check_keys(("q", "v", "tau", "jammed"), required=("q", "v"))
        model = analyzer.model
        if configuration is None:
            q = configuration_vector(plan, "q", plan.raw("q"), model)
        else:
            sweep = top.child("sweep")
            q = configuration_vector(
                sweep, f"configurations[{configuration}]",
                sweep.raw("configurations")[configuration], model,
            )
        v = joint_values(plan.child("v"), model)
        tau = joint_values(plan.child("tau"), model) if "tau" in plan.table else None
        jammed = None
        if "jammed" in plan.table:
            jammed = plan.raw("jammed")
            if not isinstance(jammed, list) or not all(isinstance(j, str) for j in jammed):
                raise plan.error("jammed", "must be an array of joint names", jammed)
        return PlanPoint(q, v, tau, jammed)

    def analyze(self, overrides: Mapping[str, float] | None = None) -> JamResult:
        """Analyse the file's ``[plan]`` at the given parameter values."""
        analyzer = self.analyzer(overrides)
        return self.analyze_plan(analyzer, self.plan(analyzer, overrides))

    def analyze_plan(self, analyzer: JamAnalyzer, point: PlanPoint) -> JamResult:
        """Run ``analyzer`` on ``point``; input errors become :class:`SceneFileError` at ``plan``."""
        try:
            return analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)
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
                    self.path, "sweep.configurations", "the file has no list of configurations to sweep"
                )
            analyzer = self.analyzer(fixed)
            return lambda s: self.analyze_plan(analyzer, self.plan(analyzer, fixed, int(round(s))))
        if parameter not in fixed:
            raise SceneFileError(self.path, "parameters", "no such parameter to sweep", parameter, sorted(fixed))
        base = self.analyzer(fixed)
        if parameter not in self.model_parameters:
            return lambda s: self.analyze_plan(base, self.plan(base, {**fixed, parameter: s}))

        def analyze(s: float) -> JamResult:
            values = {**fixed, parameter: s}
            analyzer = self.analyzer(values)
            return self.analyze_plan(analyzer, self.plan(analyzer, values))

        return analyze


def sweep_values(reader: Reader, range_key: str, samples_key: str, values_key: str) -> np.ndarray:
    """Parameter values from ``range`` + ``samples`` (default 50) or from ``values``."""
    if values_key in reader.table:
        if range_key in reader.table or samples_key in reader.table:
            raise reader.error(values_key, f"give either {values_key} or {range_key} (+ {samples_key}), not both")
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


def configuration_vector(reader: Reader, key: str, value: Any, model: pin.Model) -> np.ndarray:
    """A configuration from a scene file: an array of nq numbers, or a table by joint name.

    In a table, each joint takes its natural coordinates: one number for a
    revolute or prismatic joint (an angle [rad] for a continuous one),
    ``[x, y, θ]`` for a planar joint, ``[x, y, z, roll, pitch, yaw]`` or
    ``[x, y, z, qx, qy, qz, qw]`` for a free-flyer, or the joint's raw nq
    coordinates. Joints not listed take their neutral value.
    """
    if isinstance(value, list):
        q = reader.numbers_value(value, key, model.nq)
        if not pin.isNormalized(model, q, 1e-9):
            raise reader.error(
                key, "is not a normalized configuration (a quaternion or a planar cos/sin pair "
                "is not unit); give the joints by name in a table to use angles instead", value,
            )
        return q
    if not isinstance(value, Mapping):
        raise reader.error(key, f"must be an array of {model.nq} numbers or a table by joint name", value)
    q = pin.neutral(model)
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
        np.array([reader.number_value(value, key)]) if not isinstance(value, list)
        else reader.numbers_value(value, key)
    )
    if len(numbers) == joint.nq:
        if kind == "JointModelFreeFlyer":
            norm = np.linalg.norm(numbers[3:])
            if abs(norm - 1.0) > 1e-9:
                raise reader.error(key, f"the quaternion [qx, qy, qz, qw] has norm {norm:.6g}, not 1", value)
        if kind == "JointModelPlanar" and abs(np.hypot(*numbers[2:]) - 1.0) > 1e-9:
            raise reader.error(key, "cos, sin of a planar joint are not unit; give [x, y, theta]", value)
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
    expected = forms.get(kind, "an angle" if joint.nq == 2 and joint.nv == 1 else f"{joint.nq} number(s)")
    raise reader.error(key, f"a {kind.removeprefix('JointModel')} joint takes {expected}", value)


def joint_values(reader: Reader, model: pin.Model) -> dict[str, float | np.ndarray]:
    """Per-joint values (velocities or efforts) by joint name: a number, or nv numbers."""
    names = [model.names[j] for j in range(1, model.njoints) if model.joints[j].nv > 0]
    values: dict[str, float | np.ndarray] = {}
    for name, value in reader.table.items():
        if name not in names:
            raise reader.error(name, "no joint with velocity coordinates of this name", name, names)
        values[name] = (
            reader.numbers_value(value, name) if isinstance(value, list) else reader.number_value(value, name)
        )
    return values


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
        raise reader.error(key, "no body (joint or frame) of this name", name, error.valid) from None


def _load_urdf(path: Path, error: SceneFileError) -> pin.Model:
    try:
        return pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError) as cause:
        raise SceneFileError(error.file, error.key, f"{error.args[0].split(': ', 2)[-1]}: {cause}") from None


def _section_of(error: JampinError) -> str:
    from .exceptions import ContactError, RoleError

    if isinstance(error, RoleError):
        return "roles"
    if isinstance(error, ContactError):
        return f"contacts ({error.contact})"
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
