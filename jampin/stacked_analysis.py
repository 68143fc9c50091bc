"""The analysis of Theorem 1 on a stack of configurations: conditions 1–3, then the decision.

:meth:`jampin.JamAnalyzer.analyze`, ``analyze_batch`` and ``analyze_points`` validate
their inputs and call :func:`analyze_stack`; every stage works on stacks of B
configurations (docs/theory.md §3–5).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .batch import BatchResult
from .certificate import decide_batch
from .constraints import (
    planar_error,
    refuse_planar_system,
    row_vectors,
    stacked_constraints,
    stacked_planar_violations,
    stacked_slip,
)
from .equilibration import equilibrated_solve, equilibration
from .exceptions import NoSlipError, PlanarSystemError, note_configuration
from .failures import nonfinite_failure, weakest_entries
from .jamming_matrix import rounding_rows, row_norms, stacked_jamming
from .kinematics import ContactKinematics
from .patch import all_face_states, centres_of_pressure, face_of, spinning_faces
from .stability import StabilityFailure, stacked_cones
from .statics import stacked_wrenches

if TYPE_CHECKING:
    from .analyzer import JamAnalyzer


@np.errstate(divide="ignore", invalid="ignore", over="ignore")  # non-finite data is refused, not warned about
def analyze_stack(
    analyzer: JamAnalyzer,
    qs: np.ndarray,
    v_two: np.ndarray,
    tau_one: np.ndarray,
    keep: np.ndarray,
    check_q: bool,
    noted: bool | None = None,
) -> BatchResult:
    """The analysis of Theorem 1 on a stack of B configurations (docs/theory.md §3–5).

    Args:
        qs: configurations, (B, nq). v_two: planned group-II velocities, (B, n_II).
        tau_one: group-I efforts, (B, n_I). keep: jammed group-II coordinates, (B, n_II).
        check_q: check that each q is normalized (a single analysis did already).
    """
    one, two = analyzer._one, analyzer._two  # slices where the groups are contiguous (views, no copies)
    layout, tolerances, threshold = analyzer.layout, analyzer.tolerances, analyzer.tolerances.singular_condition
    count, m = len(qs), layout.rows
    out = BatchResult(analyzer.context, count, keep)
    kinematics = analyzer.kinematics_plan.evaluate(analyzer.model, analyzer.data, qs, check_q)
    errors = dict(kinematics.errors)
    out.touching = kinematics.touching
    idx = np.arange(count)
    put: slice | np.ndarray = slice(None)  # rows of `out` being computed: all, until some drop out
    jac, normals = kinematics.jacobians, kinematics.normals
    gravity, v_two, tau_one, keep = kinematics.gravity, v_two, tau_one, keep
    if analyzer.planar:
        bad = stacked_planar_violations(normals, jac, analyzer.plane)
        if bad.any():
            for i in np.flatnonzero(bad.any(axis=1)):
                if int(i) not in errors:
                    name = analyzer.contact_names[int(np.argmax(bad[i]))]
                    errors[int(i)] = (0, planar_error(name, analyzer.plane))
    if errors:
        alive = np.ones(count, dtype=bool)
        alive[list(errors)] = False
        idx, jac, normals = idx[alive], jac[alive], normals[alive]
        put = idx
        gravity, v_two, tau_one, keep = gravity[alive], v_two[alive], tau_one[alive], keep[alive]
    # Condition 1: A_I square and invertible; v_I = −A_I⁻¹ A_II v_II.
    directions = row_vectors(normals, layout, analyzer.plane, kinematics.points[idx] if layout.transverse else None)
    constraints = stacked_constraints(jac, directions, layout)
    a_one = constraints[:, :, one]
    rhs = constraints[:, :, two] @ v_two[:, :, None]
    # Each group-I coordinate's natural size: its largest effect at a contact, max_k ‖D_k[:, j]‖.
    column_norms = np.sqrt((jac * jac).sum(axis=-2))  # ‖D_k[:, j]‖, (B, k, nv)
    reach = column_norms.max(axis=1)[:, one]
    solved, kinematic_condition, singular = equilibrated_solve(a_one, rhs, threshold, reach, "columns")
    out.conditioning[put, 0] = kinematic_condition
    ill = singular.copy()  # the derived v_I is named only where A_I is regular
    singular |= ~np.isfinite(solved).all(axis=(1, 2))  # also non-finite A, D or v_I: never decided
    if singular.any():
        labels = [analyzer.partition.coordinate_labels[c] for c in analyzer.partition.group_one]
        for j in np.flatnonzero(singular):
            i = int(idx[j])
            failure = nonfinite_failure(1, [
                ("contact kinematics (D, n)", np.concatenate([jac[j], normals[j][..., None]], axis=2),
                 analyzer.contact_names),
            ] + ([] if ill[j] else [("velocity v_I", solved[j], labels)]))
            if failure is not None:
                out.fail(i, failure)
                continue
            try:
                refuse_planar_system(ContactKinematics(kinematics.points[i], normals[j], jac[j]), analyzer.planar)
            except PlanarSystemError as error:
                errors[i] = (0, error)
                continue
            where = weakest_entries(a_one[j], labels, "right")
            detail = (
                f"A_I is singular (condition {kinematic_condition[j]:.3g}): the planned "
                f"velocities do not determine {', '.join(where)}"
            )
            out.fail(i, StabilityFailure(1, where, detail))
        ok = ~singular
        idx, jac, normals, directions, reach = idx[ok], jac[ok], normals[ok], directions[ok], reach[ok]
        column_norms = column_norms[ok]
        put = idx
        solved = solved[ok]
        gravity, v_two, tau_one, keep = gravity[ok], v_two[ok], tau_one[ok], keep[ok]
    velocity = np.empty((len(idx), analyzer.model.nv))
    velocity[:, two] = v_two
    velocity[:, one] = -solved[..., 0]
    slip, stuck, speed, scale = stacked_slip(jac, normals, velocity, layout, tolerances.slip, column_norms)
    stuck |= ~(np.isfinite(speed) & np.isfinite(scale))  # an overflowing slip is never decided
    if stuck.any():
        for j in np.flatnonzero(stuck.any(axis=1)):
            speeds = np.stack([speed[j], scale[j]], axis=1)
            failure = nonfinite_failure(1, [("slip speed and speed scale", speeds, analyzer.sliding_names)])
            if failure is not None:
                out.fail(int(idx[j]), failure)
                continue
            first = int(np.argmax(stuck[j]))
            name = face_of(layout, int(layout.sliding[first])) or analyzer.contact_names[layout.sliding[first]]
            errors[int(idx[j])] = (0, NoSlipError(name, float(speed[j, first]), float(scale[j, first])))
        ok = ~stuck.any(axis=1)
        idx, jac, normals, directions, reach = idx[ok], jac[ok], normals[ok], directions[ok], reach[ok]
        put = idx
        velocity, slip, speed, scale = velocity[ok], slip[ok], speed[ok], scale[ok]
        gravity, v_two, tau_one, keep = gravity[ok], v_two[ok], tau_one[ok], keep[ok]
    if layout.patches:
        spinning = spinning_faces(layout, slip, speed, scale, tolerances.slip)
        if spinning:
            for j, error in spinning.items():
                errors[int(idx[j])] = (0, error)
            ok = np.ones(len(idx), dtype=bool)
            ok[list(spinning)] = False
            idx, jac, normals, directions, reach = idx[ok], jac[ok], normals[ok], directions[ok], reach[ok]
            put = idx
            velocity, slip = velocity[ok], slip[ok]
            gravity, v_two, tau_one, keep = gravity[ok], v_two[ok], tau_one[ok], keep[ok]
    out.velocity[put] = velocity
    out.slip[put] = slip
    # Condition 2: Φ_I invertible; c = Φ_I⁻¹ (g_I − τ_I); then X E_J M (eq. 9) over all group-II rows.
    wrenches = stacked_wrenches(jac, directions, normals, slip, layout, difference=True)
    phi_one, phi_two = wrenches[:, one, :m], wrenches[:, two, :m]
    rhs = wrenches[:, one, m - 1 :].copy()  # (a view when `one` is a slice)
    rhs[..., 0] = gravity[:, one] - tau_one
    solved, static_condition, singular = equilibrated_solve(phi_one, rhs, threshold, reach, "rows")
    intensities = solved[..., 0]
    efforts = gravity[:, two] - (phi_two @ intensities[..., None])[..., 0]
    _, intensity_scale = equilibration(phi_one, reach, "rows")
    signs = np.sign(v_two) * keep  # rows outside E_J are masked (zero)
    values, size = stacked_jamming(phi_two, wrenches[:, two, m:], solved[..., 1:], signs, intensity_scale)
    values = np.where(keep[..., None], values, 0.0)  # 0 · inf would be NaN outside E_J
    data = (gravity, intensities, efforts, values)
    ill = singular.copy()  # the derived c, τ_II and X E_J M are named only where Φ_I is regular
    singular |= ~np.logical_and.reduce([np.isfinite(a).all(axis=tuple(range(1, a.ndim))) for a in data])
    out.conditioning[put, 1] = static_condition
    if singular.any():
        coordinates = analyzer.partition.coordinate_labels
        for j in np.flatnonzero(singular):
            failure = nonfinite_failure(2, [
                ("wrench matrix Phi_I", phi_one[j], [coordinates[c] for c in analyzer.partition.group_one]),
                ("generalized gravity g(q)", gravity[j], coordinates),
            ] + ([] if ill[j] else [
                ("contact intensities c", intensities[j], analyzer.intensity_labels),
                ("efforts tau_II", efforts[j], analyzer.position_labels),
                ("jamming matrix X E_J M", values[j], analyzer.position_labels),
            ]))
            if failure is None:
                where = weakest_entries(phi_one[j], analyzer.intensity_labels, "right")
                failure = StabilityFailure(2, where, (
                    f"Phi_I is singular (condition {static_condition[j]:.3g}): the intensities "
                    f"{', '.join(where)} are not determined by the applied efforts"
                ))
            out.fail(int(idx[j]), failure)
        ok = ~singular
        idx, static_condition, intensities, efforts = idx[ok], static_condition[ok], intensities[ok], efforts[ok]
        values, size, keep = values[ok], size[ok], keep[ok]
        put = idx
    faces = ()
    if layout.patches:
        points, face_normals = kinematics.points[idx], kinematics.normals[idx]
        faces = all_face_states(layout, points, face_normals, row_vectors(face_normals, layout, analyzer.plane, points))
    reported = layout.reported(intensities, faces)
    out.intensities[put], out.efforts[put] = reported, efforts
    if layout.patches:
        out.centres[put] = centres_of_pressure(layout, reported, faces)
    norms = row_norms(values)
    # Rows of unknown sign are left out of the decision (see decide_batch).
    condition = np.maximum(static_condition, out.conditioning[idx, 0])
    noise = keep & rounding_rows(norms, size, condition, tolerances.zero_row)
    row_scale = np.where(norms > 0.0, norms, 1.0)
    out.values[put], out.row_scale[put] = values, row_scale
    # Condition 3, then the decision with proof.
    pulls, outside = stacked_cones(intensities, layout, tolerances.cone, faces)
    cone_bad = (pulls | outside).any(axis=1)
    out.pulls[put], out.outside[put] = pulls, outside
    if cone_bad.any():
        out.failed[idx[cone_bad]] = 3
        ok = ~cone_bad
        idx, values, row_scale, keep, noise = idx[ok], values[ok], row_scale[ok], keep[ok], noise[ok]
        put = idx
    if len(idx):
        normalized = values / row_scale[..., None]
        decision = decide_batch(normalized, keep, out.n_y, tolerances, analyzer.margin_programs, noise)
        out.decided(put, decision, row_scale)
    if errors:
        first = min(errors)
        note = check_q if noted is None else noted
        raise note_configuration(errors[first][1], first if note else None)
    return out
