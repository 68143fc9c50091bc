"""Planned paths: configurations over time and the velocities they imply.

A planner hands over a path (its own velocities are optional,
:func:`jampin.trajectory.check.check_trajectory`); the planned velocity is
read off the path on the configuration manifold (Pinocchio's ``difference``
and ``integrate``), so free-flyer, planar and continuous (unbounded revolute)
joints are handled in their own Lie group and their velocities are
Pinocchio's (body-local for free-flyer and planar joints).

The quasistatic test reads the direction of motion, not the speed, so the
direction comes from the path's geometry and the speed from its timing:

* **Samples** ``q_0 … q_{T-1}`` at strictly increasing times: the direction at
  each sample is the tangent over chord length (``c = ‖difference‖`` between
  neighbouring distinct configurations) of the C¹ piecewise cubic Hermite
  interpolant whose tangent is the derivative of the parabola through the
  sample and its two neighbours (Bessel's tangents; the one-sided parabola at
  the two ends). In the tangent space at ``q_i``, with ``c₋``, ``c₊`` the chords
  to the previous and next configurations, ``d₋ = −difference(q_i, q_{i−1})/c₋``
  and ``d₊ = difference(q_i, q_{i+1})/c₊``:

      u_i = (c₊ d₋ + c₋ d₊) / (c₋ + c₊)                      (interior)
      u_0 = (e₁ C/c₀ − e₂ c₀/C) / c₁,  C = c₀ + c₁             (first sample)

  with ``e₁ = difference(q_0, q_1)``, ``e₂ = difference(q_0, q_2)``, and the
  mirror image at the last sample. The speed ``ṡ_i`` is the same parabola's
  derivative in time of the arc length ``s(t)``, and ``v_i = u_i ṡ_i``: exact for
  a constant generalized velocity and for any timing of a straight line in a
  chart, odd under time reversal (the same samples played backwards get exactly
  the negated velocities), and any retiming of the same samples changes only
  ``ṡ_i``, never ``u_i``. Where ``ṡ_i`` is at most :data:`REST` of the mean speed
  over the neighbouring steps (rest, such as both ends of a rest-to-rest
  trajectory, where the time derivative is noise pointing anywhere), the speed
  is that mean speed instead. Equal consecutive samples are one configuration
  (a stop), skipped to the next distinct one; a sample with no motion on either
  side is a dwell (``v = 0``). Verdicts are taken at the samples, so only the
  interpolant's tangents there are needed.
* **A callable** ``t ↦ q``: the central difference ``(difference(q, q(t+h)) −
  difference(q, q(t−h)))/(2h)`` at ``q = q(t)``, one-sided second order within
  ``h`` of an end of the time range, with ``h`` chosen from the time
  tolerance (:func:`difference_step`) and at least :data:`STEP_SPACINGS` float
  spacings of the latest time; the steps actually taken (``(t + h) − t``,
  exact in floats) are the ones divided by, so rounding of ``t ± h`` at large
  ``|t|`` (Unix timestamps) costs no accuracy. Its direction is that of the
  path to ``O(h²)`` whatever the timing; at rest (the step's displacement is
  the acceleration's alone) it is the direction of the step forward, or of the
  step arriving at the end of the range.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np
import pinocchio as pin

from jampin.exceptions import InputError, UnknownNameError
from jampin.inputs import numeric_array, short_repr
from jampin.tolerances import NORMALIZED_Q

Path = Callable[[float], Sequence[float] | np.ndarray]

#: The difference step of a callable path is at least this many float spacings at the latest time
#: of its range, so that ``t ± h`` and ``t ± 2h`` are distinct floats well apart from ``t``.
STEP_SPACINGS = 64

#: A point moving slower than this fraction of the mean speed over its neighbouring steps is at
#: rest: its time derivative is rounding or truncation noise, and its direction is the path's.
REST = 1e-3

#: Consecutive samples whose step is at most this fraction of the plan's longest step are the
#: same configuration (a stop): the path's direction skips to the next distinct configuration.
SAME = 1e-12



def check_joint_keys(values: Mapping[str, object], names: Sequence[str], what: str, noun: str) -> None:
    """Refuse a by-name mapping ``values`` (argument ``what``) that names a joint not in ``names``
    or leaves one of them out (``no <noun> for joints [...]``)."""
    for name in values:
        if name not in names:
            raise UnknownNameError("joint", name, names, what)
    missing = [n for n in names if n not in values]
    if missing:
        raise InputError(what, f"no {noun} for joints {missing}")

def sample_times(times: Sequence[float] | np.ndarray, count: int) -> np.ndarray:
    """Validated sample times [s], shape (count,): finite and strictly increasing."""
    t = np.asarray(times, dtype=float)
    if t.shape != (count,):
        raise InputError("times", f"expected shape ({count},) (one time per sample), got {t.shape}")
    if not np.all(np.isfinite(t)):
        raise InputError("times", f"contains NaN or infinite values at samples {np.flatnonzero(~np.isfinite(t)).tolist()}")
    steps = np.diff(t)
    if np.any(steps <= 0.0):
        i = int(np.argmax(steps <= 0.0))
        raise InputError(
            "times", f"must be strictly increasing: t[{i}] = {float(t[i])!r} is followed by t[{i + 1}] = {float(t[i + 1])!r}"
        )
    return t


def configuration_samples(model: pin.Model, samples: np.ndarray | Mapping[str, object]) -> np.ndarray:
    """Configurations as an array of shape (T, nq) in Pinocchio's order.

    Args:
        model: the Pinocchio model.
        samples: shape (T, nq), or a mapping from joint name to samples (shape
            (T,) for a 1-coordinate joint, (T, joint nq) otherwise). Every
            joint with configuration coordinates must be given.

    Raises:
        InputError: wrong shape, missing joints, NaN, or an unnormalized
            free-flyer / planar / continuous configuration.
        UnknownNameError: a name is not a joint of the model.
    """
    if isinstance(samples, Mapping):
        names = [model.names[j] for j in range(1, model.njoints) if model.joints[j].nq > 0]
        check_joint_keys(samples, names, "trajectory", "samples")
        columns = [np.asarray(samples[n], dtype=float) for n in names]
        count = len(columns[0]) if columns and columns[0].ndim else 0
        q = np.empty((count, model.nq))
        for name, column in zip(names, columns):
            joint = model.joints[model.getJointId(name)]
            if column.ndim == 1 and joint.nq == 1:
                column = column[:, None]
            if column.shape != (count, joint.nq):
                raise InputError(
                    f"trajectory[{name!r}]", f"expected shape ({count}, {joint.nq}), got {column.shape}"
                )
            q[:, joint.idx_q : joint.idx_q + joint.nq] = column
    else:
        q = np.array(samples, dtype=float)
        if q.ndim != 2 or q.shape[1] != model.nq:
            raise InputError("trajectory", f"expected shape (T, {model.nq}), got {q.shape}")
    if len(q) < 2:
        raise InputError("trajectory", f"needs at least 2 samples to have a velocity, got {len(q)}")
    check_configurations(model, q, "trajectory")
    return q


def velocity_samples(model: pin.Model, velocities: np.ndarray | Mapping[str, object], times: np.ndarray) -> np.ndarray:
    """A planner's velocities at the samples as an array of shape (T, nv) in Pinocchio's order.

    Args:
        model: the Pinocchio model.
        velocities: shape (T, nv), or a mapping from joint name to velocities
            (shape (T,) for a one-dof joint, (T, joint nv) otherwise) [m/s, rad/s];
            every joint with a velocity must be given.
        times: the sample times [s], shape (T,), to name a bad sample.

    Raises:
        InputError: wrong shape, a missing joint, a value that is not a real
            number, NaN or infinity (naming ``velocities``, the joint and the sample).
        UnknownNameError: a name is not a joint of the model.
    """
    count = len(times)
    joints = [j for j in range(1, model.njoints) if model.joints[j].nv > 0]
    names = [model.names[j] for j in joints]
    if isinstance(velocities, Mapping):
        check_joint_keys(velocities, names, "velocities", "velocities")
        v = np.empty((count, model.nv))
        for name, j in zip(names, joints):
            joint = model.joints[j]
            column = numeric_array(velocities[name], f"velocities[{name!r}]")
            if column.ndim == 1 and joint.nv == 1:
                column = column[:, None]
            if column.shape != (count, joint.nv):
                raise InputError(f"velocities[{name!r}]", f"expected shape ({count}, {joint.nv}), got {column.shape}")
            v[:, joint.idx_v : joint.idx_v + joint.nv] = column
    else:
        v = numeric_array(velocities, "velocities")
        if v.shape != (count, model.nv):
            raise InputError("velocities", f"expected shape ({count}, {model.nv}) (one row per sample), got {v.shape}")
    bad = ~np.isfinite(v)
    if bad.any():
        i, k = (int(x) for x in np.argwhere(bad)[0])
        name = names[int(np.searchsorted([model.joints[j].idx_v for j in joints], k, side="right")) - 1]
        raise InputError(
            "velocities", f"joint {name!r} at sample {i} (t = {float(times[i])!r} s) is {float(v[i, k])!r}; expected a finite number"
        )
    return v


def check_configurations(model: pin.Model, q: np.ndarray, what: str, times: np.ndarray | None = None) -> None:
    """Raise InputError naming the first non-finite or unnormalized row of ``q`` (T, nq)."""
    finite = np.all(np.isfinite(q), axis=1)
    normalized = pin.isNormalized
    for i, row in enumerate(q):
        if finite[i] and normalized(model, row, NORMALIZED_Q):
            continue
        where = f"sample {i}" if times is None else f"t = {float(times[i])!r} s"
        if not finite[i]:
            raise InputError(what, f"configuration at {where} contains NaN or infinite values")
        raise InputError(
            what,
            f"configuration at {where} is not normalized (a free-flyer quaternion, or a "
            "planar / continuous joint's (cos, sin), must have unit norm)",
        )


def sample_velocities(model: pin.Model, times: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Generalized velocities at the samples, shape (T, nv): the path's direction times its speed.

    The direction is geometric, so any retiming of the same samples gets the same
    directions: the tangent ``u_i`` of the path over its chord length (Bessel's
    tangents of the module docstring with the chord lengths ``c = ‖difference‖`` in
    place of the time steps), taken over the distinct configurations (a run of equal
    samples is one configuration). The speed is ``ṡ_i``, Bessel's derivative in time
    of the arc length ``s(t)`` (the sum of the chords), so ``v_i = u_i ṡ_i`` [units of
    ``v`` per second]. Where ``ṡ_i`` is at most :data:`REST` of the mean speed over the
    steps next to the sample (rest, e.g. the ends of a rest-to-rest trajectory, where
    the time derivative is rounding noise), ``v_i = u_i`` times that mean speed.

    A sample with no motion on either side (three equal samples in a row, or all
    samples equal) gets ``v = 0``: a dwell, refused by :func:`jampin.trajectory.check.check_trajectory`.

    Args:
        model: the Pinocchio model.
        times: strictly increasing sample times [s], shape (T,), T ≥ 2.
        q: configurations, shape (T, nq).
    """
    count = len(times)
    difference = pin.difference
    steps = np.array([difference(model, q[i], q[i + 1]) for i in range(count - 1)])
    chords = np.linalg.norm(steps, axis=1)
    v = np.zeros((count, model.nv))
    moved = chords > SAME * chords.max()
    if moved.all():  # no stop (the usual case): every sample is its own configuration
        tangent = _chord_tangents(model, q, steps, chords)
        mean = chords / np.diff(times)
        arc = np.empty(count)
        arc[0] = 0.0
        np.cumsum(chords, out=arc[1:])
        speed = _bessel_slopes(times, arc)
        leaving, arriving = np.empty(count), np.empty(count)
        leaving[:-1], leaving[-1] = mean, 0.0
        arriving[0], arriving[1:] = 0.0, mean
        nearby = np.maximum(leaving, arriving)
        np.multiply(tangent, np.where(speed <= REST * nearby, nearby, speed)[:, None], out=v)
        return v
    if not moved.any():
        return v
    chords = np.where(moved, chords, 0.0)
    run = np.concatenate([[0], np.cumsum(moved)])  # each sample's distinct configuration
    first = np.concatenate([[0], np.flatnonzero(moved) + 1])  # its first sample
    tangent = _chord_tangents(model, q[first])[run]
    arc = np.concatenate([[0.0], np.cumsum(chords)])
    speed = _bessel_slopes(times, arc)
    mean = np.where(moved, chords / np.diff(times), 0.0)  # mean speed over each step
    # the mean speed over the steps joining each sample's configuration to its neighbours
    leaving = np.concatenate([mean[first[1:] - 1], [0.0]])[run]
    arriving = np.concatenate([[0.0], mean[first[1:] - 1]])[run]
    nearby = np.maximum(leaving, arriving)
    rest = speed <= REST * nearby
    v[:] = tangent * np.where(rest, nearby, speed)[:, None]
    dwell = np.zeros(count, dtype=bool)
    dwell[1:-1] = ~moved[:-1] & ~moved[1:]
    v[dwell] = 0.0
    return v


def _chord_tangents(
    model: pin.Model, p: np.ndarray, forward: np.ndarray | None = None, c: np.ndarray | None = None
) -> np.ndarray:
    """Bessel's tangents over chord length at distinct configurations ``p`` (M ≥ 2, nq): shape (M, nv).

    ``forward``, ``c``: the steps ``difference(p[i], p[i + 1])`` (M − 1, nv) and their norms, when
    the caller has them (the same numbers)."""
    count = len(p)
    difference = pin.difference
    if forward is None:
        forward = np.array([difference(model, p[i], p[i + 1]) for i in range(count - 1)])
        c = np.linalg.norm(forward, axis=1)
    backward = np.array([-difference(model, p[i], p[i - 1]) for i in range(1, count)])
    u = np.empty((count, model.nv))
    if count == 2:
        u[:] = forward[0] / c[0]
        return u
    before, after = c[:-1, None], c[1:, None]
    u[1:-1] = (after * backward[:-1] / before + before * forward[1:] / after) / (before + after)
    u[0] = _end_velocity(model, p[0], p[1], p[2], c[0], c[1], forward[0])
    u[-1] = -_end_velocity(model, p[-1], p[-2], p[-3], c[-1], c[-2], -backward[-1])
    return u


def _bessel_slopes(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Bessel's derivative of the samples ``y(t)`` (T ≥ 2,) at each sample: the parabola through it
    and its two neighbours (the one-sided parabola at the ends; the secant for two samples)."""
    h = np.diff(t)
    slope = np.diff(y) / h
    if len(t) == 2:
        return np.array([slope[0], slope[0]])
    d = np.empty(len(t))
    d[1:-1] = (h[1:] * slope[:-1] + h[:-1] * slope[1:]) / (h[:-1] + h[1:])
    d[0] = slope[0] + (slope[0] - slope[1]) * h[0] / (h[0] + h[1])
    d[-1] = slope[-1] + (slope[-1] - slope[-2]) * h[-1] / (h[-1] + h[-2])
    return d


def _end_velocity(
    model: pin.Model, q0: np.ndarray, q1: np.ndarray, q2: np.ndarray, h0: float, h1: float, e1: np.ndarray | None = None
) -> np.ndarray:
    """The derivative at ``q0`` of the parabola through q0, q1, q2 at times 0, h0, h0 + h1.

    Both differences are taken in the tangent space at ``q0``; with
    ``e₁ = difference(q0, q1)`` (given, or computed), ``e₂ = difference(q0, q2)`` and
    ``H = h0 + h1``, ``v = (e₁ H/h0 − e₂ h0/H) / h1``.
    """
    e1 = pin.difference(model, q0, q1) if e1 is None else e1
    e2 = pin.difference(model, q0, q2)
    span = h0 + h1
    return (e1 * span / h0 - e2 * h0 / span) / h1


def difference_step(t_range: tuple[float, float], tol: float) -> float:
    """The central-difference step h [s] for a callable path over ``t_range``.

    The truncation error of the central difference is ``O(h²)`` and its
    rounding error ``O(ε/h)``; ``h = √(tol · span)`` makes the first
    comparable to the time tolerance (a relative velocity error of about
    ``tol/span``), clipped to ``[ε^⅓ span, 10⁻³ span]`` so that neither error
    dominates for very small or large ``tol``, and raised to :data:`STEP_SPACINGS`
    float spacings at ``max(|t0|, |t1|)`` where the times are that coarse.

    Raises:
        InputError: the range is too short for that step (``2h > span``: fewer than
            ``2 STEP_SPACINGS`` floats in it), naming ``t_range``.
    """
    lo, hi = t_range
    span = hi - lo
    eps = np.finfo(float).eps
    h = float(np.clip(math.sqrt(tol * span), eps ** (1.0 / 3.0) * span, 1e-3 * span))
    spacing = float(np.spacing(max(abs(lo), abs(hi))))
    h = max(h, STEP_SPACINGS * spacing)
    if 2.0 * h > span:
        raise InputError(
            "t_range",
            f"({lo!r}, {hi!r}) holds only {span / spacing:.0f} representable times (spacing {spacing:.3g} s); "
            f"its velocities need at least {2 * STEP_SPACINGS}: shift the times nearer 0 or lengthen the range",
        )
    return h


def path_configurations(model: pin.Model, path: Path, t: np.ndarray) -> np.ndarray:
    """``path(t)`` for every t, shape (len(t), nq), validated: real numbers (no complex values,
    bools or strings, which a float conversion would truncate or reinterpret), finite, normalized;
    an :class:`InputError` names the first time where they are not."""
    q = np.empty((len(t), model.nq))
    for i, value in enumerate(t.tolist()):
        returned = path(value)
        try:
            row = numeric_array(returned, "trajectory")
        except InputError:
            raise InputError(
                "trajectory", f"the path returned {short_repr(returned)} at t = {value!r} s; expected {model.nq} real numbers"
            ) from None
        if row.shape != (model.nq,):
            raise InputError("trajectory", f"the path returned shape {row.shape} at t = {value!r}; expected ({model.nq},)")
        q[i] = row
    check_configurations(model, q, "trajectory", t)
    return q


def path_velocities(
    model: pin.Model, path: Path, t: np.ndarray, t_range: tuple[float, float], step: float
) -> tuple[np.ndarray, np.ndarray]:
    """Configurations and velocities of a callable path at times ``t``: (B, nq), (B, nv).

    Central differences with step ``step``; within ``step`` of an end of
    ``t_range`` the one-sided second-order difference inward (the path is
    never evaluated outside ``t_range``). Both are the derivative at 0 of the
    parabola through ``(0, 0), (a, e₁), (b, e₂)``, ``v = (e₁ b/a − e₂ a/b)/(b − a)``,
    with the offsets ``a = t₁ − t``, ``b = t₂ − t`` of the times actually evaluated
    (``a = −b = h`` central, ``b = 2a = ±2h`` one-sided). Where ``‖v‖ |a|`` is at most
    :data:`REST` of ``‖e₁‖`` (rest: the path moves by its acceleration alone, and ``v``
    is truncation or rounding noise), ``v = e₁/a``: the mean velocity over the step
    forward (at the end of ``t_range``, over the step arriving there).
    """
    q = path_configurations(model, path, t)
    lo, hi = t_range
    side = np.where(t - step < lo, 1.0, np.where(t + step > hi, -1.0, 0.0))
    first = np.where(side == 0.0, t + step, t + side * step)
    second = np.where(side == 0.0, t - step, t + 2.0 * side * step)
    near = path_configurations(model, path, first)
    far = path_configurations(model, path, second)
    a, b = first - t, second - t  # the steps taken (to one rounding), not the ones asked for
    v = np.empty((len(t), model.nv))
    for i in range(len(t)):
        e1 = pin.difference(model, q[i], near[i])
        e2 = pin.difference(model, q[i], far[i])
        v[i] = (e1 * (b[i] / a[i]) - e2 * (a[i] / b[i])) / (b[i] - a[i])
        if np.linalg.norm(v[i]) * abs(a[i]) <= REST * np.linalg.norm(e1):
            v[i] = e1 / a[i]  # at rest: the mean velocity over the step to t + a (inward at an end)
    return q, v
