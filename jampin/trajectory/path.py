"""Planned paths: configurations over time and the velocities they imply.

A planner hands over a path, never velocities; the planned velocity of every
coordinate is the time derivative of the path, taken on the configuration
manifold (Pinocchio's ``difference`` and ``integrate``), so free-flyer,
planar and continuous (unbounded revolute) joints are handled in their own
Lie group and their velocities are Pinocchio's (body-local for free-flyer
and planar joints).

* **Samples** ``q_0 … q_{T-1}`` at strictly increasing times: the velocities
  are those of the C¹ piecewise cubic Hermite interpolant in the Lie group
  whose tangent at each sample is the derivative of the parabola through the sample and its two
  neighbours (Bessel's tangents; the one-sided parabola at the two ends). In
  the tangent space at ``q_i``, with ``h₋ = t_i − t_{i−1}``, ``h₊ = t_{i+1} − t_i``,
  ``d₋ = −difference(q_i, q_{i−1})/h₋`` and ``d₊ = difference(q_i, q_{i+1})/h₊``:

      v_i = (h₊ d₋ + h₋ d₊) / (h₋ + h₊)                      (interior)
      v_0 = (e₁ H/h₀ − e₂ h₀/H) / h₁,  H = h₀ + h₁             (first sample)

  with ``e₁ = difference(q_0, q_1)``, ``e₂ = difference(q_0, q_2)``, and the
  mirror image at the last sample. The formula is exact for quadratic motion in
  each coordinate chart, second-order accurate for uneven spacing, and odd
  under time reversal: the same samples played backwards get exactly the
  negated velocities (up to the rounding of the time steps). Verdicts are
  taken at the samples, so only the interpolant's tangents there are needed.
* **A callable** ``t ↦ q``: the central difference ``(difference(q, q(t+h)) −
  difference(q, q(t−h)))/(2h)`` at ``q = q(t)``, one-sided second order within
  ``h`` of an end of the time range, with ``h`` chosen from the time
  tolerance (:func:`difference_step`) and at least :data:`STEP_SPACINGS` float
  spacings of the latest time; the steps actually taken (``(t + h) − t``,
  exact in floats) are the ones divided by, so rounding of ``t ± h`` at large
  ``|t|`` (Unix timestamps) costs no accuracy.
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
        for name in samples:
            if name not in names:
                raise UnknownNameError("joint", name, names, "trajectory")
        missing = [n for n in names if n not in samples]
        if missing:
            raise InputError("trajectory", f"no samples for joints {missing}")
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


def check_configurations(model: pin.Model, q: np.ndarray, what: str, times: np.ndarray | None = None) -> None:
    """Raise InputError naming the first non-finite or unnormalized row of ``q`` (T, nq)."""
    finite = np.all(np.isfinite(q), axis=1)
    for i, row in enumerate(q):
        where = f"sample {i}" if times is None else f"t = {float(times[i])!r} s"
        if not finite[i]:
            raise InputError(what, f"configuration at {where} contains NaN or infinite values")
        if not pin.isNormalized(model, row, NORMALIZED_Q):
            raise InputError(
                what,
                f"configuration at {where} is not normalized (a free-flyer quaternion, or a "
                "planar / continuous joint's (cos, sin), must have unit norm)",
            )


def sample_velocities(model: pin.Model, times: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Generalized velocities at the samples, shape (T, nv) (module docstring).

    Args:
        model: the Pinocchio model.
        times: strictly increasing sample times [s], shape (T,), T ≥ 2.
        q: configurations, shape (T, nq).
    """
    count = len(times)
    h = np.diff(times)
    forward = np.array([pin.difference(model, q[i], q[i + 1]) for i in range(count - 1)])
    backward = np.array([-pin.difference(model, q[i], q[i - 1]) for i in range(1, count)])
    v = np.empty((count, model.nv))
    if count == 2:
        v[0] = forward[0] / h[0]
        v[1] = backward[0] / h[0]
        return v
    before, after = h[:-1, None], h[1:, None]  # h₋, h₊ at the interior samples
    v[1:-1] = (after * backward[:-1] / before + before * forward[1:] / after) / (before + after)
    v[0] = _end_velocity(model, q[0], q[1], q[2], h[0], h[1])
    v[-1] = -_end_velocity(model, q[-1], q[-2], q[-3], h[-1], h[-2])
    return v


def _end_velocity(model: pin.Model, q0: np.ndarray, q1: np.ndarray, q2: np.ndarray, h0: float, h1: float) -> np.ndarray:
    """The derivative at ``q0`` of the parabola through q0, q1, q2 at times 0, h0, h0 + h1.

    Both differences are taken in the tangent space at ``q0``; with
    ``e₁ = difference(q0, q1)``, ``e₂ = difference(q0, q2)`` and ``H = h0 + h1``,
    ``v = (e₁ H/h0 − e₂ h0/H) / h1``.
    """
    e1, e2 = pin.difference(model, q0, q1), pin.difference(model, q0, q2)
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
    (``a = −b = h`` central, ``b = 2a = ±2h`` one-sided).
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
    return q, v
