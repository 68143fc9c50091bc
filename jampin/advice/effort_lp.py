"""The effort LP behind :func:`jampin.advice.role_advice.propose_efforts`: :func:`stabilizing_efforts`.

:func:`stabilizing_efforts` answers "which efforts should the effort-controlled
joints apply?". The contact intensities are affine in those efforts
(``c = Φ_I⁻¹ (g_I − τ_I)``, eq. 2) and the jamming matrix does not depend on
them, so efforts decide only condition 3: every rolling contact strictly
inside its friction cone and every sliding contact compressive. The affine
map is read off the analyzer itself (one batch: the efforts given, and each
effort coordinate moved by 1), then a linear program over τ maximizes the
smallest slack ``s`` of

* ``c_n ≥ s`` for every contact (``c ≥ s`` for a sliding one),
* ``±c_t ≤ μ c_n − s`` in a plane, and in 3D ``u_k · c_t ≤ μ cos(π/P) c_n − s``
  for P unit directions ``u_k`` (the polygon inscribed in the cone: inside it
  means strictly inside the cone),

within ``|τ_j| ≤ limit_j``; a second LP then finds the smallest efforts
(``Σ|τ_j|``) that keep a target slack: ``min(s*/2, 0.1 · max(1 N, |c|_∞))``
by default, c the intensities for the given efforts (without a target the
smallest efforts would be the ones on the border of a cone, and with the
best slack the ones at the limits whenever gravity does not matter). The proposal is re-analysed: it is
returned only if the analyzer finds condition 3 satisfied with the exact cone.
Faces enter with the analysis's own face state at q (:func:`jampin.contacts.patch.all_face_states`):
a sliding face by ``N ≥ s`` and ``N·h_e(CoP)/w_e ≥ s`` for each edge e (the test of
:func:`jampin.analysis.stability.face_cones`, linear in its reported intensities); a rolling
edge in a plane by its two end forces ``≥ s`` and ``μN ∓ F_t ≥ s`` (exactly as
:func:`jampin.analysis.wrench_cone.edge_inside`). A rolling polygon in 3D is not proposed
for: its condition is a cone program over the vertex forces, not rows of this LP.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from jampin import solvers
from jampin.analysis.analyzer import JamAnalyzer, JointValues
from jampin.analysis.result import JamResult
from jampin.analysis.stacked_analysis import configuration_view
from jampin.contacts.contact import Mode
from jampin.contacts.patch import all_face_states
from jampin.exceptions import InputError
from jampin.roles import Role
from jampin.solvers import LinearProgram, Status

#: A proposal must keep its contacts inside their cones by more than this (relative to max|c|).
SLACK = 1e-9

POLYGON_SIDES = 8


@dataclass(frozen=True)
class EffortProposal:
    """Efforts for the effort-controlled joints that make the plan first-order stable, or why none.

    Attributes:
        tau: the efforts by joint name [N, N·m] (the passive joints' as given),
            or None if no proposal was found.
        slack: the cone slack the proposal keeps at every contact in the LP [N]
            (the best achievable when there is no proposal; NaN if unknown).
        result: the analysis with the proposed efforts (None if no proposal).
        reason: why there is no proposal ("" when there is one).
    """

    tau: dict[str, float] | None
    slack: float
    result: JamResult | None
    reason: str = ""


def stabilizing_efforts(
    analyzer: JamAnalyzer,
    q: Sequence[float] | np.ndarray,
    v_plan: JointValues,
    tau: Mapping[str, float] | None = None,
    jammed: Sequence[str] | None = None,
    limit: float | Mapping[str, float] | None = None,
    slack: float | None = None,
) -> EffortProposal:
    """Efforts of the effort-controlled joints putting every contact strictly inside its cone.

    Args:
        analyzer: the analyzer (its roles say which joints are effort-controlled).
        q, v_plan, jammed: as for :meth:`JamAnalyzer.analyze`.
        tau: efforts of the passive joints (and starting efforts of the
            effort-controlled ones) by joint name [N, N·m]; default 0.
        limit: bound on each proposed effort, a number or by joint name.
            Default: the model's ``effortLimit`` where finite and positive, else
            ``10 · max(1, |g(q)|_∞, |c|_∞)`` with c the intensities for ``tau``.
        slack: the cone slack [N] the proposal must keep at every contact
            (default: module docstring); capped at the best achievable.

    Returns:
        An :class:`EffortProposal` (``tau`` None and a ``reason`` when there is none).
    """
    model = analyzer.model
    efforts = list(analyzer.partition.joints_with_role(Role.EFFORT))
    if not efforts:
        return EffortProposal(None, np.nan, None, "no joint is effort-controlled")
    polygons = rolling_polygons(analyzer)
    if polygons:
        return EffortProposal(None, np.nan, None, (
            f"the rolling faces {polygons} have a contact wrench cone condition (a cone program over "
            "their vertex forces), which the effort LP does not model; give their efforts by hand"
        ))
    group_one = list(analyzer.partition.group_one)
    columns = []
    for name in efforts:
        joint = model.joints[model.getJointId(name)]
        if joint.nv != 1:
            raise InputError("efforts", f"effort-controlled joint {name!r} has {joint.nv} coordinates; one is supported")
        columns.append(group_one.index(joint.idx_v))
    start_efforts = analyzer.efforts(tau)  # group I, read (and checked) as analyze() reads it
    given = dict(tau or {})
    rows = np.tile(start_efforts, (len(efforts) + 1, 1))
    rows[np.arange(1, len(efforts) + 1), columns] += 1.0
    q = np.asarray(q, dtype=float)
    batch = analyzer.analyze_batch(np.tile(q, (len(rows), 1)), _stack(v_plan), rows, jammed)
    if batch.failed[0] in (1, 2):
        failure = batch.failure(0)
        return EffortProposal(None, np.nan, None, f"efforts cannot help: {failure.detail}")
    c0 = batch.intensities[0]
    gain = batch.intensities[1:] - c0  # (n_e, m): c(τ_E) = c0 + gainᵀ (τ_E − τ_E⁰), exactly affine
    start = rows[0, columns]
    bounds = _limits(model, efforts, limit, q, c0)
    rows_g, rows_h = _cone_rows(analyzer, q, c0, gain)
    best = _max_slack(rows_g, rows_h, start, bounds)
    if best is None:
        return EffortProposal(None, np.nan, None, "the effort LP failed (solver trouble); no proposal")
    best_slack, _ = best
    if not best_slack > SLACK * max(1.0, float(np.abs(c0).max())):
        return EffortProposal(
            None, slack, None,
            f"no efforts with |tau| <= {dict(zip(efforts, bounds.tolist()))} put every contact strictly "
            f"inside its friction cone (best slack {best_slack:.3g} N)",
        )
    target = min(0.5 * best_slack, 0.1 * max(1.0, float(np.abs(c0).max())) if slack is None else float(slack))
    if not target > 0.0:
        raise InputError("slack", f"must be positive [N], got {slack!r}")
    chosen = _smallest(rows_g, rows_h, start, bounds, target)
    if chosen is None:
        return EffortProposal(None, best_slack, None, "the effort LP failed (solver trouble); no proposal")
    proposal = given | {name: float(value) for name, value in zip(efforts, chosen)}
    result = analyzer.analyze(q, v_plan, proposal, jammed)
    if result.failure is not None:
        return EffortProposal(None, target, result, f"the proposed efforts fail the exact check: {result.failure.detail}")
    return EffortProposal(proposal, target, result)


def _stack(v_plan: JointValues) -> JointValues:
    """``v_plan`` as :meth:`JamAnalyzer.analyze_batch` broadcasts it to every row."""
    return v_plan if isinstance(v_plan, Mapping) else np.asarray(v_plan, dtype=float)


def _limits(model: pin.Model, efforts: list[str], limit, q: np.ndarray, c0: np.ndarray) -> np.ndarray:
    values = []
    scale = 10.0 * max(1.0, float(np.abs(pin.computeGeneralizedGravity(model, model.createData(), q)).max()),
                       float(np.abs(c0).max()))
    for name in efforts:
        if isinstance(limit, Mapping):
            value = limit.get(name)
        else:
            value = limit
        if value is None:
            own = float(model.effortLimit[model.joints[model.getJointId(name)].idx_v])
            value = own if math.isfinite(own) and own > 0.0 else scale
        if not (math.isfinite(float(value)) and float(value) > 0.0):
            raise InputError("limit", f"must be a positive number for {name!r}, got {value!r}")
        values.append(float(value))
    return np.array(values)


def _cone_rows(
    analyzer: JamAnalyzer, q: np.ndarray, c0: np.ndarray, gain: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``a·Δτ + s ≤ b`` of the slack constraints, as ``(a | 1, b)``: shapes (r, n_e + 1), (r,)."""
    layout = analyzer.layout
    angles = 2.0 * math.pi * np.arange(POLYGON_SIDES) / POLYGON_SIDES
    shrink = math.cos(math.pi / POLYGON_SIDES)
    m = len(c0)
    combos: list[np.ndarray] = []  # weights w over the reported intensities: w·c ≥ s

    def add(rows: slice | list[int], weights: np.ndarray) -> None:
        row = np.zeros(m)
        row[rows] = weights
        combos.append(row)

    for k in layout.single:
        add([layout.normal_row[k]], np.array([1.0]))
    for i, k in enumerate(layout.rolling):
        normal, tangents, mu = layout.normal_row[k], list(layout.tangent_rows[i]), float(layout.mu[k])
        directions = [np.array([1.0]), np.array([-1.0])] if layout.planar else [
            np.array([math.cos(a), math.sin(a)]) for a in angles
        ]
        ratio = mu if layout.planar else mu * shrink
        for u in directions:  # μ' c_n − u·c_t ≥ s
            add([normal, *tangents], np.concatenate([[ratio], -u]))
    if layout.patches:
        view = configuration_view(analyzer.setup, q)
        states = all_face_states(layout, view.points, view.normals, view.directions)
        for (first, row, patch), state in zip(layout.patches, states):
            part, mu = slice(row, row + patch.rows), float(layout.mu[first])
            if patch.mode is Mode.SLIDING:  # N ≥ s; N·h_e(CoP)/w_e = edges @ R⁻¹ reported ≥ s
                add(part, np.eye(patch.rows)[0])
                for edge in state.edges[0] @ np.linalg.inv(state.report[0]):
                    add(part, edge)
                continue
            a0, a1 = state.coordinates[0, list(patch.basis), 0]  # a planar rolling edge: (N, F_t, M)
            far = np.array([-a0, 0.0, 1.0]) / (a1 - a0)  # f₁ = (M − a₀N)/(a₁ − a₀)
            for weights in (far, np.array([1.0, 0.0, 0.0]) - far, np.array([mu, -1.0, 0.0]), np.array([mu, 1.0, 0.0])):
                add(part, weights)
    a = np.array([-(gain @ w) for w in combos])  # −w·(c0 + gainᵀΔτ) + s ≤ 0
    b = np.array([float(w @ c0) for w in combos])
    return np.hstack([a, np.ones((len(combos), 1))]), b


def rolling_polygons(analyzer: JamAnalyzer) -> list[str]:
    """The rolling faces with three or more basis vertices (not in the effort LP)."""
    return [patch.name for _, _, patch in analyzer.layout.patches if patch.mode is Mode.ROLLING and patch.rows == 6]


def _solve(p_size: int, cost: np.ndarray, g: np.ndarray, h: np.ndarray):
    """``argmin costᵀx`` s.t. ``g x ≤ h`` (:mod:`jampin.solvers`), or None unless solved."""
    solution = solvers.solve(LinearProgram.build(cost, g, h))
    if solution.status is not Status.SOLVED or solution.x.shape != (p_size,):
        return None
    return solution.x


def _max_slack(g: np.ndarray, h: np.ndarray, start: np.ndarray, bounds: np.ndarray):
    """``max s`` over ``τ = start + Δτ`` with ``|τ| ≤ bounds``; returns (s, τ) or None."""
    n = len(start)
    box = np.vstack([np.hstack([np.eye(n), np.zeros((n, 1))]), np.hstack([-np.eye(n), np.zeros((n, 1))])])
    box_h = np.concatenate([bounds - start, bounds + start])
    cost = np.zeros(n + 1)
    cost[n] = -1.0
    x = _solve(n + 1, cost, np.vstack([g, box]), np.concatenate([h, box_h]))
    if x is None:
        return None
    step = x[:n]
    slack = float(np.min(h - g[:, :n] @ step))  # the slack the efforts actually achieve
    return slack, start + step


def _smallest(g: np.ndarray, h: np.ndarray, start: np.ndarray, bounds: np.ndarray, slack: float):
    """``min Σ|τ_j|`` keeping every slack row at least ``slack``; variables [Δτ, u]."""
    n = len(start)
    eye, zero = np.eye(n), np.zeros((n, n))
    rows = [
        np.hstack([g[:, :n], np.zeros((len(h), n))]),  # a·Δτ ≤ b − slack
        np.hstack([eye, -eye]), np.hstack([-eye, -eye]),  # ±(start + Δτ) ≤ u
        np.hstack([eye, zero]), np.hstack([-eye, zero]),  # |start + Δτ| ≤ bounds
    ]
    rhs = [h - slack, -start, start, bounds - start, bounds + start]
    cost = np.concatenate([np.zeros(n), np.ones(n)])
    x = _solve(2 * n, cost, np.vstack(rows), np.concatenate(rhs))
    if x is None:
        return None
    chosen = start + x[:n]
    if np.min(h - g[:, :n] @ x[:n]) < 0.5 * slack:  # the solution must keep (most of) the slack asked for
        return None
    return chosen
