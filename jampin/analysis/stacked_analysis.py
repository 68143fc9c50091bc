"""The analysis of Theorem 1 on a stack of configurations: conditions 1–3, then the decision.

:meth:`jampin.JamAnalyzer.analyze`, ``analyze_batch`` and ``analyze_points`` validate
their inputs and call :func:`analyze_stack`; every stage works on stacks of B
configurations (docs/theory.md §3–5), carried by one
:class:`jampin.analysis.stack.ConfigurationStack`: a stage reads the arrays it needs,
adds those it computes, and drops the configurations that fail it with one
``keep(mask)``.
"""

from __future__ import annotations

import math

import numpy as np

from jampin.analysis.analysis_setup import AnalysisSetup, StackInput
from jampin.analysis.batch import BatchResult
from jampin.analysis.constraints import (
    planar_error,
    refuse_planar_system,
    row_vectors,
    stacked_constraints,
    stacked_planar_violations,
    stacked_slip,
)
from jampin.analysis.equilibration import equilibrated_solve, equilibration
from jampin.analysis.failures import nonfinite_failure, weakest_entries
from jampin.analysis.jammed import STILL, decide_jam, initial_reasons, still_joints
from jampin.analysis.jamming_matrix import rounding_rows, row_norms, stacked_jamming
from jampin.analysis.stability import StabilityFailure, stacked_cones
from jampin.analysis.stack import ConfigurationStack
from jampin.analysis.statics import stacked_wrenches
from jampin.contacts.kinematics import ContactKinematics
from jampin.contacts.patch import all_face_states, centres_of_pressure, face_of, spinning_faces
from jampin.exceptions import InputError, NoSlipError, PlanarSystemError, note_configuration

Errors = dict[int, tuple[int, Exception]]  # configuration -> (contact, input error), raised in order


@np.errstate(divide="ignore", invalid="ignore", over="ignore")  # non-finite data is refused, not warned about
def analyze_stack(setup: AnalysisSetup, inputs: StackInput) -> BatchResult:
    """The analysis of Theorem 1 on a stack of B configurations (docs/theory.md §3–5).

    The stages in order: placement (kinematics), ``moving_stage`` (still joints out of
    E_J), condition 1, the slip stage, condition 2 (statics, jamming matrix), condition 3
    and the decision. :mod:`jampin.analysis.pipeline_kernel` has the same stages, compiled.
    """
    candidates, policy = inputs.candidates, inputs.policy
    out = BatchResult(setup.context, len(inputs), candidates, initial_reasons(candidates, policy))
    stack, errors = placed_stack(setup, inputs.qs, inputs.check_q, out)
    stack.add(v_two=inputs.v_two, tau_one=inputs.tau_one, jammed=candidates, policy=policy)
    if errors:
        stack.drop(errors)  # nothing dropped before: positions are configurations
    moving_stage(setup, stack, out, errors)
    condition_one(setup, stack, out, errors)
    slip_stage(setup, stack, out, errors)
    faces = condition_two(setup, stack, out)
    condition_three(setup, stack, out, faces)
    if errors:
        first = min(errors)
        raise note_configuration(errors[first][1], first if inputs.note else None)
    return out


def placed_stack(
    setup: AnalysisSetup, qs: np.ndarray, check_q: bool = False, out: BatchResult | None = None
) -> tuple[ConfigurationStack, Errors]:
    """Kinematics at every row of ``qs``: a stack with points, normals, jacobians and gravity.

    Returns the stack (no configuration dropped yet) and the configurations whose
    contacts could not be placed (or, in a planar analysis, leave the plane).
    """
    kinematics = setup.kinematics_plan.evaluate(setup.model, setup.data, qs, check_q)
    errors = dict(kinematics.errors)
    if out is not None:
        out.touching = kinematics.touching
    stack = ConfigurationStack(
        len(qs), points=kinematics.points, normals=kinematics.normals,
        jacobians=kinematics.jacobians, gravity=kinematics.gravity,
    )
    if setup.planar:
        bad = stacked_planar_violations(stack.normals, stack.jacobians, setup.plane)
        if bad.any():
            for i in np.flatnonzero(bad.any(axis=1)):
                if int(i) not in errors:
                    name = setup.contact_names[int(np.argmax(bad[i]))]
                    errors[int(i)] = (0, planar_error(name, setup.plane))
    return stack, errors


def constraint_stage(setup: AnalysisSetup, stack: ConfigurationStack) -> np.ndarray:
    """Adds the row directions of A to ``stack`` and returns A (eq. 1), (B', m, nv)."""
    layout = setup.layout
    directions = row_vectors(stack.normals, layout, setup.plane, stack.points if layout.transverse else None)
    stack.directions = directions
    return stacked_constraints(stack.jacobians, directions, layout)


def coordinate_sizes(jacobians: np.ndarray, one: slice | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``‖D_k[:, j]‖`` (B, k, nv) and each group-I coordinate's natural size, its largest
    effect at a contact ``max_k ‖D_k[:, j]‖`` (B, n_I)."""
    column_norms = np.sqrt((jacobians * jacobians).sum(axis=-2))
    return column_norms, column_norms.max(axis=1)[:, one]


def moving_stage(setup: AnalysisSetup, stack: ConfigurationStack, out: BatchResult, errors: Errors) -> None:
    """Leaves out of E_J the candidates that stand still up to noise (:func:`jampin.analysis.jammed.still_joints`).

    Adds ``column_norms`` and ``reach``. A list of jammed joints none of which
    moves is an input error of that configuration.
    """
    column_norms, reach = coordinate_sizes(stack.jacobians, setup.one)
    stack.column_norms, stack.reach = column_norms, reach
    lever = column_norms[:, :, setup.two].max(axis=1, initial=0.0)
    still = stack.jammed & still_joints(stack.v_two, lever, setup.tolerances.moving)
    if not still.any():
        return
    stack.jammed = stack.jammed & ~still
    out.jammed[stack.rows] = stack.jammed
    out.left_out[stack.rows] = np.where(still, STILL, out.left_out[stack.rows])
    idle = ~stack.jammed.any(axis=1)
    if idle.any():  # only a list of names can leave nothing (the fastest moving joint is never still)
        for j in np.flatnonzero(idle):
            named = [setup.position_labels[c] for c in np.flatnonzero(still[j])]
            errors[int(stack.index[j])] = (0, InputError(
                "jammed", f"the jammed joints {named} stand still: each moves the contacts at most "
                f"Tolerances.moving = {setup.tolerances.moving:g} of the fastest joint's speed, so "
                "their errors have no trustworthy sign; name moving joints or use jammed='moving'",
            ))
        stack.keep(~idle)


def condition_one(setup: AnalysisSetup, stack: ConfigurationStack, out: BatchResult, errors: Errors) -> None:
    """Condition 1: A_I square and invertible; v_I = −A_I⁻¹ A_II v_II (adds ``velocity``)."""
    one, two = setup.one, setup.two  # slices where the groups are contiguous (views, no copies)
    constraints = constraint_stage(setup, stack)
    a_one = constraints[:, :, one]
    rhs = constraints[:, :, two] @ stack.v_two[:, :, None]
    jac = stack.jacobians
    reach = stack.reach
    threshold = setup.tolerances.singular_condition
    solved, kinematic_condition, singular = equilibrated_solve(a_one, rhs, threshold, reach, "columns")
    out.conditioning[stack.rows, 0] = kinematic_condition
    velocity = np.empty((len(stack.index), setup.model.nv))
    velocity[:, two] = stack.v_two
    velocity[:, one] = -solved[..., 0]
    stack.velocity = velocity
    ill = singular.copy()  # the derived v_I is named only where A_I is regular
    if not math.isfinite(solved.sum()):  # a finite sum has finite terms: the usual case, one call
        singular |= ~np.isfinite(solved).all(axis=(1, 2))  # also non-finite A, D or v_I: never decided
    if not singular.any():
        return
    labels = [setup.partition.coordinate_labels[c] for c in setup.partition.group_one]
    for j in np.flatnonzero(singular):
        i = int(stack.index[j])
        failure = nonfinite_failure(1, [
            ("contact kinematics (D, n)", np.concatenate([jac[j], stack.normals[j][..., None]], axis=2),
             setup.contact_names),
        ] + ([] if ill[j] else [("velocity v_I", solved[j], labels)]))
        if failure is not None:
            out.fail(i, failure)
            continue
        try:
            refuse_planar_system(ContactKinematics(stack.points[j], stack.normals[j], jac[j]), setup.planar)
        except PlanarSystemError as error:
            errors[i] = (0, error)
            continue
        where = weakest_entries(a_one[j], labels, "right")
        detail = (
            f"A_I is singular (condition {kinematic_condition[j]:.3g}): the planned "
            f"velocities do not determine {', '.join(where)}"
        )
        out.fail(i, StabilityFailure(1, where, detail))
    stack.keep(~singular)


def slip_stage(setup: AnalysisSetup, stack: ConfigurationStack, out: BatchResult, errors: Errors) -> None:
    """The sliding directions s (adds ``slip``); a sliding contact or face that does not slip is an input error."""
    layout, tolerance = setup.layout, setup.tolerances.slip
    slip, stuck, speed, scale = stacked_slip(
        stack.jacobians, stack.normals, stack.velocity, layout, tolerance, stack.column_norms
    )
    if not math.isfinite(speed.sum() + scale.sum()):
        stuck |= ~(np.isfinite(speed) & np.isfinite(scale))  # an overflowing slip is never decided
    stack.slip, stack.speed, stack.scale = slip, speed, scale
    if stuck.any():
        for j in np.flatnonzero(stuck.any(axis=1)):
            speeds = np.stack([speed[j], scale[j]], axis=1)
            failure = nonfinite_failure(1, [("slip speed and speed scale", speeds, setup.sliding_names)])
            if failure is not None:
                out.fail(int(stack.index[j]), failure)
                continue
            first = int(np.argmax(stuck[j]))
            name = face_of(layout, int(layout.sliding[first])) or setup.contact_names[layout.sliding[first]]
            errors[int(stack.index[j])] = (0, NoSlipError(name, float(speed[j, first]), float(scale[j, first])))
        stack.keep(~stuck.any(axis=1))
    if layout.patches:
        spinning = spinning_faces(layout, stack.slip, stack.speed, stack.scale, tolerance)
        if spinning:
            for j, error in spinning.items():
                errors[int(stack.index[j])] = (0, error)
            stack.drop(spinning)
    out.velocity[stack.rows] = stack.velocity
    out.slip[stack.rows] = stack.slip


def wrench_stage(setup: AnalysisSetup, stack: ConfigurationStack) -> None:
    """Adds ``wrenches``: ``[Φ | Φʸᶻ]`` (eqs. 2 and 9), z columns in difference form ``Dᵀ(2μ s)``."""
    stack.wrenches = stacked_wrenches(
        stack.jacobians, stack.directions, stack.normals, stack.slip, setup.layout, difference=True
    )


def solve_statics(
    wrenches: np.ndarray,
    applied: np.ndarray,
    reach: np.ndarray,
    one: slice | np.ndarray,
    rows: slice | np.ndarray,
    signs: np.ndarray,
    m: int,
    threshold: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Condition 2 and eq. 9 on a stack: ``c = Φ_I⁻¹ (g_I − τ_I)`` and the rows ``rows`` of ``X E_J M``.

    Args:
        wrenches: ``[Φ | Φʸᶻ]``, (B, nv, m + n_c). applied: ``g_I − τ_I`` [N or N·m], (B, n_I).
        reach: group-I coordinate sizes (:func:`coordinate_sizes`), (B, n_I).
        one, rows: velocity indices of group I and of the rows of M wanted.
        signs: X for those rows (0 masks a row), (B, n_rows). m: number of intensities.
        threshold: the singular-condition tolerance of Φ_I.

    Returns:
        ``[c | Φ_I⁻¹ Φʸᶻ_I]`` (B, m, 1 + n_c), Φ_I's equilibrated condition (B,),
        whether it is singular (B,), ``X E_J M`` (B, n_rows, n_c) and its rows'
        cancellation sizes (B, n_rows) (:func:`jampin.analysis.jamming_matrix.stacked_jamming`).
    """
    phi_one = wrenches[:, one, :m]
    rhs = wrenches[:, one, m - 1 :].copy()  # (a view when `one` is a slice)
    rhs[..., 0] = applied
    solved, condition, singular = equilibrated_solve(phi_one, rhs, threshold, reach, "rows")
    _, intensity_scale = equilibration(phi_one, reach, "rows")
    values, size = stacked_jamming(wrenches[:, rows, :m], wrenches[:, rows, m:], solved[..., 1:], signs, intensity_scale)
    return solved, condition, singular, values, size


def condition_two(setup: AnalysisSetup, stack: ConfigurationStack, out: BatchResult) -> tuple:
    """Condition 2: Φ_I invertible; c = Φ_I⁻¹ (g_I − τ_I); then X E_J M (eq. 9) over all group-II rows.

    Adds ``intensities`` and ``values`` (and ``row_scale``, ``noise``) and returns the faces' states.
    """
    one, two = setup.one, setup.two
    layout, tolerances, m = setup.layout, setup.tolerances, setup.layout.rows
    wrench_stage(setup, stack)
    wrenches, gravity, jammed = stack.wrenches, stack.gravity, stack.jammed
    signs = np.sign(stack.v_two) * jammed  # rows outside E_J are masked (zero)
    solved, static_condition, singular, values, size = solve_statics(
        wrenches, gravity[:, one] - stack.tau_one, stack.reach, one, two, signs, m, tolerances.singular_condition
    )
    phi_one = wrenches[:, one, :m]
    intensities = solved[..., 0]
    efforts = gravity[:, two] - (wrenches[:, two, :m] @ intensities[..., None])[..., 0]
    values = np.where(jammed[..., None], values, 0.0)  # 0 · inf would be NaN outside E_J
    data = (gravity, intensities, efforts, values)
    ill = singular.copy()  # the derived c, τ_II and X E_J M are named only where Φ_I is regular
    if not math.isfinite(sum(a.sum() for a in data)):
        singular |= ~np.logical_and.reduce([np.isfinite(a).all(axis=tuple(range(1, a.ndim))) for a in data])
    out.conditioning[stack.rows, 1] = static_condition
    if singular.any():
        coordinates = setup.partition.coordinate_labels
        for j in np.flatnonzero(singular):
            failure = nonfinite_failure(2, [
                ("wrench matrix Phi_I", phi_one[j], [coordinates[c] for c in setup.partition.group_one]),
                ("generalized gravity g(q)", gravity[j], coordinates),
            ] + ([] if ill[j] else [
                ("contact intensities c", intensities[j], setup.intensity_labels),
                ("efforts tau_II", efforts[j], setup.position_labels),
                ("jamming matrix X E_J M", values[j], setup.position_labels),
            ]))
            if failure is None:
                where = weakest_entries(phi_one[j], setup.intensity_labels, "right")
                failure = StabilityFailure(2, where, (
                    f"Phi_I is singular (condition {static_condition[j]:.3g}): the intensities "
                    f"{', '.join(where)} are not determined by the applied efforts"
                ))
            out.fail(int(stack.index[j]), failure)
        stack.intensities, stack.values = intensities, values
        stack.keep(~singular, carry=("points", "normals", "directions", "jammed", "policy", "intensities", "values"))
        efforts, size, static_condition = efforts[~singular], size[~singular], static_condition[~singular]
    else:
        stack.intensities, stack.values = intensities, values
    faces = ()
    if layout.patches:
        faces = all_face_states(layout, stack.points, stack.normals, stack.directions)
    reported = layout.reported(stack.intensities, faces)
    rows = stack.rows
    out.intensities[rows], out.efforts[rows] = reported, efforts
    if layout.patches:
        out.centres[rows] = centres_of_pressure(layout, reported, faces)
    norms = row_norms(stack.values)
    # Rows of unknown sign are left out of the decision (see decide_batch).
    condition = np.maximum(static_condition, out.conditioning[stack.index, 0])
    row_scale = np.where(norms > 0.0, norms, 1.0)
    stack.noise = stack.jammed & rounding_rows(norms, size, condition, tolerances.zero_row)
    stack.row_scale = row_scale
    out.values[rows], out.row_scale[rows] = stack.values, row_scale
    return faces


def condition_three(setup: AnalysisSetup, stack: ConfigurationStack, out: BatchResult, faces: tuple) -> None:
    """Condition 3 (contacts inside their cones), then the decision with proof."""
    pulls, outside = stacked_cones(stack.intensities, setup.layout, setup.tolerances.cone, faces)
    cone_bad = (pulls | outside).any(axis=1)
    out.pulls[stack.rows], out.outside[stack.rows] = pulls, outside
    if cone_bad.any():
        out.failed[stack.index[cone_bad]] = 3
        stack.keep(~cone_bad, carry=("values", "row_scale", "jammed", "policy", "noise"))
    if len(stack.index):
        normalized = stack.values / stack.row_scale[..., None]
        decide_stack(out, stack.rows, normalized, stack.jammed, stack.noise, stack.row_scale, stack.policy,
                     setup)


def decide_stack(
    out: BatchResult, rows: np.ndarray | slice, normalized: np.ndarray, candidates: np.ndarray,
    noise: np.ndarray, row_scale: np.ndarray, policy: np.ndarray, setup: AnalysisSetup,
) -> None:
    """The decision of the configurations ``rows`` of ``out`` (:func:`jampin.analysis.jammed.decide_jam`),
    stored with their E_J and the reasons of the rows it left out; for both pipelines."""
    decision, jammed, reasons = decide_jam(
        normalized, candidates, noise, out.n_y, setup.tolerances, setup.margin_programs, policy,
    )
    if reasons is not None:
        out.jammed[rows] = jammed
        out.left_out[rows] = np.where(reasons != 0, reasons, out.left_out[rows])
    out.decided(rows, decision, row_scale)


def configuration_view(
    setup: AnalysisSetup, q: np.ndarray, slip: np.ndarray | None = None
) -> ConfigurationStack:
    """The pipeline's arrays at one configuration ``q`` (nq,), as a stack of one.

    Carries the kinematics (``points``, ``normals``, ``jacobians``, ``gravity``),
    the row ``directions`` and ``constraints`` A (1, m, nv), ``column_norms`` and
    ``reach``; given the sliding directions ``slip`` (k, 3) (a result's
    ``sliding_directions``) also ``slip`` and ``wrenches`` ``[Φ | Φʸᶻ]`` (z in
    difference form). For analyses built on the analyzer's own physics
    (friction dependence, role ranking). Raises the first contact's placement
    error; ``setup.data`` is left at ``q``.
    """
    stack, errors = placed_stack(setup, np.asarray(q, dtype=float)[None])
    if errors:
        raise errors[min(errors)][1]
    constraints = constraint_stage(setup, stack)
    column_norms, reach = coordinate_sizes(stack.jacobians, setup.one)
    stack.add(constraints=constraints, column_norms=column_norms, reach=reach)
    if slip is not None:
        stack.add(slip=np.asarray(slip, dtype=float)[None])
        wrench_stage(setup, stack)
    return stack
