"""Robot-only trajectories: workpieces that ride on a frame of the robot (:class:`Attachment`).

A planner plans the robot; a grasped workpiece follows the hand. An
:class:`Attachment` says that the free-flyer (or planar) joint ``joint`` of a
workpiece moves rigidly with the model frame ``frame``: at every configuration
the joint's frame sits at ``placement`` in ``frame``, so its world placement is
``oMf · placement`` and its configuration is the joint transform

    M_joint = (oMi_parent · jointPlacement)⁻¹ · oMf · placement,

written as (x, y, z, qx, qy, qz, qw) for a free-flyer and (x, y, cos θ, sin θ) for a
planar joint (which requires ``M_joint`` to be a rotation about the parent's z and a
translation in its xy plane). ``oMf`` comes from forward kinematics of the other
joints, so an attachment may ride on another attached workpiece (they are filled
in dependency order). Joints neither given by a by-name trajectory nor attached
come from a full configuration ``q0``. The velocities of attached joints then
follow from the frame's motion through the same differences of the filled
configurations as every other joint's (:mod:`jampin.trajectory.path`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from jampin.exceptions import InputError, UnknownNameError
from jampin.inputs import finite_vector, numeric_array
from jampin.tolerances import NORMALIZED_Q, OFF_PLANE
from jampin.trajectory.path import Path, configuration_samples

__all__ = ["Attachment", "with_attachments"]

FREE_FLYER, PLANAR = "JointModelFreeFlyer", "JointModelPlanar"


@dataclass(frozen=True)
class Attachment:
    """A workpiece joint that moves rigidly with a model frame (a grasp).

    Attributes:
        joint: name of the workpiece's free-flyer or planar joint.
        frame: name of the model frame it rides on (e.g. the hand), not moved by ``joint``.
        placement: the joint's frame in ``frame`` (``frame_M_joint``), translation [m];
            copied, so the caller may change its own afterwards.
    """

    joint: str
    frame: str
    placement: pin.SE3

    def __post_init__(self) -> None:
        for field in ("joint", "frame"):
            if not isinstance(getattr(self, field), str):
                raise InputError(
                    f"Attachment.{field}", f"expected a name (str), got {getattr(self, field)!r}"
                )
        if not isinstance(self.placement, pin.SE3):
            raise InputError(
                f"Attachment({self.joint!r}).placement",
                f"expected a pinocchio.SE3, got {type(self.placement).__name__}",
            )
        if not np.isfinite(self.placement.homogeneous).all():
            raise InputError(f"Attachment({self.joint!r}).placement", "has NaN or infinite entries")
        object.__setattr__(self, "placement", self.placement.copy())


@dataclass(frozen=True)
class _Resolved:
    """An attachment checked against a model: joint and frame ids, and its configuration slice."""

    attachment: Attachment
    joint_id: int
    frame_id: int
    planar: bool


def with_attachments(
    model: pin.Model,
    trajectory: np.ndarray | Mapping[str, object] | Path,
    attachments: Sequence[Attachment] | None,
    q0: Sequence[float] | np.ndarray | None,
) -> np.ndarray | Mapping[str, object] | Path:
    """The trajectory with its attached joints filled in from their frames, and missing joints from ``q0``.

    Args:
        model: the analyzer's model.
        trajectory: samples by joint name (attached joints left out), or a callable ``t -> q``
            returning such a mapping (one sample per joint) or a full configuration (nq,).
        attachments: the attached workpiece joints; None or empty: none.
        q0: a full configuration, shape (nq,), normalized: the value of every joint that a
            by-name trajectory leaves out and no attachment fills.

    Returns:
        ``trajectory`` itself without attachments and ``q0``; otherwise the configurations,
        shape (T, nq), or a callable returning one configuration (nq,).

    Raises:
        InputError: an attachment's joint given by the trajectory too (or by an array, which
            gives every joint), a malformed ``q0``, ``q0`` with an array, or a planar joint
            pushed out of its plane (naming the joint and the time).
        UnknownNameError: an attachment's joint or frame is not in the model.
    """
    attached = resolve(model, attachments or ())
    if not attached and q0 is None:
        return trajectory
    base = None if q0 is None else _configuration(model, q0)
    if callable(trajectory):
        return lambda t: _point(model, attached, base, trajectory, t)
    if not isinstance(trajectory, Mapping):
        if attached:
            raise InputError(
                "attachments",
                f"the trajectory gives joint {attached[0].attachment.joint!r} (an array of shape (T, nq) gives every "
                "joint); give the trajectory by joint name without the attached joints",
            )
        raise InputError(
            "q0",
            "fills the joints a by-name trajectory leaves out; an array of shape (T, nq) gives every joint",
        )
    return _fill(model, attached, _full(model, trajectory, attached, base), None)


def _point(
    model: pin.Model, attached: list[_Resolved], base: np.ndarray | None, path: Path, t: float
) -> np.ndarray:
    """One configuration (nq,) of a callable path at ``t`` [s], completed."""
    value = path(t)
    if not isinstance(value, Mapping):
        if attached:
            raise InputError(
                "attachments",
                f"the path gives joint {attached[0].attachment.joint!r} at t = {t!r} s (a configuration of shape "
                "(nq,) gives every joint); return the configuration by joint name without the attached joints",
            )
        return value  # a full configuration: the path's own checks name its faults
    try:
        rows = {
            name: np.stack([numeric_array(v, f"trajectory[{name!r}]")] * 2)
            for name, v in value.items()
        }
        return _fill(model, attached, _full(model, rows, attached, base)[:1], np.array([t]))[
            0
        ]  # 2 rows: a trajectory's least
    except InputError as error:
        raise InputError(
            error.what, f"at t = {t!r} s: {str(error)[len(error.what) + 2 :]}"
        ) from None


def resolve(model: pin.Model, attachments: Sequence[Attachment]) -> list[_Resolved]:
    """The attachments checked against ``model``, ordered so that each one's frame and parent are
    filled before it (an attachment riding on another attached workpiece).

    Raises:
        InputError: not an Attachment, a joint that is no free-flyer or planar joint, attached twice,
            a frame moved by its own joint, or attachments riding on each other in a cycle.
        UnknownNameError: unknown joint or frame (the message lists the valid names).
    """
    if isinstance(attachments, Attachment) or not isinstance(attachments, Sequence):
        raise InputError(
            "attachments", f"expected a list of jampin.Attachment, got {type(attachments).__name__}"
        )
    resolved: dict[int, _Resolved] = {}
    for k, a in enumerate(attachments):
        where = f"attachments[{k}]"
        if not isinstance(a, Attachment):
            raise InputError(where, f"expected a jampin.Attachment, got {type(a).__name__}")
        if not model.existJointName(a.joint):
            raise UnknownNameError("joint", a.joint, list(model.names)[1:], where)
        if not model.existFrame(a.frame):
            raise UnknownNameError("frame", a.frame, {f.name for f in model.frames}, where)
        joint_id = model.getJointId(a.joint)
        kind = model.joints[joint_id].shortname()
        if kind not in (FREE_FLYER, PLANAR):
            raise InputError(
                where,
                f"joint {a.joint!r} is a {kind}; only a free-flyer or planar joint can be attached",
            )
        if joint_id in resolved:
            raise InputError(where, f"joint {a.joint!r} is attached twice")
        frame_id = model.getFrameId(a.frame)
        if joint_id in model.supports[model.frames[frame_id].parentJoint]:
            raise InputError(
                where,
                f"frame {a.frame!r} is moved by joint {a.joint!r} itself; attach it to a frame of the robot",
            )
        resolved[joint_id] = _Resolved(a, joint_id, frame_id, kind == PLANAR)
    order: list[_Resolved] = []
    waiting = list(resolved.values())
    while waiting:
        ready = [
            r
            for r in waiting
            if not (set(_depends_on(model, r)) & {w.joint_id for w in waiting if w is not r})
        ]
        if not ready:
            raise InputError(
                "attachments",
                f"joints {[w.attachment.joint for w in waiting]} ride on each other in a cycle",
            )
        order += ready
        waiting = [w for w in waiting if w not in ready]
    return order


def _depends_on(model: pin.Model, r: _Resolved) -> list[int]:
    """Joints whose configuration moves the attachment's frame or the joint's parent."""
    return [
        *model.supports[model.frames[r.frame_id].parentJoint],
        *model.supports[model.parents[r.joint_id]],
    ]


def _configuration(model: pin.Model, q0: Sequence[float] | np.ndarray) -> np.ndarray:
    q = finite_vector(q0, model.nq, "q0")
    if not pin.isNormalized(model, q, NORMALIZED_Q):
        raise InputError(
            "q0",
            "is not normalized (a free-flyer quaternion, or a planar / continuous joint's (cos, sin), must have unit norm)",
        )
    return q


def _full(
    model: pin.Model,
    trajectory: Mapping[str, object],
    attached: list[_Resolved],
    base: np.ndarray | None,
) -> np.ndarray:
    """Configurations (T, nq) from a by-name trajectory, ``q0`` for the joints it leaves out and a
    placeholder for the attached ones (validated by :func:`configuration_samples`)."""
    names = {r.attachment.joint for r in attached}
    given = sorted(names & set(trajectory))
    if given:
        raise InputError(
            "attachments",
            f"the trajectory also gives the attached joint {given[0]!r}; leave it out or drop its attachment",
        )
    count = len(np.asarray(next(iter(trajectory.values())))) if trajectory else 1
    fill = pin.neutral(model) if base is None else base
    full = dict(trajectory)
    for j in range(1, model.njoints):
        name, joint = model.names[j], model.joints[j]
        if joint.nq and name not in full and (base is not None or name in names):
            full[name] = np.repeat(fill[None, joint.idx_q : joint.idx_q + joint.nq], count, axis=0)
    missing = [
        model.names[j]
        for j in range(1, model.njoints)
        if model.joints[j].nq and model.names[j] not in full
    ]
    if missing:
        raise InputError(
            "trajectory",
            f"no samples for joints {missing}; give them, attach them (jampin.Attachment) or pass q0",
        )
    return configuration_samples(model, full)


def _fill(
    model: pin.Model, attached: list[_Resolved], q: np.ndarray, times: np.ndarray | None
) -> np.ndarray:
    """Write every attached joint's configuration into ``q`` (T, nq), in place; returns ``q``."""
    data = model.createData()
    for i, row in enumerate(q):
        for r in attached:
            pin.forwardKinematics(model, data, row)
            frame = pin.updateFramePlacement(model, data, r.frame_id)
            parent = data.oMi[model.parents[r.joint_id]] * model.jointPlacements[r.joint_id]
            motion = parent.actInv(frame * r.attachment.placement)
            joint = model.joints[r.joint_id]
            if r.planar:
                when = f"sample {i}" if times is None else f"t = {float(times[i])!r} s"
                row[joint.idx_q : joint.idx_q + 4] = _planar(motion, r.attachment, when)
            else:
                row[joint.idx_q : joint.idx_q + 7] = pin.SE3ToXYZQUAT(motion)
    return q


def _planar(motion: pin.SE3, attachment: Attachment, when: str) -> np.ndarray:
    """(x, y, cos θ, sin θ) of a planar joint's transform, or an InputError if it leaves the plane."""
    rotation, p = motion.rotation, motion.translation
    tilt = float(np.linalg.norm(rotation[:, 2] - (0.0, 0.0, 1.0)))
    if abs(p[2]) > OFF_PLANE * max(1.0, float(np.linalg.norm(p))) or tilt > OFF_PLANE:
        raise InputError(
            f"Attachment({attachment.joint!r}).placement",
            f"at {when} frame {attachment.frame!r} with this placement puts planar joint {attachment.joint!r} "
            f"{p[2]:.3g} m off its plane, its axis tilted by {tilt:.3g} rad: a planar joint's placement "
            "must keep it in its parent's xy plane, turning about z",
        )
    angle = np.arctan2(rotation[1, 0], rotation[0, 0])
    return np.array([p[0], p[1], np.cos(angle), np.sin(angle)])
