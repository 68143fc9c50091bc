"""Build jampin's API reference (HTML, pdoc) from its docstrings; docstring problems are errors.

    python tools/make_api_reference.py --out api/

documents the public surface: the package ``jampin`` (its ``__all__``), the base modules and every
layer subpackage with its modules (README.md, "Layout"), except the command line ``jampin.cli``
and the bundled examples ``jampin.scenes``. A module that needs an optional extra
(``jampin.planners.ompl`` needs OMPL) is built when its extra is installed and skipped with a note
otherwise. The pages go to ``--out`` (default: a new temporary folder, printed at the end);
``index.html`` there is the package page.

Warnings are errors: the script exits 1 and lists every problem it found, which are

- every warning pdoc emits while it imports, reads and renders the modules (a module that does not
  import, an annotation it cannot evaluate, a name in ``__all__`` that does not resolve, ...), and
- every explicit cross reference of a docstring (``:class:`X```, ``:func:`X```, ``:meth:``,
  ``:attr:``, ``:mod:``, ``:data:``, ``:exc:``, ``:obj:``, ``:const:``) whose target does not
  exist: pdoc would print it silently as plain text, without its link.

``tests/test_api_reference.py`` runs this script, which is how CI builds the reference.
"""

from __future__ import annotations

import argparse
import builtins
import dataclasses
import importlib
import importlib.util
import re
import sys
import tempfile
import warnings
from pathlib import Path

import pdoc
import pdoc.doc
import pdoc.render

ROOT = Path(__file__).resolve().parents[1]

EXCLUDED = ("jampin.cli", "jampin.scenes", "jampin.__main__")
"""Not documented: the ``jampin`` command (docs/cli.md is its reference), the bundled examples and
``python -m jampin``."""

OPTIONAL = {
    "jampin.planners.ompl": ("ompl", "ompl"),
    "jampin.browser.viewer": ("viser", "view"),
}
"""Modules that need an optional extra: module -> (the package it imports, the extra to install)."""

ROLE = re.compile(r"(?::py)?:(mod|func|data|const|class|meth|attr|exc|obj):`([^`]+)`")
"""An explicit cross reference of reStructuredText, as pdoc reads it."""


LAYERS = (
    "solvers", "decision", "contacts", "robots", "geometry", "analysis", "plan", "trajectory",
    "advice", "planners", "files", "plots", "browser",
)
"""The layer subpackages documented, lowest first (``tests/test_layers.py``); all their modules."""


def modules() -> tuple[list[str], list[str]]:
    """The modules to document, the package first, and the notes on the optional ones skipped.

    Spelled out from the folders rather than walked by pdoc, which follows a package's ``__all__``
    and would leave out the subpackages and the modules a package does not re-export."""
    package = ROOT / "jampin"
    names = ["jampin"]
    names += [f"jampin.{path.stem}" for path in sorted(package.glob("*.py"))
              if not path.stem.startswith("_")]
    for layer in LAYERS:
        names.append(f"jampin.{layer}")
        names += [f"jampin.{layer}.{path.stem}" for path in sorted((package / layer).glob("*.py"))
                  if not path.stem.startswith("_")]
    assert not any(name.startswith(EXCLUDED) for name in names)
    notes = []
    for module, (dependency, extra) in OPTIONAL.items():
        if importlib.util.find_spec(dependency) is None:
            names.remove(module)
            notes.append(f"skipped {module}: it needs {dependency} (pip install 'jampin[{extra}]')")
    return names, notes


def _fix_named_tuples(module: object) -> None:
    """Let pdoc read the constructors of the module's NamedTuples: ``collections.namedtuple`` makes
    ``__new__`` in a module of its own (``namedtuple_Name``), where pdoc cannot evaluate the
    string annotations of ``from __future__ import annotations`` (``np.ndarray``). The constructor
    is named after the class's module, in this process only; it does not change what it does."""
    for value in vars(module).values():
        if (isinstance(value, type) and issubclass(value, tuple) and hasattr(value, "_fields")
                and value.__module__ == module.__name__
                and value.__new__.__module__.startswith("namedtuple_")):
            value.__new__.__module__ = value.__module__


def _members(doc: pdoc.doc.Doc):
    """``doc`` and every documented object under it (classes' members included), once each."""
    yield doc
    if isinstance(doc, pdoc.doc.Namespace):
        for member in doc.own_members:
            yield from _members(member)


def _has_attribute(owner: object, name: str) -> bool:
    """Whether ``owner.name`` exists, also for a dataclass field or annotated attribute without a
    default (which is not an attribute of the class itself)."""
    if hasattr(owner, name):
        return True
    if isinstance(owner, type):
        if dataclasses.is_dataclass(owner) and name in {f.name for f in dataclasses.fields(owner)}:
            return True
        if any(name in vars(klass).get("__annotations__", {}) for klass in owner.__mro__):
            return True
        # an instance attribute pdoc documents (set in ``__init__`` with an annotation or docstring)
        where = (owner.__module__, owner.__qualname__)
        return name in pdoc.doc.Class(*where, owner, where).members
    return False


def _lookup(owner: object, path: list[str]) -> bool:
    """Whether the dotted ``path`` resolves from ``owner``: all but the last name by ``getattr``."""
    for name in path[:-1]:
        if not hasattr(owner, name):
            return False
        owner = getattr(owner, name)
    return _has_attribute(owner, path[-1])


def _absolute(target: str) -> bool:
    """Whether ``target`` names a module, or an object inside one, by its full dotted name."""
    parts = target.split(".")
    for cut in range(len(parts), 0, -1):
        name = ".".join(parts[:cut])
        try:
            module = sys.modules.get(name) or importlib.import_module(name)
        except Exception:  # not a module (or one that cannot be imported here)
            continue
        return cut == len(parts) or _lookup(module, parts[cut:])
    return False


def resolves(target: str, module_name: str, qualname: str, obj: object) -> bool:
    """Whether the cross reference ``target``, written in the docstring of ``obj`` (``qualname`` in
    the module ``module_name``, where it is defined), names something: relative to ``obj`` if it is
    a class, to the classes around it, to its module, or as a full dotted name."""
    target = target.strip().lstrip("~").removesuffix("()")
    if "<" in target:  # `text <target>`
        target = target.rsplit("<", 1)[1].rstrip(">").strip()
    if target.startswith("."):
        target = module_name.rpartition(".")[0] + target
    module = sys.modules[module_name]
    scopes: list[object] = [module, builtins]
    owner: object = module
    for name in qualname.split(".")[:-1] if qualname else []:
        owner = getattr(owner, name, None)
        if owner is None:
            break
        scopes.insert(0, owner)  # the classes around ``obj``, innermost first
    if isinstance(obj, type):
        scopes.insert(0, obj)
    path = target.split(".")
    return any(_lookup(scope, path) for scope in scopes) or _absolute(target)


def broken_references(all_modules: dict[str, pdoc.doc.Module]) -> list[str]:
    """One line per explicit cross reference whose target does not exist, named after the module
    that defines the object (an object re-exported by a package is checked once)."""
    problems = []
    seen = set()
    for module in all_modules.values():
        for doc in _members(module):
            module_name, qualname = doc.taken_from
            if not doc.docstring or (module_name, qualname) in seen or module_name not in sys.modules:
                continue
            seen.add((module_name, qualname))
            for match in ROLE.finditer(doc.docstring):
                if not resolves(match.group(2), module_name, qualname, doc.obj):
                    where = f"{module_name}.{qualname}".rstrip(".")
                    problems.append(f"{where}: cross reference {match.group(0)} does not resolve")
    return problems


def build(out: Path) -> list[str]:
    """Write the reference into ``out``; return the problems found (empty: a clean build)."""
    names, notes = modules()
    for note in notes:
        print(f"note: {note}")
    pdoc.render.configure(docformat="google", show_source=False, search=True,
                          footer_text="jampin API reference")
    import jampin

    for name in names:
        _fix_named_tuples(importlib.import_module(name))

    # The public names are imported on first use by the package's ``__getattr__``; pdoc reads a
    # module's ``__dict__`` only, so this process puts them there (what a user gets).
    for name in jampin.__all__:
        vars(jampin).setdefault(name, getattr(jampin, name))
    problems = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        all_modules = {name: pdoc.doc.Module.from_name(name) for name in names}
        out.mkdir(parents=True, exist_ok=True)
        for module in all_modules.values():
            page = out / f"{module.fullname.replace('.', '/')}.html"
            page.parent.mkdir(parents=True, exist_ok=True)
            page.write_text(pdoc.render.html_module(module, all_modules), encoding="utf-8")
        (out / "index.html").write_text(
            pdoc.render.html_module(all_modules["jampin"], all_modules), encoding="utf-8")
        search = pdoc.render.search_index(all_modules)
        if search:
            (out / "search.js").write_text(search, encoding="utf-8")
    for warning in caught:
        line = f"{warning.category.__name__}: {str(warning.message).strip()}"
        if line not in problems:  # pdoc warns once per rendering of the same object
            problems.append(line)
    problems.extend(broken_references(all_modules))
    print(f"{len(all_modules)} modules documented in {out}")
    return problems


def main(argv: list[str] | None = None) -> int:
    """The command: build into ``--out``; exit 1, listing the problems, if there are any."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None,
                        help="folder for the HTML pages (default: a new temporary folder)")
    args = parser.parse_args(argv)
    out = args.out if args.out is not None else Path(tempfile.mkdtemp(prefix="jampin-api-"))
    sys.path.insert(0, str(ROOT))
    problems = build(out)
    if problems:
        print(f"{len(problems)} docstring problem(s), warnings are errors:", file=sys.stderr)
        for problem in problems:
            print(f"  {problem}", file=sys.stderr)
        return 1
    print(f"API reference: {out / 'index.html'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
