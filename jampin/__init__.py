"""jampin: tells manipulation planners when quasistatic jamming is impossible.

The public entry point is :class:`JamAnalyzer`; see ``README.md``.
"""

from . import interrupt as _interrupt

try:  # importing Pinocchio, coal and numba takes seconds: Ctrl-C may come meanwhile
    from .analyzer import JamAnalyzer
    from .batch import BatchResult
    from .boundaries import Boundary, BoundarySearch, find_boundaries
    from .compliance import ComplianceSearch, RoleAssignment, holding_efforts, search_roles
    from .contact import BoundContacts, Contact, ContactSource, Mode, VertexFaceContact
    from .diagnosis import Diagnosis, diagnose
    from .clearance import OnSurfaces
    from .face_contact import FaceContact
    from .geometry import ContactPair, GeometryContacts
    from .exact import ExactProof, require_exact, verify_exact
    from .executor import ProcessPool, map_chunks
    from .exceptions import (
        ContactError,
        InputError,
        JampinError,
        NoSlipError,
        PenetrationError,
        PlanarSystemError,
        RoleError,
        UnknownNameError,
        UrdfError,
        WorkerError,
    )
    from .friction import CriticalFriction, critical_friction, with_friction
    from .friction_box import IntervalVerdict, verdict_over_intervals
    from .jammed import JamPolicy
    from .jamming_matrix import JammingMatrix
    from .recipes import SceneRecipe
    from .report import plan_report
    from .result import Conditioning, JamResult
    from .role_advice import EffortProposal, explain_search, propose_efforts
    from .roles import Role
    from .sweep import Sweep, sweep
    from .stability import StabilityFailure
    from .tolerances import Tolerances
    from .trajectory import Interval, Phase, TrajectoryReport, check_trajectory
    from .verdict import Verdict
except KeyboardInterrupt:
    _interrupt.interrupted_while_importing()  # the command exits 130 with one line; a library user gets the exception
    raise

__version__ = "0.1.0"

__all__ = [
    "BatchResult",
    "Boundary",
    "BoundarySearch",
    "BoundContacts",
    "ComplianceSearch",
    "Conditioning",
    "Contact",
    "ContactError",
    "ContactPair",
    "ContactSource",
    "CriticalFriction",
    "Diagnosis",
    "EffortProposal",
    "ExactProof",
    "FaceContact",
    "GeometryContacts",
    "InputError",
    "Interval",
    "IntervalVerdict",
    "JamAnalyzer",
    "JamPolicy",
    "JammingMatrix",
    "JampinError",
    "JamResult",
    "Mode",
    "NoSlipError",
    "OnSurfaces",
    "PenetrationError",
    "Phase",
    "PlanarSystemError",
    "ProcessPool",
    "Role",
    "RoleAssignment",
    "RoleError",
    "SceneRecipe",
    "StabilityFailure",
    "Sweep",
    "Tolerances",
    "TrajectoryReport",
    "UnknownNameError",
    "UrdfError",
    "Verdict",
    "WorkerError",
    "VertexFaceContact",
    "check_trajectory",
    "critical_friction",
    "diagnose",
    "explain_search",
    "find_boundaries",
    "holding_efforts",
    "map_chunks",
    "plan_report",
    "propose_efforts",
    "require_exact",
    "search_roles",
    "sweep",
    "verdict_over_intervals",
    "verify_exact",
    "view",
    "with_friction",
]


def __getattr__(name: str) -> object:
    """Made on first use, not by ``import jampin``: ``jampin.view`` (the browser view,
    :func:`jampin.view_serve.view`) and ``jampin.scenes`` (the bundled examples)."""
    if name == "view":
        from .view_serve import view

        return view
    if name == "scenes":
        import importlib

        return importlib.import_module("jampin.scenes")
    raise AttributeError(f"module 'jampin' has no attribute {name!r}")
