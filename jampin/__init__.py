"""jampin: tells manipulation planners when quasistatic jamming is impossible.

The public entry point is :class:`JamAnalyzer`; see ``README.md``. The names here
are what a planner needs: the analyzer and its contacts, results and verdicts, the
plan and trajectory entry points, and the base errors. Everything else is in the
subpackage of its layer (``jampin.contacts``, ``jampin.analysis``, ``jampin.plan``,
...; README.md, "Layout"), e.g. ``from jampin.plan.friction import critical_friction``.

``import jampin`` itself imports nothing heavy: each public name is imported from its
module on first use (``jampin.JamAnalyzer``, ``from jampin import sweep``), so the
``jampin`` command loads Pinocchio, numba, Clarabel, scipy or matplotlib only when the
command it runs needs them.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the same names as the table below, for type checkers and readers
    from jampin.advice.compliance import search_roles
    from jampin.advice.diagnosis import diagnose
    from jampin.analysis.analyzer import JamAnalyzer
    from jampin.analysis.batch import BatchResult
    from jampin.analysis.jammed import JamPolicy
    from jampin.analysis.result import JamResult
    from jampin.browser.serve import view
    from jampin.contacts.contact import Contact, Mode, VertexFaceContact
    from jampin.contacts.face_contact import FaceContact
    from jampin.exceptions import ContactError, InputError, JampinError
    from jampin.geometry.geometry_contacts import ContactPair, GeometryContacts
    from jampin.plan.boundaries import find_boundaries
    from jampin.plan.executor import ProcessPool
    from jampin.plan.recipes import SceneRecipe
    from jampin.plan.sweep import Sweep, sweep
    from jampin.roles import Role
    from jampin.tolerances import Tolerances
    from jampin.trajectory.attachments import Attachment
    from jampin.trajectory.check import TrajectoryReport, check_trajectory
    from jampin.verdict import Verdict

__version__ = "0.1.0"

_HOMES = {
    "Attachment": "jampin.trajectory.attachments",
    "BatchResult": "jampin.analysis.batch",
    "Contact": "jampin.contacts.contact",
    "ContactError": "jampin.exceptions",
    "ContactPair": "jampin.geometry.geometry_contacts",
    "FaceContact": "jampin.contacts.face_contact",
    "GeometryContacts": "jampin.geometry.geometry_contacts",
    "InputError": "jampin.exceptions",
    "JamAnalyzer": "jampin.analysis.analyzer",
    "JamPolicy": "jampin.analysis.jammed",
    "JamResult": "jampin.analysis.result",
    "JampinError": "jampin.exceptions",
    "Mode": "jampin.contacts.contact",
    "ProcessPool": "jampin.plan.executor",
    "Role": "jampin.roles",
    "SceneRecipe": "jampin.plan.recipes",
    "Sweep": "jampin.plan.sweep",
    "Tolerances": "jampin.tolerances",
    "TrajectoryReport": "jampin.trajectory.check",
    "Verdict": "jampin.verdict",
    "VertexFaceContact": "jampin.contacts.contact",
    "check_trajectory": "jampin.trajectory.check",
    "diagnose": "jampin.advice.diagnosis",
    "find_boundaries": "jampin.plan.boundaries",
    "search_roles": "jampin.advice.compliance",
    "sweep": "jampin.plan.sweep",
    "view": "jampin.browser.serve",
}
"""The module each public name is imported from, on first use."""

__all__ = [
    "Attachment",
    "BatchResult",
    "Contact",
    "ContactError",
    "ContactPair",
    "FaceContact",
    "GeometryContacts",
    "InputError",
    "JamAnalyzer",
    "JamPolicy",
    "JamResult",
    "JampinError",
    "Mode",
    "ProcessPool",
    "Role",
    "SceneRecipe",
    "Sweep",
    "Tolerances",
    "TrajectoryReport",
    "Verdict",
    "VertexFaceContact",
    "check_trajectory",
    "diagnose",
    "find_boundaries",
    "search_roles",
    "sweep",
    "view",
]
assert set(__all__) == set(_HOMES)  # one name, one home


def __getattr__(name: str) -> object:
    """A public name (:data:`__all__`), imported from its module on first use and kept;
    also ``jampin.scenes`` (the bundled examples), never imported by ``import jampin``."""
    if name in _HOMES:
        value = getattr(importlib.import_module(_HOMES[name]), name)
        globals()[name] = value  # the next use is a plain attribute
        return value
    if name == "scenes":
        return importlib.import_module("jampin.scenes")
    raise AttributeError(f"module 'jampin' has no attribute {name!r}")


_LAYERS = (
    "solvers", "decision", "contacts", "robots", "geometry", "analysis", "plan", "trajectory",
    "advice", "files", "plots", "browser", "cli", "scenes",
)


def __dir__() -> list[str]:
    """The public names and the subpackages (``import jampin.plan.friction`` and so on)."""
    return sorted([*__all__, "__version__", *_LAYERS])
