"""Compiled kernels (numba) of the analysis after Pinocchio, for point contacts, batched.

The compiled form of :func:`jampin.analysis.stacked_analysis.analyze_stack` from the
contact kinematics to condition 3 (docs/theory.md §3–4; the rigid contacts'
placement is in :mod:`jampin.analysis.rigid_kernel`): condition 1 (``A_I`` by the equilibrated solve of :mod:`jampin.analysis.equilibration`),
the slip, condition 2 (``Φ_I``), ``X E_J M`` with its row sizes, rounding rows and
row normalization (:mod:`jampin.analysis.jamming_matrix`) and the friction cones of
condition 3 (:mod:`jampin.analysis.stability`). The numpy pipeline is the reference; the
tests hold the two equal to 1e-12. A kernel only computes where everything is
regular: each configuration gets a status, and every configuration whose status
is :data:`REFER` (a failure of condition 1 or 2, a near-singular matrix, non-finite
data, a sliding contact that does not slip, a vertex off its face, a planar
violation) is analysed again by the numpy reference, which names the failure.
"""

from __future__ import annotations

import numpy as np
from numba import njit

CLEAR = 0  # conditions 1–3 hold: the decision comes next
CONE = 3  # conditions 1 and 2 hold, condition 3 fails (a cone test)
REFER = 1  # anything else: the numpy reference analyses this configuration

# Integer constants of a layout (``sizes``): n_I, n_II, m, k, nv, n_y, n_c, planar.
N_ONE, N_TWO, M, K, NV, N_Y, N_C, PLANAR = range(8)
# Float constants (``limits``): singular condition, slip, zero row, cone tolerances, plane normal
# (3 entries), moving tolerance.
SINGULAR, SLIP, ZERO_ROW, CONE_TOLERANCE, PLANE, MOVING = 0, 1, 2, 3, 4, 7


@njit(cache=True, error_model="numpy")  # x / 0 is inf or NaN, as in numpy
def _cross(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True, error_model="numpy")  # x / 0 is inf or NaN, as in numpy
def _row_directions(normals: np.ndarray, row_contact: np.ndarray, row_kind: np.ndarray,
                    planar: bool, plane: np.ndarray, out: np.ndarray, scratch: np.ndarray) -> None:
    """``[n, t₁, t₂]`` of each row into ``out`` (m, 3), as :func:`jampin.analysis.constraints.row_vectors`.

    ``scratch``: work space, shape (3, 3).
    """
    t1, t2, axis = scratch[0], scratch[1], scratch[2]
    for r in range(len(row_contact)):
        n = normals[row_contact[r]]
        kind = row_kind[r]
        if kind == 0:
            out[r] = n
            continue
        if planar:
            _cross(plane, n, out[r])
            continue
        pick = 0
        for a in range(1, 3):
            if abs(n[a]) < abs(n[pick]):
                pick = a
        axis[:] = 0.0
        axis[pick] = 1.0
        _cross(n, axis, t1)
        length = np.sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2])
        for a in range(3):
            t1[a] /= length
        if kind == 1:
            out[r] = t1
        else:
            _cross(n, t1, t2)
            out[r] = t2


@njit(cache=True, error_model="numpy")  # x / 0 is inf or NaN, as in numpy
def _equilibrated_solve(matrix: np.ndarray, rhs: np.ndarray, scale: np.ndarray, scale_columns: bool,
                        threshold: float, solved: np.ndarray, other: np.ndarray,
                        lu: np.ndarray, work: np.ndarray) -> float:
    """Solve ``M X = rhs`` (n × n, n × r) by LU with partial pivoting; the 1-norm condition κ₁.

    As :func:`jampin.analysis.equilibration.equilibrated_solve`: ``scale`` is the coordinate
    scale (the columns of ``A_I`` when ``scale_columns``, the rows of ``Φ_I``
    otherwise), ``other`` receives the other side's equilibration. Returns κ₁ of
    the equilibrated matrix, or −1 where this kernel cannot decide (a zero or
    non-finite scale, a zero pivot, κ₁ not clearly below ``threshold``): the
    reference decides those. ``lu`` (n, n) and ``work`` (n, r + n): work space.
    """
    n = matrix.shape[0]
    width = rhs.shape[1]
    for p in range(n):  # the other side's 2-norms, each entry divided by its coordinate's scale
        total = 0.0
        for c in range(n):
            ratio = (matrix[p, c] if scale_columns else matrix[c, p]) / scale[c]
            total += ratio * ratio
        other[p] = np.sqrt(total)
    rows = other if scale_columns else scale
    cols = scale if scale_columns else other
    left = 0.0  # ‖Â‖₁
    for j in range(n):
        total = 0.0
        for i in range(n):
            total += abs(matrix[i, j] / rows[i] / cols[j])
        if not np.isfinite(total):
            return -1.0
        left = max(left, total)
    lu[:, :] = matrix
    work[:, :width] = rhs
    work[:, width:] = 0.0
    for i in range(n):
        work[i, width + i] = 1.0
    for c in range(n):
        pivot = c
        for i in range(c + 1, n):
            if abs(lu[i, c]) > abs(lu[pivot, c]):
                pivot = i
        if lu[pivot, c] == 0.0:
            return -1.0
        if pivot != c:
            for j in range(n):
                lu[c, j], lu[pivot, j] = lu[pivot, j], lu[c, j]
            for j in range(width + n):
                work[c, j], work[pivot, j] = work[pivot, j], work[c, j]
        for i in range(c + 1, n):
            factor = lu[i, c] / lu[c, c]
            for j in range(c + 1, n):
                lu[i, j] -= factor * lu[c, j]
            for j in range(width + n):
                work[i, j] -= factor * work[c, j]
    for c in range(n - 1, -1, -1):
        for j in range(width + n):
            total = work[c, j]
            for i in range(c + 1, n):
                total -= lu[c, i] * work[i, j]
            work[c, j] = total / lu[c, c]
    right = 0.0  # ‖Â⁻¹‖₁ with Â⁻¹ = C M⁻¹ R
    for j in range(n):
        total = 0.0
        for i in range(n):
            total += abs(work[i, width + j]) * cols[i] * rows[j]
        right = max(right, total)
    condition = left * right
    if not condition <= threshold / (2.0 * n):
        return -1.0
    for i in range(n):
        for j in range(width):
            if not np.isfinite(work[i, j]):
                return -1.0
            solved[i, j] = work[i, j]
    return condition


@njit(cache=True, error_model="numpy")  # x / 0 is inf or NaN, as in numpy
def _norm(values: np.ndarray) -> float:
    total = 0.0
    for v in values:
        total += v * v
    return np.sqrt(total)


@njit(cache=True, error_model="numpy")  # x / 0 is inf or NaN, as in numpy
def _regular_norm(norm: float) -> bool:
    """A norm the direct formula gives as the reference does (no overflow or underflow)."""
    return norm == 0.0 or (norm > 1e-150 and norm < 1e150)


@njit(cache=True, error_model="numpy")  # x / 0 is inf or NaN, as in numpy
def analyze_points(
    jacobians: np.ndarray, normals: np.ndarray, gravity: np.ndarray,
    v_two: np.ndarray, tau_one: np.ndarray, keep: np.ndarray,
    one: np.ndarray, two: np.ndarray, row_contact: np.ndarray, row_kind: np.ndarray,
    sliding: np.ndarray, normal_row: np.ndarray, rolling: np.ndarray, tangent_rows: np.ndarray,
    mu: np.ndarray, sizes: np.ndarray, limits: np.ndarray, offsets: np.ndarray,
    status: np.ndarray, buffer: np.ndarray, conditioning: np.ndarray,
    pulls: np.ndarray, outside: np.ndarray, noise: np.ndarray, normalized: np.ndarray,
) -> None:
    """Conditions 1–3 and the jamming matrix of B configurations with point contacts.

    Inputs as :func:`jampin.analysis.stacked_analysis.analyze_stack` has them after the
    kinematics: ``jacobians`` (B, k, 3, nv), ``normals`` (B, k, 3), ``gravity``
    (B, nv), ``v_two`` (B, n_II), ``tau_one`` (B, n_I), ``keep`` (B, n_II) bool (the
    candidate E_J; those that stand still are cleared in place, as the reference's
    ``moving_stage``); the
    layout's index arrays (:class:`jampin.contacts.layout.ContactLayout`, the group-I and
    group-II coordinates ``one``, ``two``); ``sizes`` and ``limits`` (see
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
    threshold, slip_tolerance = limits[SINGULAR], limits[SLIP]
    plane = limits[PLANE : PLANE + 3]
    k_s = len(sliding)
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
    scratch = np.empty((3, 3))
    lu = np.empty((n_one, n_one))
    work_one = np.empty((n_one, 1 + n_one))
    work_two = np.empty((n_one, 1 + n_c + n_one))
    for b in range(count):
        if status[b] == REFER:
            continue
        status[b] = REFER  # until every stage has passed
        jac, normal = jacobians[b], normals[b]
        if planar:  # the reference refuses contacts that leave the plane
            bad = False
            for c in range(k):
                total, size = 0.0, 0.0
                for j in range(nv):
                    along = plane[0] * jac[c, 0, j] + plane[1] * jac[c, 1, j] + plane[2] * jac[c, 2, j]
                    total += along * along
                    for a in range(3):
                        size += jac[c, a, j] * jac[c, a, j]
                if (abs(normal[c, 0] * plane[0] + normal[c, 1] * plane[1] + normal[c, 2] * plane[2]) > 1e-9
                        or np.sqrt(total) > 1e-9 * max(np.sqrt(size), 1e-300)):
                    bad = True
            if bad:
                continue
        # Condition 1: A_I v_I = −A_II v_II, equilibrated by each coordinate's reach.
        _row_directions(normal, row_contact, row_kind, planar, plane, directions, scratch)
        for r in range(m):
            c = row_contact[r]
            for j in range(nv):
                constraints[r, j] = (directions[r, 0] * jac[c, 0, j] + directions[r, 1] * jac[c, 1, j]
                                     + directions[r, 2] * jac[c, 2, j])
        for c in range(k):
            for j in range(nv):
                column_norms[c, j] = np.sqrt(jac[c, 0, j] ** 2 + jac[c, 1, j] ** 2 + jac[c, 2, j] ** 2)
        # E_J: candidates that stand still up to noise leave it (jampin.analysis.jammed.still_joints).
        top = 0.0
        for i in range(n_two):
            largest = 0.0
            for c in range(k):
                largest = max(largest, column_norms[c, two[i]])
            lever[i] = largest
            speed = abs(v_two[b, i]) * largest
            if speed > top:
                top = speed
        remaining = False
        for i in range(n_two):
            if keep[b, i] and lever[i] > 0.0 and abs(v_two[b, i]) * lever[i] <= limits[MOVING] * top:
                keep[b, i] = False
            remaining |= keep[b, i]
        if not remaining:
            continue  # a named E_J that stands still: the reference names the error
        for i in range(n_one):
            largest = column_norms[0, one[i]]
            for c in range(1, k):
                largest = max(largest, column_norms[c, one[i]])
            reach[i] = largest
            for r in range(m):
                a_one[r, i] = constraints[r, one[i]]
        for r in range(m):
            total = 0.0
            for i in range(n_two):
                total += constraints[r, two[i]] * v_two[b, i]
            rhs[r, 0] = total
        kinematic = _equilibrated_solve(a_one, rhs, reach, True, threshold, solved, other, lu, work_one)
        if kinematic < 0.0:
            continue
        for i in range(n_two):
            velocity[two[i]] = v_two[b, i]
        for i in range(n_one):
            velocity[one[i]] = -solved[i, 0]
        # Slip of the sliding contacts; one speed scale for the whole plan.
        scale = 0.0
        for c in range(k):
            total = 0.0
            for j in range(nv):
                total += column_norms[c, j] * abs(velocity[j])
            scale = max(scale, total)
        stuck = not np.isfinite(scale)
        for i in range(k_s):
            c = sliding[i]
            for a in range(3):
                total = 0.0
                for j in range(nv):
                    total += jac[c, a, j] * velocity[j]
                vector[a] = total
            along = normal[c, 0] * vector[0] + normal[c, 1] * vector[1] + normal[c, 2] * vector[2]
            for a in range(3):
                vector[a] -= normal[c, a] * along
            speed = _norm(vector)
            if not (speed > slip_tolerance * scale) or speed == 0.0 or not np.isfinite(speed):
                stuck = True
            for a in range(3):
                slip[c, a] = vector[a] / speed
        if stuck:
            continue
        # Condition 2: [Φ | Φʸᶻ] with the difference form 2μ s of the z columns.
        for r in range(m):
            for j in range(nv):
                c = row_contact[r]
                wrenches[j, r] = (directions[r, 0] * jac[c, 0, j] + directions[r, 1] * jac[c, 1, j]
                                  + directions[r, 2] * jac[c, 2, j])
        for i in range(k_s):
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
                _cross(normal[c], slip[c], vector)
                sticks = 1.0 if mu[c] > 0.0 else 0.0
                for j in range(nv):
                    wrenches[j, m + i] = sticks * (vector[0] * jac[c, 0, j] + vector[1] * jac[c, 1, j]
                                                   + vector[2] * jac[c, 2, j])
        for i in range(n_one):
            for r in range(m):
                phi_one[i, r] = wrenches[one[i], r]
            statics[i, 0] = gravity[b, one[i]] - tau_one[b, i]
            for c in range(n_c):
                statics[i, 1 + c] = wrenches[one[i], m + c]
        static = _equilibrated_solve(phi_one, statics, reach, False, threshold, solution, other, lu, work_two)
        if static < 0.0:
            continue
        row = buffer[b]
        at_velocity, at_slip, at_intensities = offsets[0], offsets[1], offsets[2]
        at_efforts, at_values, at_scale = offsets[3], offsets[4], offsets[5]
        finite = True
        for c in range(n_c):  # ‖(C Φ_I⁻¹ Φʸᶻ_I)_c‖, the through-term's right factor
            total = 0.0
            for i in range(m):
                term = solution[i, 1 + c] * other[i]
                total += term * term
            right[c] = np.sqrt(total)
            finite &= _regular_norm(right[c])
        for j in range(n_two):
            coordinate = two[j]
            supplied = 0.0  # (Φ_II c)_j
            left = 0.0
            for i in range(m):
                supplied += wrenches[coordinate, i] * solution[i, 0]
                term = wrenches[coordinate, i] / other[i]
                left += term * term
            left = np.sqrt(left)
            effort = gravity[b, coordinate] - supplied
            row[at_efforts + j] = effort
            finite &= np.isfinite(effort) and _regular_norm(left)
            sign = (1.0 if v_two[b, j] > 0.0 else -1.0 if v_two[b, j] < 0.0 else 0.0) if keep[b, j] else 0.0
            norm, size = 0.0, 0.0
            for c in range(n_c):
                through = 0.0
                for i in range(m):
                    through += wrenches[coordinate, i] * solution[i, 1 + c]
                value = -sign * (wrenches[coordinate, m + c] - through) if keep[b, j] else 0.0
                magnitude = abs(wrenches[coordinate, m + c]) + left * right[c]
                row[at_values + j * n_c + c] = value
                norm += value * value
                size += magnitude * magnitude
            norm, size = np.sqrt(norm), np.sqrt(size)
            finite &= np.isfinite(norm) and _regular_norm(norm) and _regular_norm(size)
            condition = max(max(static, kinematic), 1.0)
            noise[b, j] = keep[b, j] and not (norm > limits[ZERO_ROW] * size * condition) and size != 0.0
            scale = norm if norm > 0.0 else 1.0
            row[at_scale + j] = scale
            for c in range(n_c):
                normalized[b, j, c] = row[at_values + j * n_c + c] / scale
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
        # Condition 3: normal intensities compressive, rolling contacts strictly inside their cones.
        margin = limits[CONE_TOLERANCE] * largest
        failed = False
        for c in range(k):
            pulls[b, c] = not (solution[normal_row[c], 0] > margin)
            outside[b, c] = False
            failed |= pulls[b, c]
        for i in range(len(rolling)):
            c = rolling[i]
            total = 0.0
            for t in range(tangent_rows.shape[1]):
                total += solution[tangent_rows[i, t], 0] ** 2
            bound = mu[c] * solution[normal_row[c], 0] - margin
            outside[b, c] = not pulls[b, c] and not (np.sqrt(total) < bound)
            failed |= outside[b, c]
        status[b] = CONE if failed else CLEAR
