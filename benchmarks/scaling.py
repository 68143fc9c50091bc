"""Synthetic 3D scenes of growing size, for the cost-scaling table.

* ``arm(n)``: a free box sliding on the floor along a fence (five sliding
  contacts, as in the tests' pushed box) pushed by the tip of an n-joint
  position-controlled arm (one more sliding contact): 6 passive coordinates =
  6 constraint rows, n jammed joints, so the decision is the margin LP unless a
  row decides alone.
* ``hand(k)``: a free object held by k fingertips of 3-joint fingers: two rolling
  contacts (fingers of position joints) and k − 2 sliding ones, each on a finger
  whose middle joint is effort-controlled (6 + k − 2 rows and group-I coordinates).

The explicit contacts are world-fixed (``jampin.Contact``); the efforts of the
passive and effort joints are chosen so that every contact presses with unit
intensity (``τ_I = g_I − Φ_I c*``), so each analysis runs to the decision
instead of stopping at a friction-cone failure. The numbers are for cost, not
physics.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from jampin import Contact, JamAnalyzer, VertexFaceContact
from jampin.analysis.stacked_analysis import configuration_view

AXES = (pin.JointModelRZ, pin.JointModelRY, pin.JointModelRX)


def _free_body(model: pin.Model, name: str, mass: float, size: tuple[float, float, float], lever) -> int:
    joint = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), f"{name}_joint")
    inertia = pin.Inertia.FromBox(mass, *size).se3Action(pin.SE3(np.eye(3), np.asarray(lever, dtype=float)))
    model.appendBodyToJoint(joint, inertia, pin.SE3.Identity())
    model.addBodyFrame(name, joint, pin.SE3.Identity(), 0)
    return joint


def _chain(model: pin.Model, name: str, joints: int, base: np.ndarray, link: float = 0.2) -> list[str]:
    parent, names = 0, []
    for i in range(joints):
        placement = pin.SE3(np.eye(3), base if i == 0 else np.array([link, 0.0, 0.0]))
        joint_name = f"{name}_j{i}"
        parent = model.addJoint(parent, AXES[i % 3](), placement, joint_name)
        model.appendBodyToJoint(parent, pin.Inertia.FromBox(0.1, link, 0.02, 0.02), pin.SE3.Identity())
        names.append(joint_name)
    model.addBodyFrame(f"{name}_tip", parent, pin.SE3(np.eye(3), np.array([link, 0.3 * link, 0.2 * link])), 0)
    return names


def _balanced(analyzer: JamAnalyzer, q: np.ndarray, v: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Group-I efforts that make the contact intensities equal ``target``."""
    first = analyzer.analyze(q, v)
    view = configuration_view(analyzer.setup, q, first.sliding_directions)  # the analysis's own Φ and g(q)
    phi, gravity = view.wrenches[0, :, : analyzer.layout.rows], view.gravity[0]
    one = analyzer.partition.group_one
    return gravity[one] - phi[one] @ target


def arm(n: int, seed: int = 0):
    """``(analyzer, q, v_plan, tau)`` for the n-joint arm pushing a box."""
    rng = np.random.default_rng(seed)
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0.0, 0.0, -9.81]), np.zeros(3))
    _free_body(model, "box", 1.0, (0.4, 0.3, 0.2), (0.2, 0.0, 0.1))
    names = _chain(model, "arm", n, np.array([-0.6, 0.0, 0.05]))
    floor = dict(face_body="universe", face_normal=(0, 0, 1), face_point=(0, 0, 0))
    fence = dict(face_body="universe", face_normal=(0, -1, 0), face_point=(0, 0.15, 0))
    contacts = [
        VertexFaceContact("floor_left", "box", (0.0, 0.0, 0.0), mode="sliding", mu=0.3, **floor),
        VertexFaceContact("floor_front", "box", (0.4, -0.15, 0.0), mode="sliding", mu=0.3, **floor),
        VertexFaceContact("floor_back", "box", (0.4, 0.15, 0.0), mode="sliding", mu=0.3, **floor),
        VertexFaceContact("fence_left", "box", (0.0, 0.15, 0.1), mode="sliding", mu=0.2, **fence),
        VertexFaceContact("fence_right", "box", (0.4, 0.15, 0.1), mode="sliding", mu=0.2, **fence),
        Contact("arm_tip", "arm_tip", "box", (0.5, -0.05, 0.05), (1.0, 0.0, 0.0), "sliding", 0.5),
    ]
    analyzer = JamAnalyzer(model, contacts, {name: "position" for name in names})
    q = np.concatenate([[0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0], rng.uniform(-1.0, 1.0, n)])
    v = rng.choice([-1.0, 1.0], n) * rng.uniform(0.3, 1.0, n)
    tau = _balanced(analyzer, q, v, np.ones(6))
    return analyzer, q, v, tau


def hand(k: int, seed: int = 0):
    """``(analyzer, q, v_plan, tau)`` for an object held by k ≥ 4 fingertips.

    Finger 0 rolls, fingers 1–3 slide (all position-controlled: these fix the
    object, 6 rows), fingers 4… slide with an effort-controlled middle joint.
    """
    rng = np.random.default_rng(seed)
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0.0, 0.0, -9.81]), np.zeros(3))
    _free_body(model, "ball", 0.2, (0.06, 0.06, 0.06), (0.0, 0.0, 0.0))
    roles, contacts, target = {}, [], []
    for f in range(k):
        angle = 2 * np.pi * f / k
        direction = np.array([np.cos(angle), np.sin(angle), 0.3 * rng.uniform(-1, 1)])
        direction /= np.linalg.norm(direction)
        names = _chain(model, f"finger{f}", 3, 0.25 * direction - np.array([0.0, 0.0, 0.1]), link=0.06)
        rolling = f == 0
        for i, name in enumerate(names):
            roles[name] = "effort" if (f >= 4 and i == 1) else "position"
        mode = "rolling" if rolling else "sliding"
        offset = 0.01 * np.cross(direction, rng.normal(size=3))  # so normals miss the centre
        contacts.append(Contact(f"tip{f}", f"finger{f}_tip", "ball", 0.03 * direction + offset, -direction, mode, 0.8))
        target += [1.0, 0.0, 0.0] if rolling else [1.0]
    analyzer = JamAnalyzer(model, contacts, roles)
    q = np.concatenate([[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0], rng.uniform(-1.0, 1.0, model.nq - 7)])
    n_two = len(analyzer.position_labels)
    v = rng.choice([-1.0, 1.0], n_two) * rng.uniform(0.3, 1.0, n_two)
    tau = _balanced(analyzer, q, v, np.array(target))
    return analyzer, q, v, tau
