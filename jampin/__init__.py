"""jampin: tells manipulation planners when quasistatic jamming is impossible.

The public entry point is :class:`JamAnalyzer`; see ``README.md``. The names here
are what a planner needs: the analyzer and its contacts, results and verdicts, the
plan and trajectory entry points, and the base errors. Everything else is in the
subpackage of its layer (``jampin.contacts``, ``jampin.analysis``, ``jampin.plan``,
...; README.md, "Layout"), e.g. ``from jampin.plan.friction import critical_friction``.
"""

from jampin.cli import interrupt as _interrupt

try:  # importing Pinocchio, coal and numba takes seconds: Ctrl-C may come meanwhile
    from jampin.advice.compliance import search_roles
    from jampin.advice.diagnosis import diagnose
    from jampin.analysis.analyzer import JamAnalyzer
    from jampin.analysis.batch import BatchResult
    from jampin.analysis.jammed import JamPolicy
    from jampin.analysis.result import JamResult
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
except KeyboardInterrupt:
    _interrupt.interrupted_while_importing()  # the command exits 130 with one line; a library user gets the exception
    raise

__version__ = "0.1.0"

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


def __getattr__(name: str) -> object:
    """Made on first use, not by ``import jampin``: ``jampin.view`` (the browser view,
    :func:`jampin.browser.serve.view`) and ``jampin.scenes`` (the bundled examples)."""
    if name == "view":
        from jampin.browser.serve import view

        return view
    if name == "scenes":
        import importlib

        return importlib.import_module("jampin.scenes")
    raise AttributeError(f"module 'jampin' has no attribute {name!r}")


_LAYERS = (
    "solvers", "decision", "contacts", "robots", "geometry", "analysis", "plan", "trajectory",
    "advice", "files", "plots", "browser", "cli", "scenes",
)


def __dir__() -> list[str]:
    """The public names and the subpackages (``import jampin.plan.friction`` and so on)."""
    return sorted([*__all__, "__version__", *_LAYERS])
