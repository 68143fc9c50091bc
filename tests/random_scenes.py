"""Random multi-body scenes built in code, for the adversarial tests.

A scene is a Pinocchio model with 0–2 workpieces (free-flyer in 3D, planar
joint in the xy plane) and a small manipulator tree of revolute and
prismatic joints, explicit :class:`jampin.Contact` points between random
pairs of bodies, random modes and friction, and roles with the right counts
(passive + effort coordinates = contact constraint rows). Every random draw
comes from one ``numpy`` generator, so a seed reproduces a scene.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from jampin import Contact, JamAnalyzer, JamResult, Tolerances

PLANAR_ARM_JOINTS = ("RZ", "PX", "PY")
SPATIAL_ARM_JOINTS = ("RX", "RY", "RZ", "PX", "PY", "PZ", "R*", "P*")


@dataclass(frozen=True)
class RandomScene:
    """A random scene and the inputs of one analysis."""

    model: pin.Model
    contacts: tuple[Contact, ...]
    roles: dict[str, str]
    planar: bool
    q: np.ndarray
    v_plan: dict[str, float]
    seed: int
    bodies: tuple[str, ...]

    def analyzer(self, tolerances: Tolerances = Tolerances()) -> JamAnalyzer:
        return JamAnalyzer(
            self.model, list(self.contacts), self.roles, plane="xy" if self.planar else None,
            tolerances=tolerances,
        )

    def describe(self) -> str:
        return (
            f"seed={self.seed} planar={self.planar} roles={self.roles} "
            f"contacts={[(c.name, c.body_a, c.body_b, c.mode, round(c.mu, 4)) for c in self.contacts]}"
        )


def _unit(rng: np.random.Generator, planar: bool) -> np.ndarray:
    vector = rng.normal(size=3)
    if planar:
        vector[2] = 0.0
    return vector / np.linalg.norm(vector)


def _arm_joint(kind: str, rng: np.random.Generator) -> pin.JointModel:
    if kind == "R*":
        return pin.JointModelRevoluteUnaligned(_unit(rng, False))
    if kind == "P*":
        return pin.JointModelPrismaticUnaligned(_unit(rng, False))
    return getattr(pin, f"JointModel{kind}")()


def _placement(rng: np.random.Generator, planar: bool) -> pin.SE3:
    translation = rng.uniform(-0.5, 0.5, size=3)
    if planar:
        translation[2] = 0.0
        angle = rng.uniform(-np.pi, np.pi)
        rotation = pin.utils.rotate("z", angle)
    else:
        rotation = pin.Quaternion(*_quaternion(rng)).toRotationMatrix()
    return pin.SE3(rotation, translation)


def _quaternion(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)  # w, x, y, z for pin.Quaternion(w, x, y, z)


def _add_body(model: pin.Model, joint: int, name: str, rng: np.random.Generator, mass_scale: float) -> None:
    mass = mass_scale * 10.0 ** rng.uniform(-1, 1)
    inertia = pin.Inertia.FromBox(mass, *rng.uniform(0.1, 1.0, size=3))
    model.appendBodyToJoint(joint, inertia, pin.SE3(np.eye(3), rng.uniform(-0.3, 0.3, size=3)))
    frame = model.addJointFrame(joint)
    model.addBodyFrame(name, joint, pin.SE3.Identity(), frame)


def random_scene(
    seed: int,
    planar: bool,
    n_work: int,
    n_arm: int,
    n_effort: int,
    n_rolling: int,
    length_scale: float = 1.0,
    mass_scale: float = 1.0,
) -> RandomScene | None:
    """Build a random scene; None if the counts cannot work (e.g. too many rolling rows).

    Args:
        seed: seed of every random draw.
        planar: build in the xy plane (planar workpieces, RZ/PX/PY arm joints).
        n_work: number of workpieces (0–2).
        n_arm: number of manipulator joints (≥ 1).
        n_effort: how many of them are effort-controlled (< n_arm).
        n_rolling: number of rolling contacts; the rest of the rows are sliding contacts.
        length_scale: scale of every length [m].
        mass_scale: scale of every mass [kg].
    """
    rng = np.random.default_rng(seed)
    dof = 3 if planar else 6
    rows_rolling = 2 if planar else 3
    free = dof * n_work + n_effort
    n_sliding = free - rows_rolling * n_rolling
    if n_sliding < 0 or n_effort >= n_arm or free == 0:
        return None
    model = pin.Model()
    model.gravity = pin.Motion(
        np.array([0.0, -9.81, 0.0]) if planar else 9.81 * _unit(rng, False), np.zeros(3)
    )
    bodies = []
    work_joints = []
    for w in range(n_work):
        joint_model = pin.JointModelPlanar() if planar else pin.JointModelFreeFlyer()
        j = model.addJoint(0, joint_model, pin.SE3.Identity(), f"work{w}_joint")
        _add_body(model, j, f"work{w}", rng, mass_scale)
        work_joints.append(j)
        bodies.append(f"work{w}")
    arm_names = []
    for a in range(n_arm):
        parent = 0 if a == 0 or rng.random() < 0.3 else model.getJointId(arm_names[int(rng.integers(len(arm_names)))])
        kind = str(rng.choice(PLANAR_ARM_JOINTS if planar else SPATIAL_ARM_JOINTS))
        placement = _placement(rng, planar)
        placement.translation = placement.translation * length_scale
        j = model.addJoint(parent, _arm_joint(kind, rng), placement, f"arm{a}")
        _add_body(model, j, f"link{a}", rng, mass_scale)
        arm_names.append(f"arm{a}")
        bodies.append(f"link{a}")
    # scale inertias' lever arms with the lengths
    for j in range(1, model.njoints):
        inertia = model.inertias[j]
        model.inertias[j] = pin.Inertia(inertia.mass, inertia.lever * length_scale, inertia.inertia * length_scale**2)
    effort = set(rng.choice(arm_names, size=n_effort, replace=False).tolist()) if n_effort else set()
    roles = {name: ("effort" if name in effort else "position") for name in arm_names}
    modes = ["rolling"] * n_rolling + ["sliding"] * n_sliding
    rng.shuffle(modes)
    contacts = []
    for k, mode in enumerate(modes):
        if n_work and rng.random() < 0.85:
            body_b = f"work{int(rng.integers(n_work))}"
        else:
            body_b = f"link{int(rng.integers(n_arm))}"
        others = ["universe"] + [b for b in bodies if b != body_b]
        body_a = str(rng.choice(others))
        point = rng.uniform(-1.0, 1.0, size=3) * length_scale
        if planar:
            point[2] = 0.0
        mu = float(rng.choice([0.0, 1e-6, rng.uniform(0.05, 1.5), 10.0 ** rng.uniform(1, 3)], p=[0.05, 0.05, 0.8, 0.1]))
        contacts.append(Contact(f"c{k}", body_a, body_b, point, _unit(rng, planar), mode, mu))
    q = pin.neutral(model)
    for j in range(1, model.njoints):
        joint = model.joints[j]
        idx = joint.idx_q
        if joint.shortname() == "JointModelFreeFlyer":
            q[idx : idx + 3] = rng.uniform(-1, 1, size=3) * length_scale
            w, x, y, z = _quaternion(rng)
            q[idx + 3 : idx + 7] = [x, y, z, w]
        elif joint.shortname() == "JointModelPlanar":
            angle = rng.uniform(-np.pi, np.pi)
            q[idx : idx + 4] = [*(rng.uniform(-1, 1, size=2) * length_scale), np.cos(angle), np.sin(angle)]
        elif "P" in joint.shortname().replace("JointModel", "")[:1]:
            q[idx] = rng.uniform(-1, 1) * length_scale
        else:
            q[idx] = rng.uniform(-np.pi, np.pi)
    position = [n for n in arm_names if roles[n] == "position"]
    speeds = rng.uniform(0.1, 2.0, size=len(position)) * rng.choice([-1.0, 1.0], size=len(position))
    if len(position) > 1:
        speeds[rng.random(len(position)) < 0.2] = 0.0
        if not np.any(speeds):
            speeds[0] = 1.0
    v_plan = {n: float(s) for n, s in zip(position, speeds)}
    return RandomScene(model, tuple(contacts), roles, planar, q, v_plan, seed, tuple(bodies))


def stabilizing_efforts(analyzer: JamAnalyzer, scene: RandomScene, rng: np.random.Generator) -> np.ndarray | None:
    """Efforts τ_I that make every contact intensity strictly admissible, or None.

    Uses only the public API: ``c(τ_I) = c(0) − Φ_I⁻¹ τ_I`` is affine, so n_I + 1
    analyses give ``Φ_I⁻¹``; then τ_I is solved for random target intensities
    (compressive, rolling ones well inside their cones).
    """
    n_one = analyzer.analyze(scene.q, scene.v_plan).intensities
    if n_one is None:
        return None
    base = n_one
    size = len(base)
    inverse = np.empty((size, size))
    for i in range(size):
        unit = np.zeros(size)
        unit[i] = 1.0
        inverse[:, i] = base - analyzer.analyze(scene.q, scene.v_plan, tau=unit).intensities
    target = []
    planar = analyzer.planar
    for mode, mu in zip(analyzer.modes, analyzer.mu):
        normal = rng.uniform(0.5, 2.0)
        if mode.value == "sliding":
            target.append(normal)
            continue
        tangential = rng.normal(size=1 if planar else 2)
        tangential *= 0.5 * mu * normal * rng.random() / max(np.linalg.norm(tangential), 1e-300)
        target += [normal, *tangential]
    try:
        return np.linalg.solve(inverse, base - np.array(target))
    except np.linalg.LinAlgError:
        return None


def analyze_stable(scene: RandomScene, analyzer: JamAnalyzer) -> tuple[JamResult, np.ndarray | None]:
    """Analyse the scene, retrying with stabilizing efforts when condition 3 fails."""
    result = analyzer.analyze(scene.q, scene.v_plan)
    if result.failure is None or result.failure.condition != 3:
        return result, None
    tau = stabilizing_efforts(analyzer, scene, np.random.default_rng(scene.seed + 1))
    if tau is None or not np.all(np.isfinite(tau)):
        return result, None
    return analyzer.analyze(scene.q, scene.v_plan, tau=tau), tau


def random_case(rng: np.random.Generator) -> RandomScene:
    """A random scene with random counts (planar or 3D, 0–2 workpieces, 1–3 arm joints,
    rolling contacts up to what the rows allow) and length and mass units over 5 and 6 decades."""
    planar = bool(rng.integers(2))
    n_work = int(rng.integers(0, (2 if planar else 1) + 1))
    n_arm = int(rng.integers(1, 4))
    n_effort = int(rng.integers(0, n_arm))
    free = (3 if planar else 6) * n_work + n_effort
    if free == 0:
        n_effort, n_arm, free = 1, max(n_arm, 2), 1
    n_rolling = int(rng.integers(0, free // (2 if planar else 3) + 1))
    length = float(rng.choice([1.0, 1.0, 1e-3, 1e2]))
    mass = float(rng.choice([1.0, 1.0, 1e-3, 1e3]))
    scene = random_scene(int(rng.integers(0, 2**31 - 1)), planar, n_work, n_arm, n_effort, n_rolling, length, mass)
    assert scene is not None
    return scene


MATRIX_KINDS = ("gaussian", "rank-deficient", "near-zero-row", "scaled", "signed", "duplicate", "boundary", "integer")


def random_matrix(rng: np.random.Generator) -> tuple[np.ndarray, int, str]:
    """A raw jamming matrix (values, n_y, kind) of one of :data:`MATRIX_KINDS`, up to 6 × 6
    (duplicates up to 12 rows): Gaussian, rank-deficient, with a near-zero row, rows and columns
    scaled over ±150 decades, mostly non-positive z-columns, duplicated and negated rows, built
    to sit 10⁻ᵏ from the boundary of impossibility, or small integers."""
    m, k = int(rng.integers(1, 7)), int(rng.integers(1, 7))
    n_y = int(rng.integers(0, k + 1))
    kind = str(rng.choice(MATRIX_KINDS))
    values = rng.normal(size=(m, k))
    if kind == "rank-deficient":
        rank = int(rng.integers(1, max(1, min(m, k)) + 1))
        values = rng.normal(size=(m, rank)) @ rng.normal(size=(rank, k))
    elif kind == "near-zero-row":
        values[int(rng.integers(m))] *= 10.0 ** -rng.integers(8, 300)
    elif kind == "scaled":
        values *= 10.0 ** rng.integers(-150, 150, size=(m, 1))
        values *= 10.0 ** rng.integers(-8, 8, size=(1, k))
    elif kind == "signed":  # mostly non-positive z-columns: impossible is likely
        values[:, n_y:] = -np.abs(values[:, n_y:]) * (rng.random((m, k - n_y)) < 0.9)
    elif kind == "duplicate":
        values = np.vstack([values, values[: int(rng.integers(1, m + 1))] * -1.0])
    elif kind == "boundary":  # λᵀ values = −ε [0_y; 1_z] for a random λ > 0
        weights = rng.random(m) + 0.1
        epsilon = float(rng.choice([-1, 1])) * 10.0 ** -rng.integers(1, 15)
        target = np.concatenate([np.zeros(n_y), -epsilon * np.ones(k - n_y)])
        values = values - np.outer(weights, weights @ values - target) / (weights @ weights)
    elif kind == "integer":
        values = rng.integers(-2, 3, size=(m, k)).astype(float)
    return values, n_y, kind
