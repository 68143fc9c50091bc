"""An OMPL motion validator that rejects motions along which jamming is not proven impossible.

Jamming depends on the direction of motion (the planned joint velocities enter the
jamming matrix through their signs), so a state validity checker cannot express it:
a configuration may be safe when the hand moves one way and jam the other way. A
*motion* validator sees the direction. :class:`JamMotionValidator` checks a motion
``s1 → s2`` as a trajectory: it interpolates the states with the state space's own
``interpolate`` every ``step`` (in the space's distance units), turns each state into a
Pinocchio configuration and hands the samples to :func:`jampin.check_trajectory`, which
reads the velocities off them (the parameter runs from 0 to the motion's length; verdicts
do not depend on the speed, only on the direction).

A motion is **valid when every sample's verdict is in** ``accept`` (default: ``impossible``
only): ``possible``, ``undetermined`` and ``not-stable`` samples make it invalid, so a
planner keeps only motions along which jamming is proven impossible at every sample
(verdicts are taken at the samples; a change between two samples ``step`` apart goes unseen).

The edges are directed: a motion valid from A to B need not be valid from B to A
(docs/trajectory.md, "In OMPL": RRT, RRTConnect and RRT* check each edge in the direction
the path uses it; PRM and PRM* check an edge once and use it both ways).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
from ompl import base as ob

from jampin.analysis.analyzer import JamAnalyzer
from jampin.exceptions import InputError
from jampin.trajectory.batches import Efforts
from jampin.trajectory.check import check_trajectory
from jampin.trajectory.report import TrajectoryReport
from jampin.verdict import Verdict

Configuration = Callable[[ob.State], np.ndarray]
"""A function from an OMPL state to a Pinocchio configuration, shape (nq,)."""


@dataclass
class MotionCosts:
    """What the validator has spent so far (``time.perf_counter`` seconds), for benchmarks.

    Attributes:
        motions: motions checked (zero-length motions included).
        valid: motions found valid.
        samples: configurations analysed.
        configuration_seconds: time in the state → configuration function (IK, for instance).
        analysis_seconds: time in :func:`jampin.check_trajectory`.
    """

    motions: int = 0
    valid: int = 0
    samples: int = 0
    configuration_seconds: float = 0.0
    analysis_seconds: float = 0.0

    def per_motion(self) -> tuple[float, float]:
        """Mean seconds per checked motion: (configurations included, excluded)."""
        if self.motions == 0:
            return (0.0, 0.0)
        total = self.configuration_seconds + self.analysis_seconds
        return (total / self.motions, self.analysis_seconds / self.motions)


class JamMotionValidator(ob.MotionValidator):
    """Valid motions are those along which jamming is proven impossible at every sample.

    Args:
        si: the planner's space information (``validator`` is then given to
            ``si.setMotionValidator``; keep a reference to it while planning).
        analyzer: the plan's analyzer (model, contacts, roles).
        configuration: state → configuration, shape (nq,) in Pinocchio's order (an inverse
            kinematics, for instance). ``None`` when the state space is the robot's joint
            space: a real-vector space of dimension ``nq`` whose coordinates are q.
        step: the largest distance between two samples of a motion, in the state space's
            distance units (> 0); a motion gets at least 3 samples.
        tau: efforts of the effort-controlled joints, as for :func:`jampin.check_trajectory`.
        jammed: the jammed joints, as for :func:`jampin.check_trajectory`.
        accept: the verdicts a sample may have for the motion to be valid.

    Raises:
        InputError: a bad ``analyzer``, ``configuration``, ``step``, ``accept``, ``tau`` or
            ``jammed`` (efforts and jammed joints are read once, here, as the analyzer reads them).
        UnknownNameError: ``tau`` or ``jammed`` names a joint the analyzer does not have in that role.
    """

    def __init__(
        self,
        si: ob.SpaceInformation,
        analyzer: JamAnalyzer,
        configuration: Configuration | None = None,
        *,
        step: float = 0.005,
        tau: Efforts | None = None,
        jammed: list[str] | str | None = None,
        accept: Iterable[Verdict | str] = (Verdict.IMPOSSIBLE,),
    ) -> None:
        super().__init__(si)
        if not isinstance(analyzer, JamAnalyzer):
            raise InputError("analyzer", f"must be a jampin.JamAnalyzer, got {type(analyzer).__name__}")
        if isinstance(step, bool) or not isinstance(step, (int, float)) or not 0.0 < step < math.inf:
            raise InputError("step", f"must be a finite distance > 0, got {step!r}")
        self._space = si.getStateSpace()
        self._nq = analyzer.model.nq
        if configuration is None and self._space.getDimension() != self._nq:
            raise InputError(
                "configuration",
                f"is needed: the state space has dimension {self._space.getDimension()}, "
                f"not the model's nq = {self._nq}",
            )
        if configuration is not None and not callable(configuration):
            raise InputError("configuration", f"must be a function of a state, got {configuration!r}")
        self.accept = frozenset(_verdict(v) for v in accept)
        if not self.accept:
            raise InputError("accept", "must name at least one verdict")
        self.si, self.analyzer, self.step = si, analyzer, float(step)
        self.tau, self.jammed = tau, jammed
        analyzer.policy_of(jammed)  # an unknown policy or joint name is refused here, not at the first motion
        #: ``tau`` as the analyzer's group-I efforts (n_I,), validated once (None: zero efforts).
        self._efforts = None if tau is None or isinstance(tau, np.ndarray) and tau.ndim > 1 else analyzer.efforts(tau)
        self._configuration = configuration
        self._scratch = si.allocState()  # interpolated states, one at a time (no state per sample)
        self.costs = MotionCosts()
        self.last_report: TrajectoryReport | None = None

    def checkMotion(self, s1: ob.State, s2: ob.State, *last_valid: object) -> bool:
        """Whether the motion ``s1 → s2`` is valid (every sample's verdict in ``accept``).

        A zero-length motion moves no joint and cannot jam: it is valid. OMPL's overload
        that reports the last valid state is not offered (RRT, RRTConnect and RRT* do not call it).
        """
        if last_valid:
            raise InputError("last_valid", "checkMotion(s1, s2, last_valid) is not supported")
        report = self.check(s1, s2)
        valid = report is None or all(v in self.accept for v in report.verdicts)
        self.costs.valid += valid
        return valid

    def check(self, s1: ob.State, s2: ob.State) -> TrajectoryReport | None:
        """The trajectory report of the motion ``s1 → s2`` (``None`` for a zero-length motion)."""
        self.costs.motions += 1
        distance = self._space.distance(s1, s2)
        if distance == 0.0:
            self.last_report = None
            return None
        count = max(3, math.ceil(distance / self.step) + 1)
        fractions = np.linspace(0.0, 1.0, count)
        started = time.perf_counter()
        q = np.array([self.configuration(self._between(s1, s2, u)) for u in fractions])
        analysed = time.perf_counter()
        efforts = self.tau if self._efforts is None else self._efforts
        report = check_trajectory(self.analyzer, q, times=fractions * distance, tau=efforts, jammed=self.jammed)
        self.costs.configuration_seconds += analysed - started
        self.costs.analysis_seconds += time.perf_counter() - analysed
        self.costs.samples += count
        self.last_report = report
        return report

    def configuration(self, state: ob.State) -> np.ndarray:
        """The Pinocchio configuration of ``state``, shape (nq,)."""
        if self._configuration is None:
            return np.array([state[i] for i in range(self._nq)], dtype=float)
        q = np.asarray(self._configuration(state), dtype=float)
        if q.shape != (self._nq,):
            raise InputError("configuration", f"must return shape ({self._nq},), got {q.shape}")
        return q

    def _between(self, s1: ob.State, s2: ob.State, fraction: float) -> ob.State:
        """The state at ``fraction`` of the way from ``s1`` to ``s2`` (the space's interpolation), in a
        scratch state that the next call overwrites (``configuration`` reads it at once)."""
        if fraction == 0.0:
            return s1
        if fraction == 1.0:
            return s2
        self._space.interpolate(s1, s2, fraction, self._scratch)
        return self._scratch


def _verdict(value: Verdict | str) -> Verdict:
    try:
        return Verdict(value)
    except ValueError:
        valid = ", ".join(v.value for v in Verdict)
        raise InputError("accept", f"unknown verdict {value!r}; valid verdicts are: {valid}") from None
