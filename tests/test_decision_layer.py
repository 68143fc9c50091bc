"""The decision and solver layers: named codes, one module calling Clarabel, public ``__all__``."""

from __future__ import annotations

import ast
from pathlib import Path

import jampin
from jampin import Verdict
from jampin.decision.decision_record import LP, METHODS, ROWS, STABILITY, VERTICES
from jampin.verdict import IMPOSSIBLE, NOT_STABLE, POSSIBLE, UNDETERMINED, VERDICT_CODES

PACKAGE = Path(jampin.__file__).parent


def modules() -> dict[str, ast.Module]:
    """Every module of the package, parsed (nothing is imported), by path relative to it."""
    return {
        path.relative_to(PACKAGE).as_posix(): ast.parse(path.read_text(encoding="utf-8"))
        for path in sorted(PACKAGE.rglob("*.py"))
    }


def imported(tree: ast.Module) -> set[str]:
    """The modules a module imports anywhere (also under ``if TYPE_CHECKING``), relative ones with their dots."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            names.add("." * node.level + (node.module or ""))
    return names


def test_verdict_codes_are_the_order_of_the_verdicts():
    assert VERDICT_CODES == tuple(Verdict)
    assert VERDICT_CODES[IMPOSSIBLE] is Verdict.IMPOSSIBLE
    assert VERDICT_CODES[POSSIBLE] is Verdict.POSSIBLE
    assert VERDICT_CODES[UNDETERMINED] is Verdict.UNDETERMINED
    assert VERDICT_CODES[NOT_STABLE] is Verdict.NOT_STABLE


def test_method_codes_name_the_methods():
    assert (METHODS[ROWS], METHODS[LP], METHODS[STABILITY], METHODS[VERTICES]) == METHODS
    assert METHODS == ("rows", "lp", "stability", "vertices")


def test_only_the_solver_layer_calls_clarabel():
    callers = {
        path for path, tree in modules().items()
        if any(name.split(".")[0] == "clarabel" for name in imported(tree))
    }
    assert callers == {"solvers/clarabel_backend.py"}


def test_exact_checks_do_not_import_results():
    assert not {".result", "jampin.analysis.result"} & imported(modules()["decision/exact.py"])


def exported(tree: ast.Module) -> list[str]:
    """The names a module's ``__all__`` assignments list (empty if it has none)."""
    names = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.Assign, ast.AugAssign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            if any(isinstance(target, ast.Name) and target.id == "__all__" for target in targets):
                names += [n.value for n in ast.walk(node.value) if isinstance(n, ast.Constant)]
    return names


def test_no_private_name_is_exported():
    lists = {path: exported(tree) for path, tree in modules().items()}
    assert "decide" in lists["decision/certificate.py"] and "JamAnalyzer" in lists["__init__.py"]
    private = {path: [name for name in names if name.startswith("_")] for path, names in lists.items()}
    assert not any(private.values()), private
