"""What an analysis needs, built once per :class:`jampin.JamAnalyzer`: :class:`AnalysisSetup`;
and what each call hands to the pipelines: :class:`StackInput`.

Both pipelines (the numpy reference, :mod:`jampin.analysis.stacked_analysis`, and the
compiled one, :mod:`jampin.analysis.compiled_analysis`) read the model, the contact
layout, the role partition and the tolerances from the setup, and the validated
configurations, velocities, efforts and E_J candidates from the input record, so
neither needs the analyzer itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from jampin.analysis.batch_context import BatchContext
from jampin.contacts.kinematics import KinematicsPlan
from jampin.contacts.layout import ContactLayout
from jampin.decision.certificate import MarginPrograms
from jampin.roles import RolePartition
from jampin.tolerances import Tolerances


@dataclass(frozen=True, eq=False)
class AnalysisSetup:
    """The fixed part of an analysis (world frame, SI units).

    Attributes:
        model: the Pinocchio model; ``data`` its ``pin.Data``, owned by the analyzer
            (the pipelines write into it).
        layout: the contacts' constraint rows, intensities and friction columns.
        partition: the roles of the velocity coordinates (groups I and II).
        kinematics_plan: how the contact points, normals and Jacobians are evaluated.
        tolerances: the numerical tolerances.
        plane: the world unit normal of a planar analysis, or None in 3D.
        margin_programs: the set-up margin LPs of the decision, reused from call to call.
        context: what every batch result shares (labels, layout, tolerances).
        one, two: the group-I and group-II coordinates, as slices where contiguous.
        contact_names, sliding_names, intensity_labels, position_labels: labels of the
            contacts, the sliding contacts, the intensities and the group-II coordinates.
    """

    model: pin.Model
    data: pin.Data
    layout: ContactLayout
    partition: RolePartition
    kinematics_plan: KinematicsPlan
    tolerances: Tolerances
    plane: np.ndarray | None
    margin_programs: MarginPrograms
    context: BatchContext
    one: slice | np.ndarray
    two: slice | np.ndarray
    contact_names: tuple[str, ...]
    sliding_names: tuple[str, ...]
    intensity_labels: tuple[str, ...]
    position_labels: tuple[str, ...]

    @property
    def planar(self) -> bool:
        """True for a planar analysis."""
        return self.plane is not None


@dataclass(frozen=True, eq=False)
class StackInput:
    """The validated inputs of B configurations, as the pipelines take them.

    Attributes:
        qs: configurations, (B, nq).
        v_two: planned group-II velocities, (B, n_II) [m/s or rad/s].
        tau_one: group-I efforts, (B, n_I) [N or N·m].
        candidates: the group-II coordinates that may be jammed before the pipeline's
            rules (:mod:`jampin.analysis.jammed` chooses E_J among them), (B, n_II) bool.
        policy: the E_J policy code of each configuration, (B,) int8.
        check_q: check that each q is normalized (a single analysis did already).
        noted: whether an error names its configuration (None: when ``check_q``).
    """

    qs: np.ndarray
    v_two: np.ndarray
    tau_one: np.ndarray
    candidates: np.ndarray
    policy: np.ndarray
    check_q: bool
    noted: bool | None = None

    def __len__(self) -> int:
        return len(self.qs)

    @property
    def note(self) -> bool:
        """True when an error carries a note naming its configuration."""
        return self.check_q if self.noted is None else self.noted

    def rows(self, index: np.ndarray) -> StackInput:
        """The configurations ``index`` only."""
        return StackInput(
            self.qs[index], self.v_two[index], self.tau_one[index], self.candidates[index],
            self.policy[index], self.check_q, self.noted,
        )
