"""Compiled kernels (numba) of the analysis after Pinocchio, for point contacts, batched.

The compiled twin of :func:`jampin.analysis.stacked_analysis.analyze_stack`, stage by stage
and in its order (docs/theory.md §3–4): each ``@njit`` stage below has the name of the numpy
stage it mirrors and works on one configuration; :func:`analyze_points` runs them over B
configurations, with the stages inlined into it (``inline="always"``: a call per stage and
configuration cost ~10 % of a batch). The rigid contacts' placement is in :mod:`jampin.analysis.rigid_kernel`,
the equilibrated solves of conditions 1 and 2 in :mod:`jampin.analysis.equilibration_kernel`,
the row directions and the planar check in :mod:`jampin.analysis.constraints_kernel`.

==========================  ============================================================
kernel stage                numpy stage (:mod:`jampin.analysis.stacked_analysis`)
==========================  ============================================================
:func:`leaves_plane`        ``placed_stack`` (planar violations; in ``constraints_kernel``)
:func:`constraint_stage`    ``constraint_stage`` and ``coordinate_sizes``
:func:`moving_stage`        ``moving_stage`` (still joints out of E_J)
:func:`condition_one`       ``condition_one`` (``A_I`` regular, the derived ``v_I``)
:func:`slip_stage`          ``slip_stage``
:func:`wrench_stage`        ``wrench_stage`` (``[Φ | Φʸᶻ]``, z in difference form)
:func:`condition_two`       ``condition_two`` (``Φ_I`` regular, c, τ_II, ``X E_J M``)
:func:`condition_three`     ``condition_three`` (the cones)
==========================  ============================================================

The numpy pipeline is the reference; the tests hold the two equal to 1e-12, stage by stage
and as a whole. A kernel only computes where everything is regular: each configuration gets
a status, and every configuration whose status is :data:`REFER` (a failure of condition 1
or 2, a near-singular matrix, non-finite data, a sliding contact that does not slip, a vertex
off its face, a planar violation) is analysed again by the numpy reference, which names the
failure.
"""

from __future__ import annotations

import numpy as np

from jampin.analysis.constraints_kernel import leaves_plane, row_directions
from jampin.analysis.equilibration_kernel import cross, equilibrated_solve, norm, regular_norm
from jampin.compiled import kernel

CLEAR = 0  # conditions 1–3 hold: the decision comes next
CONE = 3  # conditions 1 and 2 hold, condition 3 fails (a cone test)
REFER = 1  # anything else: the numpy reference analyses this configuration

# Integer constants of a layout (``sizes``): n_I, n_II, m, k, nv, n_y, n_c, planar.
N_ONE, N_TWO, M, K, NV, N_Y, N_C, PLANAR = range(8)
# Float constants (``limits``): singular condition, slip, zero row, cone tolerances, plane normal
# (3 entries), moving tolerance.
SINGULAR, SLIP, ZERO_ROW, CONE_TOLERANCE, PLANE, MOVING = 0, 1, 2, 3, 4, 7


@kernel(error_model="numpy", inline="always")  # inlined into analyze_points
def constraint_stage(jac: np.ndarray, normal: np.ndarray, row_contact: np.ndarray, row_kind: np.ndarray,
                     planar: bool, plane: np.ndarray, directions: np.ndarray, constraints: np.ndarray,
                     column_norms: np.ndarray) -> None:
    """The row directions (m, 3), the constraint matrix ``A`` (m, nv) and the column sizes
    ``‖D_k[:, j]‖`` (k, nv) of one configuration, into the given arrays."""
    row_directions(normal, row_contact, row_kind, planar, plane, directions)
    m, nv = constraints.shape
    for r in range(m):
        c = row_contact[r]
        for j in range(nv):
            constraints[r, j] = (directions[r, 0] * jac[c, 0, j] + directions[r, 1] * jac[c, 1, j]
                                 + directions[r, 2] * jac[c, 2, j])
    for c in range(jac.shape[0]):
        for j in range(nv):
            column_norms[c, j] = np.sqrt(jac[c, 0, j] ** 2 + jac[c, 1, j] ** 2 + jac[c, 2, j] ** 2)


@kernel(error_model="numpy", inline="always")  # inlined into analyze_points
def moving_stage(column_norms: np.ndarray, v_two: np.ndarray, keep: np.ndarray, two: np.ndarray,
                 moving: float, lever: np.ndarray) -> bool:
    """Clear from ``keep`` (n_II,) the candidates that stand still up to noise
    (:func:`jampin.analysis.jammed.still_joints`); False when none is left."""
    k = column_norms.shape[0]
    top = 0.0
    for i in range(len(two)):
        largest = 0.0
        for c in range(k):
            largest = max(largest, column_norms[c, two[i]])
        lever[i] = largest
        speed = abs(v_two[i]) * largest
        if speed > top:
            top = speed
    remaining = False
    for i in range(len(two)):
        if keep[i] and lever[i] > 0.0 and abs(v_two[i]) * lever[i] <= moving * top:
            keep[i] = False
        remaining |= keep[i]
    return remaining


@kernel(error_model="numpy", inline="always")  # inlined into analyze_points
def condition_one(constraints: np.ndarray, column_norms: np.ndarray, v_two: np.ndarray, one: np.ndarray,
                  two: np.ndarray, threshold: float, reach: np.ndarray, a_one: np.ndarray, rhs: np.ndarray,
                  solved: np.ndarray, other: np.ndarray, lu: np.ndarray, work: np.ndarray,
                  velocity: np.ndarray) -> float:
    """``A_I v_I = −A_II v_II``, equilibrated by each coordinate's reach: the velocity (nv,)
    into ``velocity``; κ₁ of ``A_I``, or −1 where the reference decides."""
    k, m = column_norms.shape[0], constraints.shape[0]
    for i in range(len(one)):
        largest = column_norms[0, one[i]]
        for c in range(1, k):
            largest = max(largest, column_norms[c, one[i]])
        reach[i] = largest
        for r in range(m):
            a_one[r, i] = constraints[r, one[i]]
    for r in range(m):
        total = 0.0
        for i in range(len(two)):
            total += constraints[r, two[i]] * v_two[i]
        rhs[r, 0] = total
    kinematic = equilibrated_solve(a_one, rhs, reach, True, threshold, solved, other, lu, work)
    if kinematic < 0.0:
        return kinematic
    for i in range(len(two)):
        velocity[two[i]] = v_two[i]
    for i in range(len(one)):
        velocity[one[i]] = -solved[i, 0]
    return kinematic


@kernel(error_model="numpy", inline="always")  # inlined into analyze_points
def slip_stage(jac: np.ndarray, normal: np.ndarray, velocity: np.ndarray, column_norms: np.ndarray,
               sliding: np.ndarray, slip_tolerance: float, slip: np.ndarray, vector: np.ndarray) -> bool:
    """The unit slip directions of the sliding contacts into ``slip`` (k, 3), one speed scale for
    the whole plan; True when a sliding contact does not slip (the reference names it)."""
    scale = 0.0
    for c in range(jac.shape[0]):
        total = 0.0
        for j in range(len(velocity)):
            total += column_norms[c, j] * abs(velocity[j])
        scale = max(scale, total)
    stuck = not np.isfinite(scale)
    for i in range(len(sliding)):
        c = sliding[i]
        for a in range(3):
            total = 0.0
            for j in range(len(velocity)):
                total += jac[c, a, j] * velocity[j]
            vector[a] = total
        along = normal[c, 0] * vector[0] + normal[c, 1] * vector[1] + normal[c, 2] * vector[2]
        for a in range(3):
            vector[a] -= normal[c, a] * along
        speed = norm(vector)
        if not (speed > slip_tolerance * scale) or speed == 0.0 or not np.isfinite(speed):
            stuck = True
        for a in range(3):
            slip[c, a] = vector[a] / speed
    return stuck


@kernel(error_model="numpy", inline="always")  # inlined into analyze_points
def wrench_stage(jac: np.ndarray, normal: np.ndarray, directions: np.ndarray, row_contact: np.ndarray,
                 sliding: np.ndarray, normal_row: np.ndarray, mu: np.ndarray, slip: np.ndarray, n_y: int,
                 planar: bool, wrenches: np.ndarray, vector: np.ndarray) -> None:
    """``[Φ | Φʸᶻ]`` (nv, m + n_c) into ``wrenches``: the normal rows ``Dᵀ(n − μ s)`` of the
    sliding contacts, their y columns (zero for a frictionless contact, which cannot stick)
    and their z columns in the difference form ``Dᵀ(2 μ s)``."""
    nv, m = jac.shape[2], directions.shape[0]
    for r in range(m):
        for j in range(nv):
            c = row_contact[r]
            wrenches[j, r] = (directions[r, 0] * jac[c, 0, j] + directions[r, 1] * jac[c, 1, j]
                              + directions[r, 2] * jac[c, 2, j])
    for i in range(len(sliding)):
        c = sliding[i]
        for j in range(nv):
            edge, inward = 0.0, 0.0  # Dᵀ(n − μ s) and Dᵀ(2 μ s)
            for a in range(3):
                friction = mu[c] * slip[c, a]
                edge += (normal[c, a] - friction) * jac[c, a, j]
                inward += (2.0 * friction) * jac[c, a, j]
            wrenches[j, normal_row[c]] = edge
            wrenches[j, m + n_y + i] = inward
        if not planar:  # a frictionless contact cannot stick: its y column is zero, as its z column
            cross(normal[c], slip[c], vector)
            sticks = 1.0 if mu[c] > 0.0 else 0.0
            for j in range(nv):
                wrenches[j, m + i] = sticks * (vector[0] * jac[c, 0, j] + vector[1] * jac[c, 1, j]
                                               + vector[2] * jac[c, 2, j])


@kernel(error_model="numpy", inline="always")  # inlined into analyze_points
def condition_two(wrenches: np.ndarray, gravity: np.ndarray, tau_one: np.ndarray, v_two: np.ndarray,
                  keep: np.ndarray, one: np.ndarray, two: np.ndarray, reach: np.ndarray, threshold: float,
                  kinematic: float, zero_row: float, phi_one: np.ndarray, statics: np.ndarray,
                  solution: np.ndarray, other: np.ndarray, lu: np.ndarray, work: np.ndarray,
                  right: np.ndarray, row: np.ndarray, offsets: np.ndarray, noise: np.ndarray,
                  normalized: np.ndarray) -> tuple[float, bool]:
    """``Φ_I [c | C] = [g_I − τ_I | Φʸᶻ_I]``, then the efforts τ_II and ``X E_J M`` with its row
    scales, rounding rows (``noise``) and normalized rows, into the result ``row`` at
    ``offsets``. Returns κ₁ of ``Φ_I`` (−1: the reference decides) and whether everything
    written is finite and regular."""
    m, n_c = phi_one.shape[1], right.shape[0]
    for i in range(len(one)):
        for r in range(m):
            phi_one[i, r] = wrenches[one[i], r]
        statics[i, 0] = gravity[one[i]] - tau_one[i]
        for c in range(n_c):
            statics[i, 1 + c] = wrenches[one[i], m + c]
    static = equilibrated_solve(phi_one, statics, reach, False, threshold, solution, other, lu, work)
    if static < 0.0:
        return static, False
    at_efforts, at_values, at_scale = offsets[3], offsets[4], offsets[5]
    finite = True
    for c in range(n_c):  # ‖(C Φ_I⁻¹ Φʸᶻ_I)_c‖, the through-term's right factor
        total = 0.0
        for i in range(m):
            term = solution[i, 1 + c] * other[i]
            total += term * term
        right[c] = np.sqrt(total)
        finite &= regular_norm(right[c])
    for j in range(len(two)):
        coordinate = two[j]
        supplied = 0.0  # (Φ_II c)_j
        left = 0.0
        for i in range(m):
            supplied += wrenches[coordinate, i] * solution[i, 0]
            term = wrenches[coordinate, i] / other[i]
            left += term * term
        left = np.sqrt(left)
        effort = gravity[coordinate] - supplied
        row[at_efforts + j] = effort
        finite &= np.isfinite(effort) and regular_norm(left)
        sign = (1.0 if v_two[j] > 0.0 else -1.0 if v_two[j] < 0.0 else 0.0) if keep[j] else 0.0
        size_sq, norm_sq = 0.0, 0.0
        for c in range(n_c):
            through = 0.0
            for i in range(m):
                through += wrenches[coordinate, i] * solution[i, 1 + c]
            value = -sign * (wrenches[coordinate, m + c] - through) if keep[j] else 0.0
            magnitude = abs(wrenches[coordinate, m + c]) + left * right[c]
            row[at_values + j * n_c + c] = value
            norm_sq += value * value
            size_sq += magnitude * magnitude
        row_norm, size = np.sqrt(norm_sq), np.sqrt(size_sq)
        finite &= np.isfinite(row_norm) and regular_norm(row_norm) and regular_norm(size)
        condition = max(max(static, kinematic), 1.0)
        noise[j] = keep[j] and not (row_norm > zero_row * size * condition) and size != 0.0
        scale = row_norm if row_norm > 0.0 else 1.0
        row[at_scale + j] = scale
        for c in range(n_c):
            normalized[j, c] = row[at_values + j * n_c + c] / scale
    return static, finite


@kernel(error_model="numpy", inline="always")  # inlined into analyze_points
def condition_three(intensities: np.ndarray, normal_row: np.ndarray, rolling: np.ndarray,
                    tangent_rows: np.ndarray, mu: np.ndarray, margin: float, pulls: np.ndarray,
                    outside: np.ndarray) -> bool:
    """Normal intensities compressive (above ``margin``), rolling contacts strictly inside their
    cones; True when a contact fails (``pulls``, ``outside``: (k,) bool)."""
    failed = False
    for c in range(len(pulls)):
        pulls[c] = not (intensities[normal_row[c]] > margin)
        outside[c] = False
        failed |= pulls[c]
    for i in range(len(rolling)):
        c = rolling[i]
        total = 0.0
        for t in range(tangent_rows.shape[1]):
            total += intensities[tangent_rows[i, t]] ** 2
        bound = mu[c] * intensities[normal_row[c]] - margin
        outside[c] = not pulls[c] and not (np.sqrt(total) < bound)
        failed |= outside[c]
    return failed


@kernel(error_model="numpy")  # x / 0 is inf or NaN, as in numpy
def analyze_points(
    jacobians: np.ndarray, normals: np.ndarray, gravity: np.ndarray,
    v_two: np.ndarray, tau_one: np.ndarray, keep: np.ndarray,
    one: np.ndarray, two: np.ndarray, row_contact: np.ndarray, row_kind: np.ndarray,
    sliding: np.ndarray, normal_row: np.ndarray, rolling: np.ndarray, tangent_rows: np.ndarray,
    mu: np.ndarray, sizes: np.ndarray, limits: np.ndarray, offsets: np.ndarray,
    status: np.ndarray, buffer: np.ndarray, conditioning: np.ndarray,
    pulls: np.ndarray, outside: np.ndarray, noise: np.ndarray, normalized: np.ndarray,
) -> None:
    """Conditions 1–3 and the jamming matrix of B configurations with point contacts: the
    stages above, in order, per configuration.

    Inputs as :func:`jampin.analysis.stacked_analysis.analyze_stack` has them after the
    kinematics: ``jacobians`` (B, k, 3, nv), ``normals`` (B, k, 3), ``gravity``
    (B, nv), ``v_two`` (B, n_II), ``tau_one`` (B, n_I), ``keep`` (B, n_II) bool (the
    candidate E_J; those that stand still are cleared in place, as the reference's
    ``moving_stage``); the layout's index arrays (:class:`jampin.contacts.layout.ContactLayout`,
    the group-I and group-II coordinates ``one``, ``two``); ``sizes`` and ``limits`` (see
    :data:`N_ONE` …, :data:`SINGULAR` …). Outputs, written per configuration whose
    ``status`` is not already :data:`REFER`: ``buffer`` (B, width) holds the
    result fields at ``offsets`` (velocity, slip, intensities, efforts, values,
    row scale: :mod:`jampin.analysis.batch`), ``conditioning`` (B, 2), ``pulls`` and
    ``outside`` (B, k), ``noise`` (B, n_II) and the normalized rows (B, n_II, n_c);
    ``status`` becomes :data:`CLEAR`, :data:`CONE` or :data:`REFER`.
    """
    count = jacobians.shape[0]
    n_one, n_two, m, k, nv = sizes[N_ONE], sizes[N_TWO], sizes[M], sizes[K], sizes[NV]
    n_y, n_c, planar = sizes[N_Y], sizes[N_C], sizes[PLANAR] == 1
    threshold = limits[SINGULAR]
    plane = limits[PLANE : PLANE + 3]
    directions = np.empty((m, 3))
    constraints = np.empty((m, nv))
    column_norms = np.empty((k, nv))
    reach = np.empty(n_one)
    lever = np.empty(n_two)
    other = np.empty(n_one)
    a_one = np.empty((n_one, n_one))
    rhs = np.empty((n_one, 1))
    solved = np.empty((n_one, 1))
    velocity = np.empty(nv)
    slip = np.zeros((k, 3))
    vector = np.empty(3)
    wrenches = np.empty((nv, m + n_c))
    phi_one = np.empty((n_one, m))
    statics = np.empty((n_one, 1 + n_c))
    solution = np.empty((n_one, 1 + n_c))
    right = np.empty(n_c)
    lu = np.empty((n_one, n_one))
    work_one = np.empty((n_one, 1 + n_one))
    work_two = np.empty((n_one, 1 + n_c + n_one))
    for b in range(count):
        if status[b] == REFER:
            continue
        status[b] = REFER  # until every stage has passed
        jac, normal = jacobians[b], normals[b]
        if planar and leaves_plane(jac, normal, plane):  # the reference refuses contacts that leave the plane
            continue
        constraint_stage(jac, normal, row_contact, row_kind, planar, plane, directions, constraints,
                         column_norms)
        if not moving_stage(column_norms, v_two[b], keep[b], two, limits[MOVING], lever):
            continue  # a named E_J that stands still: the reference names the error
        kinematic = condition_one(constraints, column_norms, v_two[b], one, two, threshold, reach, a_one,
                                  rhs, solved, other, lu, work_one, velocity)
        if kinematic < 0.0:
            continue
        if slip_stage(jac, normal, velocity, column_norms, sliding, limits[SLIP], slip, vector):
            continue
        wrench_stage(jac, normal, directions, row_contact, sliding, normal_row, mu, slip, n_y, planar,
                     wrenches, vector)
        row = buffer[b]
        static, finite = condition_two(
            wrenches, gravity[b], tau_one[b], v_two[b], keep[b], one, two, reach, threshold, kinematic,
            limits[ZERO_ROW], phi_one, statics, solution, other, lu, work_two, right, row, offsets,
            noise[b], normalized[b],
        )
        if static < 0.0:
            continue
        at_velocity, at_slip, at_intensities = offsets[0], offsets[1], offsets[2]
        largest = 0.0
        for i in range(m):
            finite &= np.isfinite(solution[i, 0])
            row[at_intensities + i] = solution[i, 0]
            largest = max(largest, abs(solution[i, 0]))
        for j in range(nv):
            finite &= np.isfinite(gravity[b, j])
        if not finite:
            continue
        for j in range(nv):
            row[at_velocity + j] = velocity[j]
        for c in range(k):
            for a in range(3):
                row[at_slip + 3 * c + a] = slip[c, a]
        conditioning[b, 0], conditioning[b, 1] = kinematic, static
        failed = condition_three(solution[:, 0], normal_row, rolling, tangent_rows, mu,
                                 limits[CONE_TOLERANCE] * largest, pulls[b], outside[b])
        status[b] = CONE if failed else CLEAR
