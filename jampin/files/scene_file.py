"""Scene files: a whole jamming question in one TOML file.

A scene file names the robot (a URDF, a URDF bundled with jampin, or an
example-robot-data robot), the contacts and their modes and friction, the
role of every joint, the plan (configuration, planned velocities, efforts)
and optionally a sweep. ``docs/cli.md`` describes every section and key;
the bundled files in ``jampin/scenes/files/`` are worked examples.

Any numeric value may be a number or a string with arithmetic over the
file's ``[parameters]`` (see :mod:`jampin.files.scene_expression`), so one file
describes a family of plans: ``jampin sweep`` varies one parameter.

Every mistake is a :class:`SceneFileError` that quotes the file and the key,
gives the offending value and lists the valid choices.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Mapping
from dataclasses import replace
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from jampin.analysis.analyzer import JamAnalyzer
from jampin.analysis.jammed import JamPolicy
from jampin.analysis.result import JamResult
from jampin.exceptions import JampinError, SceneFileError, SceneTextError
from jampin.files.scene_build import BuiltScene, build_scene
from jampin.files.scene_expression import RESERVED
from jampin.files.scene_reader import Reader
from jampin.files.scene_robot import scene_path
from jampin.files.scene_source import SceneSource
from jampin.files.scene_values import (
    CONFIGURATION,
    MAX_SAMPLES,
    SweepSpec,
    check_count,
    configuration_vector,
    joint_values,
    sweep_spec,
)
from jampin.plan.plan_point import PlanPoint

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

__all__ = [
    "CONFIGURATION",
    "MAX_SAMPLES",
    "BuiltScene",
    "SceneFile",
    "SceneFileError",
    "SceneSource",
    "SceneTextError",
    "SweepSpec",
    "bundled_files",
    "bundled_names",
    "load",
    "loads",
    "resolve",
]

FORMAT = 1
POLICIES = tuple(policy.value for policy in JamPolicy)
PLAN_KEYS = ("q", "v", "tau", "jammed", "trajectory")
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


class SceneFile:
    """A parsed and checked scene file; builds analyzers and plans from it.

    Args:
        path: where the file is (relative paths inside it are relative to its folder).
        document: the parsed TOML.
        source: the text ``document`` was parsed from (what a sweep sends to its workers
            and a manifest hashes); None for a document made otherwise.

    Raises:
        SceneFileError: a section, key or value is wrong.
    """

    def __init__(
        self, path: Path, document: Mapping[str, Any], source: SceneSource | None = None
    ) -> None:
        self.path = Path(path)
        self.document = document
        self.source = source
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
        reader.check_keys(("parameter", "range", "samples", "values", "unit", "configurations"))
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
            if check_count(len(configurations), "configurations"):
                raise reader.error(
                    "configurations", check_count(len(configurations), "configurations")
                )
            return SweepSpec(CONFIGURATION, len(configurations))
        name = reader.string("parameter", sorted(parameters))
        unit = reader.string("unit", default=None)
        if unit is not None and not unit.strip():
            raise reader.error("unit", "must be a non-empty string, e.g. \"m\" or \"rad\"", unit)
        return replace(sweep_spec(reader, name, "range", "samples", "values"), unit=unit)

    def values(self, overrides: Mapping[str, float] | None = None) -> dict[str, float]:
        """The parameter values: the file's defaults with ``overrides`` applied.

        An override may be an array of B values (a chunk of a sweep, see
        :class:`jampin.files.scene_batch.SceneFileBatch`): it is kept as given.

        Raises:
            SceneFileError: an override names no parameter of the file.
        """
        values = dict(self.parameters)
        for name, value in (overrides or {}).items():
            if name not in values:
                raise SceneFileError(
                    self.path, f"parameters.{name}", "no such parameter", name, sorted(values)
                )
            values[name] = value if isinstance(value, np.ndarray) else float(value)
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
        built = build_scene(self._reader(self.document, self.values(overrides), used), self.name)
        self.model_parameters = used
        return built

    def analyzer(self, overrides: Mapping[str, float] | None = None) -> JamAnalyzer:
        """The analyzer of :meth:`build`."""
        return self.build(overrides).analyzer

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
        return PlanPoint(q, v, tau, _jammed(source("jammed")))

    def trajectory_plan(
        self, built: BuiltScene, overrides: Mapping[str, float] | None = None
    ) -> tuple[Path | None, dict[str, float | np.ndarray] | None, list[str] | None]:
        """``[plan] trajectory`` (a trajectory file relative to this file, or None), ``tau`` and ``jammed``.

        ``q`` and ``v`` are not needed: the trajectory gives both.

        Raises:
            SceneFileError: a key of ``plan`` is wrong, or the trajectory file does not exist.
        """
        plan = self._reader(self.document, self.values(overrides)).child("plan")
        plan.check_keys(PLAN_KEYS)
        path = scene_path(plan, "trajectory") if "trajectory" in plan.table else None
        model = built.analyzer.model
        tau = joint_values(plan.child("tau"), model) if "tau" in plan.table else None
        return path, tau, _jammed(plan)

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


def _jammed(reader: Reader) -> list[str] | str | None:
    """``jammed`` of a plan table: a list of joint names, a policy (``"moving"``, ``"each"``),
    or None when absent."""
    if "jammed" not in reader.table:
        return None
    jammed = reader.raw("jammed")
    if isinstance(jammed, str) and jammed in POLICIES:
        return jammed
    if not isinstance(jammed, list) or not all(isinstance(j, str) for j in jammed):
        choices = " or ".join(repr(p) for p in POLICIES)
        raise reader.error("jammed", f"must be an array of joint names or a policy ({choices})", jammed)
    return jammed


def load(path: str | Path) -> SceneFile:
    """Read (once) and check a scene file.

    Raises:
        SceneFileError: the file is missing, is not valid TOML, or its content is wrong.
    """
    path = Path(path)
    if not path.is_file():
        hint = f"; bundled scenes: {', '.join(bundled_names())}" if not path.suffix else ""
        raise SceneFileError(path, "", f"no such scene file{hint}")
    return loads(SceneSource.read(path))


def loads(source: SceneSource) -> SceneFile:
    """Check a scene file's text (its SHA-256 first) and parse it; the file is not read.

    Raises:
        SceneTextError: the text is not the one its SHA-256 was taken of.
        SceneFileError: the text is not valid TOML, or its content is wrong.
    """
    source.check()
    path = source.path
    try:
        document = tomllib.loads(source.text)
    except tomllib.TOMLDecodeError as error:
        raise SceneFileError(path, "", f"is not valid TOML: {error}") from None
    except ValueError as error:  # an integer of more than 4300 digits
        raise SceneFileError(path, "", f"is not valid TOML: {error}") from None
    except RecursionError:  # arrays or inline tables nested about a thousand deep
        raise SceneFileError(
            path, "", "is not valid TOML: arrays or inline tables nested too deeply"
        ) from None
    return SceneFile(path, document, source)


def bundled_files() -> dict[str, Path]:
    """The scene files bundled with jampin, by name (file stem)."""
    folder = resources.files("jampin") / "scenes" / "files"  # data only: no scene is imported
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
