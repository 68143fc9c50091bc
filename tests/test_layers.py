"""Layers: the library does not import the bundled scenes or the command's Ctrl-C handling.

Every module under ``jampin/`` is parsed with :mod:`ast`; every import counts,
wherever it is (module level, inside a function, under ``TYPE_CHECKING``), and
so does a module named by a constant string to ``importlib.import_module``,
``__import__`` or ``importlib.resources.files``. A subprocess then imports the
library modules and checks that no scene module was loaded.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "jampin"

COMMAND_LINE = frozenset({
    "jampin.__main__",
    "jampin.cli",
    "jampin.cli_commands",
    "jampin.cli_exit",
    "jampin.cli_json",
    "jampin.cli_manifest",
    "jampin.cli_output",
    "jampin.cli_sweep",
    "jampin.cli_sweep_report",
    "jampin.cli_text",
    "jampin.trajectory_command",
    "jampin.view_command",
})
"""The modules of the ``jampin`` command."""

SCENES = "jampin.scenes"
"""The bundled scenes: examples, which only they and the command line import."""

SCENE_IMPORTERS = COMMAND_LINE | {"jampin"}
"""The modules outside ``jampin.scenes`` allowed to import it: the command line, and the
package's ``__init__``, whose ``__getattr__`` offers ``jampin.scenes`` on first use (never at import)."""

INTERRUPT = "jampin.interrupt"
"""The command's Ctrl-C handling (the library reads :mod:`jampin.interrupt_flag` instead)."""

INTERRUPT_IMPORTERS = COMMAND_LINE | {"jampin"}
"""The modules allowed to import it: the command, and the package's ``__init__``, which ends the
command with one line when Ctrl-C lands while the package is still importing."""

NAMED_BY_STRING = frozenset({"import_module", "__import__", "files"})
"""Calls whose first argument, a constant string, names a module to import."""


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    return {module_name(path): path for path in sorted(PACKAGE.rglob("*.py"))}


def imported(name: str, path: Path) -> set[str]:
    """Every module ``path`` (module ``name``) imports, as absolute dotted names.

    ``from a import b`` counts as importing ``a`` and ``a.b`` (``b`` may be a submodule).
    """
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module
            found.add(source)
            found.update(f"{source}.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.Call) and node.args:
            function = node.func
            called = function.attr if isinstance(function, ast.Attribute) else getattr(function, "id", "")
            first = node.args[0]
            if called in NAMED_BY_STRING and isinstance(first, ast.Constant) and isinstance(first.value, str):
                found.add(first.value)
    return found


def within(module: str, target: str) -> bool:
    return module == target or module.startswith(target + ".")


def importers_of(target: str) -> set[str]:
    """The modules outside ``target`` that import it or one of its submodules."""
    return {
        name
        for name, path in modules().items()
        if not within(name, target) and any(within(m, target) for m in imported(name, path))
    }


def test_the_command_line_modules_exist():
    assert COMMAND_LINE <= set(modules())


def test_imports_are_found_wherever_they_are(tmp_path):
    # The parser itself: a relative import inside a function, one under TYPE_CHECKING, a
    # package imported as a name, and a module named by a string all count.
    path = tmp_path / "jampin" / "probe.py"
    path.parent.mkdir()
    path.write_text(
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n"
        "    from .scenes.block_in_palm import block_in_palm\n"
        "def f():\n"
        "    from . import scenes\n"
        "    import importlib\n"
        "    return importlib.import_module('jampin.interrupt')\n"
    )
    found = imported("jampin.probe", path)
    assert {"jampin.scenes.block_in_palm", "jampin.scenes", "jampin.interrupt"} <= found


def test_only_the_command_line_imports_the_bundled_scenes():
    breaches = importers_of(SCENES) - SCENE_IMPORTERS
    assert not breaches, f"{sorted(breaches)} import {SCENES}; only {sorted(SCENE_IMPORTERS)} may"


def test_the_library_does_not_import_the_command_s_interrupt_handling():
    assert "jampin.executor" not in importers_of(INTERRUPT)  # it reads jampin.interrupt_flag
    breaches = importers_of(INTERRUPT) - INTERRUPT_IMPORTERS
    assert not breaches, f"{sorted(breaches)} import {INTERRUPT}; only {sorted(INTERRUPT_IMPORTERS)} may"


def test_importing_the_library_loads_no_scene():
    # The same rule checked at run time: every module outside the scenes and the command line,
    # imported, leaves no jampin.scenes module in sys.modules.
    library = sorted(n for n in modules() if n not in COMMAND_LINE and not within(n, SCENES))
    code = (
        "import importlib, sys\n"
        f"for name in {library!r}:\n"
        "    importlib.import_module(name)\n"
        f"print(sorted(m for m in sys.modules if m == {SCENES!r} or m.startswith({SCENES + '.'!r})))\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    assert run.stdout.strip() == "[]"


@pytest.mark.parametrize("name", ["PlanPoint", "PlanBatch", "PlanScene", "urdf_path"])
def test_the_scenes_package_still_offers_the_core_types(name):
    import jampin.bundled_urdf
    import jampin.plan_point
    import jampin.scenes

    home = jampin.bundled_urdf if name == "urdf_path" else jampin.plan_point
    assert getattr(jampin.scenes, name) is getattr(home, name)


def test_jampin_scenes_is_there_on_first_use():
    code = (
        "import sys, jampin\n"
        "assert 'jampin.scenes' not in sys.modules\n"
        "print(jampin.scenes.block_in_palm().analyze(0.3).verdict.value)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert (run.returncode, run.stdout.strip()) == (0, "impossible"), run.stderr[-3000:]
