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

LAYERS = (
    ("jampin.exceptions", "jampin.verdict", "jampin.tolerances", "jampin.roles", "jampin.inputs",
     "jampin.compiled", "jampin.part_files"),
    ("jampin.solvers",),
    ("jampin.decision",),
    ("jampin.contacts",),
    ("jampin.robots",),
    ("jampin.geometry",),
    ("jampin.analysis",),
    ("jampin.plan",),
    ("jampin.trajectory",),
    ("jampin.advice",),
    ("jampin.planners",),
    ("jampin.files",),
    ("jampin.plots",),
    ("jampin.browser",),
    ("jampin.scenes",),
    ("jampin.cli", "jampin.__main__"),
)
"""The layers of the package, lowest first: a module imports only from its own layer or below.
The package's ``__init__`` (the public names) sits on top of them all."""

COMMAND_LINE = "jampin.cli"
"""The ``jampin`` command: one module per command, its output and exit codes."""

SCENES = "jampin.scenes"
"""The bundled scenes: examples, which only they and the command line import."""

SCENE_IMPORTERS = {COMMAND_LINE, "jampin"}
"""The modules outside ``jampin.scenes`` allowed to import it: the command line, and the
package's ``__init__``, whose ``__getattr__`` offers ``jampin.scenes`` on first use (never at import)."""

INTERRUPT = "jampin.cli.interrupt"
"""The command's Ctrl-C handling (the library reads :mod:`jampin.plan.interrupt_flag` instead)."""

INTERRUPT_IMPORTERS = {COMMAND_LINE, "jampin"}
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


def layer_of(module: str) -> int:
    """The index in :data:`LAYERS` of the layer holding ``module`` (-1: the package's ``__init__``)."""
    if module == "jampin":
        return len(LAYERS)
    for index, members in enumerate(LAYERS):
        if any(within(module, member) for member in members):
            return index
    raise AssertionError(f"{module} is in no layer of LAYERS")


def internal_imports() -> dict[str, set[str]]:
    """Per module, the package's modules it imports (a name that is no module counts as its module)."""
    names = modules()
    found = {}
    for name, path in names.items():
        targets = set()
        for target in imported(name, path):
            while target and target not in names:
                target = target.rpartition(".")[0]
            if target.startswith("jampin.") and target != name:
                targets.add(target)
        found[name] = targets
    return found


def test_every_module_is_in_a_layer_and_few_are_at_the_top():
    names = modules()
    for name in names:
        layer_of(name)
    top = sorted(n for n in names if n.count(".") == 1 and not names[n].name == "__init__.py")
    packages = sorted(n for n in names if n.count(".") == 1 and names[n].name == "__init__.py")
    assert len(top) <= 12, top
    assert len(packages) >= 8, packages


def test_imports_go_down_the_layers():
    upward = sorted(
        f"{name} imports {target}"
        for name, targets in internal_imports().items()
        for target in targets
        if target != "jampin" and layer_of(target) > layer_of(name)
    )
    assert not upward, "\n".join(upward)


def test_no_import_cycle_between_modules():
    graph = internal_imports()
    state: dict[str, int] = {}
    cycles = []

    def visit(name: str, trail: list[str]) -> None:
        state[name] = 1
        for target in sorted(graph[name]):
            if state.get(target) == 1:
                cycles.append(trail[trail.index(target):] + [target] if target in trail else [name, target])
            elif target not in state:
                visit(target, trail + [target])
        state[name] = 2

    for name in sorted(graph):
        if name not in state:
            visit(name, [name])
    assert not cycles, "\n".join(" -> ".join(c) for c in cycles)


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
        "    return importlib.import_module('jampin.cli.interrupt')\n"
    )
    found = imported("jampin.probe", path)
    assert {"jampin.scenes.block_in_palm", "jampin.scenes", "jampin.cli.interrupt"} <= found


def test_only_the_command_line_imports_the_bundled_scenes():
    breaches = {n for n in importers_of(SCENES) if not any(within(n, m) for m in SCENE_IMPORTERS)}
    assert not breaches, f"{sorted(breaches)} import {SCENES}; only {sorted(SCENE_IMPORTERS)} may"


def test_the_library_does_not_import_the_command_s_interrupt_handling():
    assert "jampin.plan.executor" not in importers_of(INTERRUPT)  # it reads jampin.plan.interrupt_flag
    breaches = {n for n in importers_of(INTERRUPT) if not any(within(n, m) for m in INTERRUPT_IMPORTERS)}
    assert not breaches, f"{sorted(breaches)} import {INTERRUPT}; only {sorted(INTERRUPT_IMPORTERS)} may"


def test_importing_the_library_loads_no_scene():
    # The same rule checked at run time: every module outside the scenes and the command line,
    # imported, leaves no jampin.scenes module in sys.modules.
    library = sorted(n for n in modules() if layer_of(n) < layer_of(SCENES))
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
    import jampin.plan.plan_point
    import jampin.robots.bundled_urdf
    import jampin.scenes

    home = jampin.robots.bundled_urdf if name == "urdf_path" else jampin.plan.plan_point
    assert getattr(jampin.scenes, name) is getattr(home, name)


def test_jampin_scenes_is_there_on_first_use():
    code = (
        "import sys, jampin\n"
        "assert 'jampin.scenes' not in sys.modules\n"
        "print(jampin.scenes.block_in_palm().analyze(0.3).verdict.value)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert (run.returncode, run.stdout.strip()) == (0, "impossible"), run.stderr[-3000:]


def test_the_public_surface_is_what_a_planner_needs():
    import jampin

    assert 20 <= len(jampin.__all__) <= 30, jampin.__all__
    assert all(hasattr(jampin, name) for name in jampin.__all__)
    assert callable(jampin.sweep) and not isinstance(jampin.sweep, type(jampin))  # the function, no module
    # jampin.planners holds adapters for optional planners (OMPL): imported only when used
    layers = {members[0].split(".")[1] for members in LAYERS[1:]} - {"planners"}
    assert set(dir(jampin)) == set(jampin.__all__) | {"__version__"} | layers
    assert not hasattr(jampin, "interrupted_while_importing")


LAZY = ("scipy.sparse", "scipy.spatial", "scipy.optimize", "matplotlib", "tqdm", "viser",
        "concurrent.futures.process", "jampin.advice", "jampin.browser", "jampin.plots",
        "jampin.scenes", "jampin.trajectory", "jampin.files.trajectory_files")
"""Modules a sweep of a scene file analysed here, without --out, does not use: not imported."""


def test_import_jampin_alone_imports_none_of_its_dependencies():
    # The public names are imported on first use (the package's __getattr__).
    code = (
        "import sys, jampin\n"
        "print(sorted(m for m in ('numpy', 'pinocchio', 'numba', 'coal', 'clarabel', 'scipy')"
        " if m in sys.modules))\n"
        "print(jampin.JamAnalyzer.__module__, jampin.sweep.__module__)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    assert run.stdout.splitlines() == ["[]", "jampin.analysis.analyzer jampin.plan.sweep"]


def test_a_sweep_imports_no_solver_plotting_or_progress_module_it_does_not_use():
    # jampin sweep block_in_palm, in this process to its end: the chunk analysed, the report
    # printed; scipy's sparse, spatial and optimize parts, matplotlib, tqdm (no bar), the
    # process pool, the role search, the viewer and the plots stay unimported.
    code = (
        "import sys\n"
        "from jampin.cli.main import main\n"
        "code = main(['sweep', 'block_in_palm', '--param=x=0.3,0.9', '--no-progress'])\n"
        f"print(code, sorted(m for m in sys.modules if any(m == n or m.startswith(n + '.') for n in {LAZY!r})))\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    assert run.stdout.splitlines()[-1] == "5 []", run.stdout[-3000:]
