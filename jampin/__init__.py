"""jampin: tells manipulation planners when quasistatic jamming is impossible.

The public entry point is :class:`JamAnalyzer`; see ``README.md``.
"""

from .analyzer import JamAnalyzer
from .contact import BoundContacts, Contact, ContactSource, Mode, VertexFaceContact
from .exact import ExactProof, require_exact, verify_exact
from .exceptions import (
    ContactError,
    InputError,
    JampinError,
    NoSlipError,
    PlanarSystemError,
    RoleError,
    UnknownNameError,
)
from .jamming_matrix import JammingMatrix
from .result import Conditioning, JamResult
from .roles import Role
from .sweep import Sweep, sweep
from .stability import StabilityFailure
from .tolerances import Tolerances
from .verdict import Verdict

__version__ = "0.1.0"

__all__ = [
    "BoundContacts",
    "Conditioning",
    "Contact",
    "ContactError",
    "ContactSource",
    "ExactProof",
    "InputError",
    "JamAnalyzer",
    "JamResult",
    "JammingMatrix",
    "JampinError",
    "Mode",
    "NoSlipError",
    "PlanarSystemError",
    "Role",
    "RoleError",
    "StabilityFailure",
    "Sweep",
    "Tolerances",
    "UnknownNameError",
    "VertexFaceContact",
    "Verdict",
    "require_exact",
    "sweep",
    "verify_exact",
]
