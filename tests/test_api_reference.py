"""The API reference: ``tools/make_api_reference.py`` builds it with warnings as errors.

This is how CI builds the reference: the script runs in a subprocess into a temporary folder,
must exit 0 (no pdoc warning, no cross reference of a docstring that does not resolve), and the
pages a planner looks for must be there with their signatures and first docstring lines.
"""

from __future__ import annotations

import html
import importlib.util
import inspect
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "tools" / "make_api_reference.py"


def _text(page: Path) -> str:
    """The page's text without tags, entities decoded, whitespace runs as one space."""
    return re.sub(r"\s+", " ", html.unescape(re.sub(r"<[^>]+>", "", page.read_text("utf-8"))))


def _first_line(obj: object) -> str:
    return inspect.getdoc(obj).splitlines()[0]


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("api")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    run = subprocess.run([sys.executable, str(SCRIPT), "--out", str(out)], capture_output=True,
                         text=True, env=env, timeout=600)
    assert run.returncode == 0, f"the build reported problems:\n{run.stdout}\n{run.stderr}"
    assert "docstring problem" not in run.stderr
    return out


def _signature(text: str, name: str) -> str:
    """The rendered signature ``name( ... )`` that follows ``class name`` or ``def name``."""
    start = text.index(f"{name}(", re.search(rf"(class|def) {re.escape(name)}\b", text).start())
    return text[start : text.index(")", start) + 1]


def test_the_reference_has_the_package_and_every_layer(reference: Path) -> None:
    assert (reference / "index.html").is_file()
    for layer in ("contacts", "analysis", "plan", "trajectory", "advice", "geometry", "decision",
                  "solvers", "files", "robots", "plots", "planners", "browser"):
        assert (reference / "jampin" / f"{layer}.html").is_file(), layer
    assert not (reference / "jampin" / "cli").exists()
    assert not (reference / "jampin" / "scenes").exists()


def test_face_contact_has_its_signature(reference: Path) -> None:
    from jampin import FaceContact

    text = _text(reference / "jampin.html")
    assert _first_line(FaceContact) in text
    signature = _signature(text, "FaceContact")
    assert signature.startswith("FaceContact( name: str, vertex_body: str, vertices:")
    for parameter in inspect.signature(FaceContact).parameters:
        assert f"{parameter}:" in signature, parameter


def test_jam_result_has_its_fields(reference: Path) -> None:
    import dataclasses

    from jampin import JamResult

    page = (reference / "jampin.html").read_text("utf-8")
    text = _text(reference / "jampin.html")
    assert _first_line(JamResult) in text
    for field in dataclasses.fields(JamResult):
        assert f'id="JamResult.{field.name}"' in page, field.name
    for method in ("verify", "explain"):
        assert f'id="JamResult.{method}"' in page
        assert _first_line(getattr(JamResult, method)) in text


def test_diagnosis_summary_and_propose_efforts(reference: Path) -> None:
    from jampin.advice.diagnosis import Diagnosis
    from jampin.advice.role_advice import propose_efforts

    page = (reference / "jampin" / "advice" / "diagnosis.html").read_text("utf-8")
    text = _text(reference / "jampin" / "advice" / "diagnosis.html")
    assert 'id="Diagnosis.summary"' in page
    assert "def summary(self) -> str:" in text
    assert _first_line(Diagnosis.summary) in text

    text = _text(reference / "jampin" / "advice" / "role_advice.html")
    assert _first_line(propose_efforts) in text
    signature = _signature(text, "propose_efforts")
    for parameter in inspect.signature(propose_efforts).parameters:
        assert f"{parameter}:" in signature, parameter
    assert "-> EffortProposal:" in text


def test_a_broken_cross_reference_is_found() -> None:
    """The check behind "warnings as errors" for references, which pdoc alone leaves silent."""
    spec = importlib.util.spec_from_file_location("make_api_reference", SCRIPT)
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    import jampin.advice.holding  # noqa: F401  (the module the references are read from)

    where = ("jampin.advice.holding", "holding_efforts")
    assert tool.resolves("jampin.advice.compliance.search_roles", *where, None)
    assert tool.resolves("jampin.analysis.analyzer.JamAnalyzer.intensity_labels", *where, None)
    assert tool.resolves("open", *where, None)
    assert not tool.resolves("search_roles", *where, None)  # not a name of that module
    assert not tool.resolves("jampin.analysis.analyzer.JamAnalyzer.no_such_field", *where, None)
