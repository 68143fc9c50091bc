"""MuJoCo benchmark: where does the block-in-palm push of the paper's §4.1 stall?

The system (planar, world xy plane, gravity -y with g = 1, SI-like units):

* palm: the fixed half-space y <= 0 (a MuJoCo plane whose normal is +y);
* block: 2 m wide (beta) by 1 m high (alpha), mass 1 kg, its bottom-left corner starting at
  (x0, 0); on a free joint ("free", stays in the plane by symmetry) or on slide-x, slide-y
  and hinge-z joints ("planar");
* finger: a thin stick on a hinge about z through the world origin, position-servoed to
  rotate clockwise. Its clockwise-side face is the line through the origin at angle theta,
  so it touches the block's top-left corner (x, 1) at theta = atan2(1, x), a distance
  gamma = sqrt(x^2 + 1) along the stick. The stick's mass sits on the hinge axis (no
  gravity torque: the paper's g_man = 0); it keeps a rotor inertia (MuJoCo ``armature``,
  ``finger_inertia``) so the servo and the contact solver stay well conditioned.

Contact geometry (``Settings.contacts``):

* "boxes": what one would naturally write in MuJoCo: box block on a plane (box-plane
  contact, 2 points per bottom corner along z) and box stick (box-box, 2 points along the
  block's top-left edge);
* "points": the paper's model of point contacts: spheres of radius CORNER_RADIUS (1 mm)
  inscribed in the block's corners, one at the top-left corner in the mid-plane z = 0
  (the finger contact) and two at each bottom corner, at the front and back faces (in the
  xy projection these are the paper's two palm contacts; the pair keeps a free block from
  tipping sideways). The rounding moves the rigid-body jam to x = 3/4 - CORNER_RADIUS/2.

Only explicit contact pairs (palm-block, stick-block) exist; the stick never meets the palm.

Rigid-body quasistatics (the paper, eqs. 20-21): the finger torque
tau(x) = (x^2 + 1) / (3/2 - 2x) N m (mg = 1) goes to infinity as x -> 3/4: the system jams.

Drive: a MuJoCo ``position`` actuator (a PD servo: torque kp (theta_cmd - theta) - kv
dtheta/dt, clamped to +-``torque_limit``), its set-point updated every step along the plan
theta_cmd(t): hold for ``settle_time``, accelerate smoothly over ``ramp_time``, then rotate
clockwise at ``finger_speed``. No kinematic driving: the finger is a dynamic body.

Stall rule (:func:`stall_verdict`), checked every ``sample_period`` once the ramp is over:

* "tracking": the finger lags its set-point by more than ``max_tracking_error`` rad, i.e.
  the servo torque needed exceeds about kp * max_tracking_error; or
* "speed": over the last ``stall_window`` rad of commanded rotation the block's average
  x-speed is below ``stall_speed_fraction`` of the rigid-body kinematic speed
  d(cot theta)/dt = finger_speed (1 + x^2).

The stall position is the bottom-left corner's x when the rule fires. A rigid-body system
under the same rule would fire the tracking rule at :func:`rigid_stall_x` (about 0.746 for
the defaults), just before 3/4.

Run ``python benchmarks/mujoco_block_in_palm.py [--json]`` for the sensitivity table
(needs ``pip install mujoco``, a benchmark-only dependency; measured with MuJoCo 4.0.1).
Findings: benchmarks/MUJOCO.md.
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import json
import math
import time
from dataclasses import dataclass, replace
from typing import Literal

import mujoco
import numpy as np

X_JAM = 0.75  # m: rigid-body jamming position of the bottom-left corner for mu = 0.5
BLOCK_WIDTH = 2.0  # m (beta)
BLOCK_HEIGHT = 1.0  # m (alpha)
BLOCK_MASS = 1.0  # kg
GRAVITY = 1.0  # m/s^2
STICK_LENGTH = 3.0  # m: enough for gamma = sqrt(5) at x = 2
STICK_HALF_THICKNESS = 0.01  # m
DEPTH_HALF = 0.5  # m: half-extent of block and stick along z
CORNER_RADIUS = 1.0e-3  # m: sphere radius of the "points" contact geometry
TORQUE_CHECK_START = 0.5  # m: the torque-fidelity check starts here (see torque_check_range)

Cone = Literal["pyramidal", "elliptic"]
Solver = Literal["Newton", "CG", "PGS"]
Integrator = Literal["Euler", "implicitfast", "implicit", "RK4"]
BlockJoint = Literal["planar", "free"]
Contacts = Literal["boxes", "points"]


@dataclass(frozen=True)
class Settings:
    """Everything that decides one push. Lengths m, times s, angles rad, torques N m.

    The defaults are MuJoCo's own option/contact defaults (``solref``/``solimp``/
    ``solreffriction`` of None leave MuJoCo's values: (0.02, 1), (0.9, 0.95, 0.001, 0.5, 2)
    and "same as solref"); otherwise the values are set on both contact pairs.
    ``solreffriction`` only acts on elliptic cones.
    """

    mu: float = 0.5
    contacts: Contacts = "boxes"
    block_joint: BlockJoint = "free"
    x0: float = 0.3
    x_end: float = 2.0
    cone: Cone = "pyramidal"
    solver: Solver = "Newton"
    integrator: Integrator = "Euler"
    impratio: float = 1.0
    solref: tuple[float, float] | None = None
    solimp: tuple[float, float, float, float, float] | None = None
    solreffriction: tuple[float, float] | None = None
    timestep: float = 0.002
    noslip_iterations: int = 0
    iterations: int = 100
    finger_speed: float = 0.02  # rad/s, clockwise
    servo_kp: float = 1.0e4  # N m / rad
    servo_kv: float = 200.0  # N m s / rad (critical damping for finger_inertia = 1)
    torque_limit: float = 1.0e3  # N m
    finger_inertia: float = 1.0  # kg m^2, rotor inertia about the hinge
    settle_time: float = 0.5  # s: finger held still while the block settles
    ramp_time: float = 0.5  # s: smooth acceleration to finger_speed
    stall_window: float = 0.02  # rad of commanded finger rotation
    stall_speed_fraction: float = 0.2
    max_tracking_error: float = 0.02  # rad
    sample_period: float = 0.002  # s between stall checks


@dataclass(frozen=True)
class StallResult:
    """Outcome of one push. ``x_stall`` (m) is None when the block did not stall.

    ``reason``: "tracking" or "speed" (the stall rules), "reached_end", "timeout" or
    "diverged". ``x_final``: corner x (m) at the end. ``max_torque``: largest |servo torque|
    (N m). ``max_penetration``: deepest finger-block overlap seen (m). ``torque_ratio``:
    mean simulated over mean rigid-body torque (:func:`rigid_torque`) for samples with x in
    :func:`torque_check_range` (1 is faithful; NaN if never sampled there or mu = 0).
    """

    x_stall: float | None
    reason: str
    x_final: float
    sim_time: float  # s
    wall_time: float  # s, time.perf_counter from model build to verdict
    steps: int
    max_torque: float
    max_penetration: float
    torque_ratio: float
    settings: Settings


MUJOCO_DEFAULTS = Settings()
"""MuJoCo's defaults: box geometry on a free joint, pyramidal cone, Newton, Euler, dt 2 ms,
impratio 1, default solref/solimp, no noslip. Only geometry, mass, friction, the servo, the
plan and the stall rule are set."""

FAITHFUL = Settings(
    contacts="points",
    cone="elliptic",
    solver="Newton",
    integrator="implicitfast",
    impratio=100.0,
    solref=(0.002, 1.0),
    solimp=(0.99, 0.999, 0.001, 0.5, 2.0),
    solreffriction=(1.0, 1.0),
    timestep=1.0e-4,
    noslip_iterations=50,
)
"""The most rigid-body-faithful settings found; see benchmarks/MUJOCO.md for why each."""


def rigid_jam_x(mu: float) -> float:
    """Corner x (m) where the rigid-body system jams: det Q_I = 0 (paper eq. 15).

    Closed form (1 - mu^2) / (2 mu), i.e. finger angle 2 atan(mu): 3/4 for mu = 1/2;
    infinite (no jam) for mu <= 0.
    """
    return (1.0 - mu * mu) / (2.0 * mu) if mu > 0.0 else math.inf


def rigid_solution(x: float, mu: float = 0.5) -> tuple[np.ndarray, float]:
    """Rigid-body quasistatic contact intensities and finger torque at corner x (m).

    Solves Q_I c = (0, m g, (x + beta/2) m g) with the paper's eq. (15) (mg = 1): c holds
    the left-palm, right-palm and finger intensities (N); the torque magnitude (N m) is
    gamma * c_finger. For mu = 1/2 this is (x^2 + 1) / (3/2 - 2x) (eq. 20).
    """
    theta, gamma = math.atan2(BLOCK_HEIGHT, x), math.hypot(x, BLOCK_HEIGHT)
    sin, cos = math.sin(theta), math.cos(theta)
    q = np.array(
        [
            [-mu, -mu, sin - mu * cos],
            [1.0, 1.0, -cos - mu * sin],
            [x, x + BLOCK_WIDTH, -gamma],
        ]
    )
    load = np.array([0.0, BLOCK_MASS * GRAVITY, (x + BLOCK_WIDTH / 2) * BLOCK_MASS * GRAVITY])
    c = np.linalg.solve(q, load)
    return c, float(gamma * c[2])


def rigid_torque(x: float, mu: float = 0.5) -> float:
    """Rigid-body quasistatic finger torque magnitude (N m) at corner x (m); x < jam."""
    return rigid_solution(x, mu)[1]


def torque_check_range(mu: float) -> tuple[float, float]:
    """x range (m) of the torque-fidelity check: from 0.5 to 0.05 before the jam."""
    return TORQUE_CHECK_START, min(rigid_jam_x(mu) - 0.05, 1.5)


def rigid_stall_x(s: Settings) -> float:
    """Corner x (m) where a rigid-body system would fire the tracking rule of settings s.

    In steady rotation the servo lag is (tau + kv * speed) / kp, so the rule fires when
    rigid_torque(x) = kp * max_tracking_error - kv * finger_speed (solved by bisection).
    Returns the jam position for an unlimited lag, x_end if no jam comes before x_end.
    """
    target = s.servo_kp * s.max_tracking_error - s.servo_kv * s.finger_speed
    lo, hi = s.x0, min(rigid_jam_x(s.mu), s.x_end)
    if hi >= s.x_end and rigid_torque(hi, s.mu) < target:
        return s.x_end
    if not math.isfinite(target):
        return hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if rigid_torque(mid, s.mu) < target else (lo, mid)
    return 0.5 * (lo + hi)


def corner_radius(s: Settings) -> float:
    """Radius (m) of the block's contact corners: CORNER_RADIUS for "points", else 0."""
    return CORNER_RADIUS if s.contacts == "points" else 0.0


def finger_angle(x: float, radius: float = 0.0) -> float:
    """Finger angle (rad from +x) whose face touches the block's top-left corner when the
    bottom-left corner is at x (m). With radius > 0 (m) the face is tangent to the circle
    of that radius inscribed in the corner; radius = 0 gives atan2(1, x)."""
    a, b = x + radius, BLOCK_HEIGHT - radius
    return math.atan2(b, a) + math.asin(radius / math.hypot(a, b))


def _pair_attrs(s: Settings) -> str:
    """MJCF attributes of every contact pair: friction and optional solver parameters."""
    attrs = f'condim="3" friction="{s.mu} {s.mu} 0 0 0"'
    if s.solref is not None:
        attrs += ' solref="{} {}"'.format(*s.solref)
    if s.solreffriction is not None:
        attrs += ' solreffriction="{} {}"'.format(*s.solreffriction)
    if s.solimp is not None:
        attrs += ' solimp="{}"'.format(" ".join(str(v) for v in s.solimp))
    return attrs


def _block_joints(s: Settings) -> str:
    """MJCF joints of the block: slide-x, slide-y and hinge-z, or one free joint."""
    if s.block_joint == "free":
        return '<freejoint name="block"/>'
    return (
        '<joint name="block_x" type="slide" axis="1 0 0"/>'
        '<joint name="block_y" type="slide" axis="0 1 0"/>'
        '<joint name="block_rz" type="hinge" axis="0 0 1"/>'
    )


def _corner_spheres() -> dict[str, tuple[float, float, float]]:
    """Names and block-frame centres (m) of the "points" contact spheres: two per bottom
    corner, at z = +-(DEPTH_HALF - r) like the two ends of the box's edge (so a free block
    cannot tip sideways), and one at the top-left corner in the mid-plane z = 0."""
    r, w, h = CORNER_RADIUS, BLOCK_WIDTH / 2, BLOCK_HEIGHT / 2
    z = DEPTH_HALF - r
    return {
        "top_left": (-w + r, h - r, 0.0),
        "bottom_left_front": (-w + r, -h + r, z),
        "bottom_left_back": (-w + r, -h + r, -z),
        "bottom_right_front": (w - r, -h + r, z),
        "bottom_right_back": (w - r, -h + r, -z),
    }


def _corner_geoms(s: Settings) -> str:
    """MJCF of the massless contact spheres inscribed in the block's corners ("points")."""
    if s.contacts != "points":
        return ""
    return "\n      ".join(
        f'<geom name="{name}" type="sphere" size="{CORNER_RADIUS}" pos="{x} {y} {z}"'
        ' mass="0" contype="0" conaffinity="0"/>'
        for name, (x, y, z) in _corner_spheres().items()
    )


def _finger_geom(s: Settings) -> str:
    """Name of the block geom the finger touches."""
    return "top_left" if s.contacts == "points" else "block"


def _pairs(s: Settings) -> str:
    """The explicit contact pairs (the only contacts in the model)."""
    if s.contacts == "points":
        pairs = [("stick", "top_left")]
        pairs += [("palm", name) for name in _corner_spheres() if name.startswith("bottom")]
    else:
        pairs = [("palm", "block"), ("stick", "block")]
    attrs = _pair_attrs(s)
    return "\n    ".join(f'<pair geom1="{a}" geom2="{b}" {attrs}/>' for a, b in pairs)


def _mjcf(s: Settings) -> str:
    """The MJCF text of the scene for settings s."""
    off = 'contype="0" conaffinity="0"'
    h = STICK_HALF_THICKNESS
    cx, cy = s.x0 + BLOCK_WIDTH / 2, BLOCK_HEIGHT / 2
    return f"""
<mujoco model="block_in_palm">
  <option timestep="{s.timestep}" gravity="0 {-GRAVITY} 0" cone="{s.cone}"
          solver="{s.solver}" integrator="{s.integrator}" impratio="{s.impratio}"
          iterations="{s.iterations}" noslip_iterations="{s.noslip_iterations}"/>
  <worldbody>
    <geom name="palm" type="plane" size="10 10 0.1" zaxis="0 1 0" {off}/>
    <body name="block" pos="{cx} {cy} 0">
      {_block_joints(s)}
      <geom name="block" type="box" size="{BLOCK_WIDTH / 2} {BLOCK_HEIGHT / 2} {DEPTH_HALF}"
            mass="{BLOCK_MASS}" {off}/>
      {_corner_geoms(s)}
    </body>
    <body name="finger">
      <joint name="finger" type="hinge" axis="0 0 1" armature="{s.finger_inertia}"/>
      <inertial pos="0 0 0" mass="1e-6" diaginertia="1e-9 1e-9 1e-9"/>
      <geom name="stick" type="box" size="{STICK_LENGTH / 2} {h} {DEPTH_HALF}"
            pos="{STICK_LENGTH / 2} {h} 0" {off}/>
    </body>
  </worldbody>
  <contact>
    {_pairs(s)}
  </contact>
  <actuator>
    <position name="servo" joint="finger" kp="{s.servo_kp}" kv="{s.servo_kv}"
              forcerange="{-s.torque_limit} {s.torque_limit}"/>
  </actuator>
</mujoco>
"""


def build_model(settings: Settings) -> mujoco.MjModel:
    """Compile the block-in-palm scene. The stick's clockwise face (its local y = 0 plane)
    contains the hinge axis, so at angle theta the face is the line through the origin."""
    return mujoco.MjModel.from_xml_string(_mjcf(settings))


def _reset(model: mujoco.MjModel, s: Settings) -> mujoco.MjData:
    """Data at the start pose: block at rest on the palm, finger touching its corner."""
    data = mujoco.MjData(model)
    theta0 = finger_angle(s.x0, corner_radius(s))
    data.qpos[model.joint("finger").qposadr[0]] = theta0
    data.ctrl[0] = theta0
    mujoco.mj_forward(model, data)
    return data


def command(t: float, s: Settings) -> float:
    """Planned finger angle (rad) at time t (s): hold, smooth ramp, constant speed."""
    theta0 = finger_angle(s.x0, corner_radius(s))
    u = t - s.settle_time
    if u <= 0.0:
        return theta0
    if u < s.ramp_time:
        return theta0 - s.finger_speed * u * u / (2.0 * s.ramp_time)
    return theta0 - s.finger_speed * (u - s.ramp_time / 2.0)


def block_corner_x(model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """World x (m) of the block's bottom-left corner."""
    b = model.body("block").id
    r = data.xmat[b]
    return float(data.xpos[b, 0] - r[0] * BLOCK_WIDTH / 2 - r[1] * BLOCK_HEIGHT / 2)


def finger_penetration(model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """Deepest finger-block overlap (m, >= 0) among the current contacts."""
    stick = model.geom("stick").id
    depth = 0.0
    for con in data.contact[: data.ncon]:
        if stick in (con.geom1, con.geom2):
            depth = max(depth, -float(con.dist))
    return depth


def stall_verdict(
    history: collections.deque[tuple[float, float]], lag: float, s: Settings
) -> str | None:
    """The stall rule: "tracking", "speed" or None (no stall yet).

    history: (t s, corner x m) samples, oldest first, spanning about one stall window;
    lag: finger angle minus set-point (rad, > 0 when the finger lags its clockwise plan).
    """
    if lag > s.max_tracking_error:
        return "tracking"
    (t_old, x_old), (t_new, x_new) = history[0], history[-1]
    if t_new - t_old < s.stall_window / s.finger_speed:
        return None
    nominal = s.finger_speed * (1.0 + x_new * x_new)
    if (x_new - x_old) / (t_new - t_old) < s.stall_speed_fraction * nominal:
        return "speed"
    return None


def _diverged(data: mujoco.MjData, x: float) -> bool:
    """True if the state is not finite or MuJoCo flagged bad accelerations (and reset)."""
    return not math.isfinite(x) or data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0


@dataclass
class _Monitor:
    """Running record of one push: the stall-rule history and the diagnostics."""

    s: Settings
    history: collections.deque[tuple[float, float]] = dataclasses.field(
        default_factory=collections.deque
    )
    torque_sums: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(2))
    max_torque: float = 0.0
    max_penetration: float = 0.0

    def record(self, model: mujoco.MjModel, data: mujoco.MjData, x: float) -> None:
        """Update the diagnostics from the current state (corner x in m)."""
        torque = -float(data.actuator_force[0])
        self.max_torque = max(self.max_torque, abs(torque))
        self.max_penetration = max(self.max_penetration, finger_penetration(model, data))
        if self.s.mu > 0.0:
            lo, hi = torque_check_range(self.s.mu)
            if lo <= x <= hi:
                self.torque_sums += (torque, rigid_torque(x, self.s.mu))

    def verdict(self, t: float, x: float, lag: float) -> str | None:
        """Append the sample (t s, x m), trim the history to one window, apply the rule."""
        self.history.append((t, x))
        window = self.s.stall_window / self.s.finger_speed
        while len(self.history) > 1 and self.history[1][0] <= t - window:
            self.history.popleft()
        return stall_verdict(self.history, lag, self.s)

    def torque_ratio(self) -> float:
        """Mean simulated over mean rigid-body torque in the check range (NaN if empty)."""
        sim, rigid = self.torque_sums
        return float(sim / rigid) if rigid else math.nan


def _run(model: mujoco.MjModel, data: mujoco.MjData, monitor: _Monitor) -> tuple[str, float]:
    """Step until a verdict; returns (reason, corner x in m at the verdict)."""
    s = monitor.s
    q_finger = model.joint("finger").qposadr[0]
    t_check = s.settle_time + s.ramp_time
    t_max = t_check + 1.5 * (finger_angle(s.x0) - finger_angle(s.x_end)) / s.finger_speed
    check_every = max(1, round(s.sample_period / s.timestep))
    x = s.x0
    while data.time < t_max:
        for _ in range(check_every):
            data.ctrl[0] = command(data.time + s.timestep, s)
            mujoco.mj_step(model, data)
        x = block_corner_x(model, data)
        monitor.record(model, data, x)
        if _diverged(data, x):
            return "diverged", x
        if x >= s.x_end:
            return "reached_end", x
        if data.time >= t_check:
            lag = float(data.qpos[q_finger] - data.ctrl[0])
            verdict = monitor.verdict(float(data.time), x, lag)
            if verdict is not None:
                return verdict, x
    return "timeout", x


def simulate(settings: Settings) -> StallResult:
    """Push the block from x0 and report where (if anywhere before x_end) it stalls."""
    start = time.perf_counter()
    model = build_model(settings)
    data = _reset(model, settings)
    monitor = _Monitor(settings)
    reason, x = _run(model, data, monitor)
    return StallResult(
        x_stall=x if reason in ("tracking", "speed") else None,
        reason=reason,
        x_final=x,
        sim_time=float(data.time),
        wall_time=time.perf_counter() - start,
        steps=round(data.time / settings.timestep),
        max_torque=monitor.max_torque,
        max_penetration=monitor.max_penetration,
        torque_ratio=monitor.torque_ratio(),
        settings=settings,
    )


def check_geometry(
    settings: Settings = FAITHFUL, nudge: float = 1.0e-6, settle: float = 0.1
) -> dict[str, float]:
    """Start-pose checks (lengths m).

    ``finger_block_distance``: signed distance between the stick and the block geom it
    should touch; ``witness_to_top_left``: distance of the nearest block point from the
    block's top-left corner (x0, 1) (about CORNER_RADIUS for "points"); then, with the
    finger turned ``nudge`` rad clockwise into the block: ``nudged_finger_contacts``,
    ``nudged_depth`` (about gamma * nudge) and ``nudged_contact_x`` / ``_y``; finally,
    after ``settle`` s of simulation with the finger held: ``settled_palm_contacts`` and
    ``settled_sink`` (how far the block sank into the palm, m).
    """
    model = build_model(settings)
    data = _reset(model, settings)
    stick = model.geom("stick").id
    target = model.geom(_finger_geom(settings)).id
    palm = model.geom("palm").id
    fromto = np.zeros(6)
    dist = mujoco.mj_geomDistance(model, data, stick, target, 1.0, fromto)
    corner = np.array([settings.x0, BLOCK_HEIGHT])
    data.qpos[model.joint("finger").qposadr[0]] -= nudge
    mujoco.mj_forward(model, data)
    finger = [c for c in data.contact[: data.ncon] if stick in (c.geom1, c.geom2)]
    settled = _reset(model, settings)
    mujoco.mj_step(model, settled, nstep=max(1, round(settle / settings.timestep)))
    n_palm = sum(1 for c in settled.contact[: settled.ncon] if palm in (c.geom1, c.geom2))
    b = model.body("block").id
    return {
        "finger_block_distance": float(dist),
        "witness_to_top_left": float(np.linalg.norm(fromto[3:5] - corner)),
        "nudged_finger_contacts": float(len(finger)),
        "nudged_depth": float(-min((c.dist for c in finger), default=math.nan)),
        "nudged_contact_x": float(finger[0].pos[0]) if finger else math.nan,
        "nudged_contact_y": float(finger[0].pos[1]) if finger else math.nan,
        "settled_palm_contacts": float(n_palm),
        "settled_sink": float(BLOCK_HEIGHT / 2 - settled.xpos[b, 1]),
    }


def variants() -> list[tuple[str, Settings]]:
    """The sensitivity grid: MuJoCo defaults, faithful, one-setting changes from faithful,
    other friction coefficients, and the frictionless check (run at 0.1 rad/s to save
    time: with mu = 0 nothing jams and the block must slide on to x_end)."""
    f = FAITHFUL
    return [
        ("mujoco defaults", MUJOCO_DEFAULTS),
        ("mujoco defaults, point contacts", replace(MUJOCO_DEFAULTS, contacts="points")),
        ("faithful", f),
        ("faithful, pyramidal cone", replace(f, cone="pyramidal")),
        ("faithful, impratio 1", replace(f, impratio=1.0)),
        ("faithful, solref default (0.02 s)", replace(f, solref=None)),
        ("faithful, solimp default", replace(f, solimp=None)),
        ("faithful, solreffriction default", replace(f, solreffriction=None)),
        ("faithful, solreffriction 2 s", replace(f, solreffriction=(2.0, 1.0))),
        ("faithful, timestep 1 ms", replace(f, timestep=1.0e-3)),
        ("faithful, noslip 0", replace(f, noslip_iterations=0)),
        ("faithful, box contacts", replace(f, contacts="boxes")),
        ("faithful, planar joints", replace(f, block_joint="planar")),
        ("faithful, finger speed 0.1 rad/s", replace(f, finger_speed=0.1)),
        ("faithful, speed rule only", replace(f, max_tracking_error=math.inf)),
        ("faithful, mu 0.45", replace(f, mu=0.45)),
        ("faithful, mu 0.55", replace(f, mu=0.55)),
        ("faithful, mu 0 (at 0.1 rad/s)", replace(f, mu=0.0, finger_speed=0.1)),
    ]


def sensitivity() -> list[tuple[str, float | None, float]]:
    """Run the grid; rows are (label, x_stall m or None, wall-clock seconds)."""
    return [(label, r.x_stall, r.wall_time) for label, r in _run_grid()]


def _run_grid() -> list[tuple[str, StallResult]]:
    """Simulate every variant, in order."""
    return [(label, simulate(s)) for label, s in variants()]


def _format_row(label: str, r: StallResult) -> str:
    """One line of the printed table."""
    stall = "no stall" if r.x_stall is None else f"{r.x_stall:.4f}"
    err = "" if r.x_stall is None else f"{abs(r.x_stall - X_JAM):.4f}"
    return (
        f"{label:36s} {stall:>9s} {err:>7s} {r.wall_time:7.2f}  {r.reason:11s}"
        f" {rigid_jam_x(r.settings.mu):7.4f} {rigid_stall_x(r.settings):7.4f}"
        f" {r.torque_ratio:6.3f} {r.max_torque:8.1f}"
    )


def _print_table(geometry: dict[str, float], results: list[tuple[str, StallResult]]) -> None:
    """Human-readable report."""
    print(f"MuJoCo {mujoco.__version__}; rigid-body jam at x = {X_JAM};"
          f" rigid system would fire the faithful tracking rule at"
          f" x = {rigid_stall_x(FAITHFUL):.4f}")
    print("start-pose check (faithful):",
          ", ".join(f"{k}={v:.3g}" for k, v in geometry.items()))
    print(f"{'setting':36s} {'x_stall':>9s} {'|-0.75|':>7s} {'wall s':>7s}  {'reason':11s}"
          f" {'jam(mu)':>7s} {'rig.rule':>7s} {'tau/rig':>6s} {'max|tau|':>8s}")
    for label, r in results:
        print(_format_row(label, r))


def _finite_or_none(value: object) -> object:
    """JSON-safe copy: non-finite floats become None, containers are copied recursively."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite_or_none(v) for v in value]
    return value


def main(argv: list[str] | None = None) -> None:
    """Print the start-pose check and the sensitivity table (or JSON with --json)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = parser.parse_args(argv)
    geometry = check_geometry()
    results = _run_grid()
    if not args.json:
        _print_table(geometry, results)
        return
    rows = [
        {"label": label, "rigid_jam_x": rigid_jam_x(r.settings.mu),
         "rigid_stall_x": rigid_stall_x(r.settings), **dataclasses.asdict(r)}
        for label, r in results
    ]
    out = {"mujoco_version": mujoco.__version__, "x_jam": X_JAM,
           "geometry": geometry, "rows": rows}
    print(json.dumps(_finite_or_none(out), indent=2, allow_nan=False))


if __name__ == "__main__":
    main()
