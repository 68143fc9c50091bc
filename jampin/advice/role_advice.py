"""Efforts that make a plan first-order stable: :func:`propose_efforts`.

:func:`propose_efforts` answers "which efforts should the effort-controlled
joints apply?" with the effort LP of :mod:`jampin.advice.effort_lp` (the
contact intensities are affine in those efforts, eq. 2, so efforts decide only
condition 3). When no joint is effort-controlled it does not stop there: it
makes each position-controlled joint effort-controlled in turn
(:func:`jampin.advice.analyzer_roles.compliant_joints`, a real analysis each)
and names the joints for which stabilizing efforts then exist, or says why none
can be (the analyzer's count of passive + effort coordinates against constraint rows).
(Why a role search found no assignment: :func:`jampin.advice.assignments.explain_search`.)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from jampin.advice.analyzer_roles import compliant_joints
from jampin.advice.effort_lp import POLYGON_SIDES, SLACK, EffortProposal, stabilizing_efforts
from jampin.analysis.analyzer import JamAnalyzer, JointValues
from jampin.roles import Role

__all__ = ["POLYGON_SIDES", "SLACK", "EffortProposal", "propose_efforts"]


def propose_efforts(
    analyzer: JamAnalyzer,
    q: Sequence[float] | np.ndarray,
    v_plan: JointValues,
    tau: Mapping[str, float] | None = None,
    jammed: Sequence[str] | None = None,
    limit: float | Mapping[str, float] | None = None,
    slack: float | None = None,
) -> EffortProposal:
    """Efforts of the effort-controlled joints putting every contact strictly inside its cone.

    The arguments and the LP are those of :func:`jampin.advice.effort_lp.stabilizing_efforts`
    (``q, v_plan, jammed`` as for :meth:`JamAnalyzer.analyze`; ``tau`` [N, N·m] by joint name;
    ``limit`` on each effort; ``slack`` [N] kept at every contact).

    Returns:
        An :class:`EffortProposal` (``tau`` None and a ``reason`` when there is
        none). With no effort-controlled joint the reason names the position-
        controlled joints that could be made compliant (checked by
        :func:`jampin.advice.analyzer_roles.compliant_joints`), or why none can.
    """
    if analyzer.partition.joints_with_role(Role.EFFORT):
        return stabilizing_efforts(analyzer, q, v_plan, tau, jammed, limit, slack)
    found = compliant_joints(analyzer, q, v_plan, tau, jammed)
    if found.joints:
        step = (f"make one of {list(found.joints)} effort-controlled (roles=) and call propose_efforts "
                "again with the new analyzer")
    else:
        step = ("a compliant joint needs one more constraint row than the passive coordinates fill: change "
                "the contact modes (a sliding contact planned rolling adds 1 row in a plane, 2 in 3D) and "
                "run jampin.search_roles on the new plan, or change the motion or the passive joints' efforts")
    return EffortProposal(None, np.nan, None, f"no joint is effort-controlled; {found.summary()}; next: {step}")
