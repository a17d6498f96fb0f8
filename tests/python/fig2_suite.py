"""The paper's Fig. 2 set-up (Katayama & Ohtsuka 2021, Sec. IV) on the KUKA iiwa and the Franka Panda with
random torque, velocity and position limits, starts inside and outside them (issue 11):

    python tests/python/fig2_suite.py --instances 200 [--seed S] [--json out.json]

Each instance is kido.paper.reaching_problem(robot, q̄, v̄, T = 1, N = 50) (costs (28)/(29): Qq = Qv = I,
Qu = 10⁻³ I, u_ref the gravity torque at the paper's q_ref) plus boxes, as kido applies them:
kido.TorqueLimits on u_0..u_{N-1}, kido.VelocityLimits / kido.PositionLimits as running constraints from a first
stage k on (stage by stage when k > 0) and optionally as terminal constraints (v_N, q_N). The discretisation
(README, the paper's (3)-(5); checked on kido's own solutions):

    q_0 = q̄,  v_0 = v̄,  q_{i+1} = q_i ⊕ Δτ v_i,  v_{i+1} = v_i + Δτ a_i,  u_i = RNEA(q_i, v_i, a_i),  Δτ = T/N.

The robots (load_robot): "panda", kido.robots.load("panda") (example-robot-data, fingers locked); "iiwa", which
example-robot-data does not have: iiwa14_urdf() below (IIWA14_JOINTS), the LBR iiwa 14 R820's kinematics and limits from KUKA's data
sheet (link lengths, joint ranges, maximum torques and speeds) with approximate inertial parameters (each link a
uniform cylinder of an estimated mass), or any URDF given by --iiwa-urdf (e.g. pybullet_data's kuka_iiwa, as in
bench/run.sh). q̄ is the paper's (uniform in [-1, 1], clipped into the joint range, here 0.05 rad inside it).

Instances (make_instance: seed → Instance, deterministic through numpy's default_rng(seed)): the robot alternates
(ROBOTS[seed % 2]), the kind is KINDS[(seed // 2) % 8], so that any 16 consecutive seeds cover every kind on
both robots. Each instance is classified by construction (Instance.expected):

- "feasible": a certificate, a trajectory built here that satisfies the dynamics exactly (u_i = RNEA(q_i, v_i,
  a_i) and the forward-Euler states above, recomputed from (q̄, v̄) and a_i) and every bound with a margin of
  CERTIFICATE_MARGIN (so the feasible set has an interior): either staying at rest (v̄ = 0, a_i = 0,
  u_i = g(q̄)), or a rollout of a saturated computed-torque PD law (rollout()): a_des = -ω²(q - q*) - 2ω v, kept
  inside the next stage's velocity box, saturated joint by joint into the torque box (saturated_acceleration),
  integrated by the discretisation above, for a few gains ω and targets q* (certificates()). The certificate
  is checked by check_trajectory() with kido's own RNEA, integrate and difference.
- "infeasible": by construction, proved from the problem's data: q̄ or v̄ outside a box that holds at stage 0
  ((3) fixes q_0 = q̄ and v_0 = v̄; likewise q_1 = q̄ ⊕ Δτ v̄ against a stage-1 position box), or an arm held
  in a small box with too little torque (infeasible_hold: hold_argument() states the inequality and evaluates
  its constants).
- "unknown": neither (no certificate found); such instances carry only the requirement that a converged
  result is valid.

Kinds (KINDS), per robot:
- reach: random subsets of the boxes (torque 0.7: 0.3..1 of the URDF effort limits per joint, 1 time in 4 one
  joint below its gravity torque at q̄; velocity 0.5: 0.3..1 of the URDF limits; position 0.5: the URDF's or
  q̄ ± 0.2..1 within them; from stage 0, terminal 1/2; at least one box), v̄ zero or inside the velocity box
  (up to 0.8 of it), or, without one, zero, uniform [-1, 1] or the paper's uniform [-10, 10]. Feasible when a
  certificate holds.
- rest: v̄ = 0 and every box contains q̄, 0 and g(q̄): the rest certificate.
- moving: v̄ ≠ 0 inside the velocity box (0.3..0.8 of it), torque and position boxes from stage 0: a braking
  rollout certifies it.
- start_outside: q̄ 0.05..0.3 rad outside the URDF position limits on a joint, and/or v̄ the paper's uniform
  [-10, 10] (outside the URDF velocity limits), the boxes only from a stage k in [0.2 N, 0.5 N]: the arm has time
  to come back; a rollout into the boxes certifies it.
- weak_torque: at rest, the shoulder (joint 2, index 1) with 0.75..0.97 of its gravity torque at q̄, the URDF
  position box on every stage: the arm cannot stay, must fall or fold to where it can be held; a rollout
  towards a low-gravity posture may certify it.
- tight_hold: at rest, every joint held within q̄ ± δ (δ 0.01..0.03) and |v| <= v_s (0.02..0.05) on every stage
  and at N, the shoulder's torque box 1.05..1.3 of its largest gravity torque over the box: the rest certificate.
- infeasible_start: a stage-0 bound the start violates: the paper's v̄ (uniform [-10, 10]) against the URDF
  velocity limits, q̄ outside the URDF position limits, or a tighter position box that excludes q̄.
- infeasible_hold: as tight_hold, but the shoulder's torque box 0.1..0.4 of its smallest gravity torque over
  the box: hold_argument().

The property (run_instance → Run.failures; test_fig2_suite.py asserts it on a subset): on a certified-feasible
instance kido converges (no 'infeasible', no other status); on an infeasible-by-construction instance it reports
'infeasible'; every converged result is finite, satisfies the dynamics (FEASIBILITY_TOL, residuals recomputed
here with kido's RNEA) and every bound (FEASIBILITY_TOL).
"""

import argparse
import json
import statistics
import sys
import time
from dataclasses import asdict, dataclass, field

import numpy as np

import suite_cli

ROBOTS = ("iiwa", "panda")
KINDS = (
    "reach",
    "rest",
    "moving",
    "start_outside",
    "weak_torque",
    "tight_hold",
    "infeasible_start",
    "infeasible_hold",
)
T_DEFAULT, N_DEFAULT = 1.0, 50

#: a certificate satisfies every bound by at least this much (rad, rad/s, N·m)
CERTIFICATE_MARGIN = 1e-6
#: a converged result must satisfy the dynamics and the bounds to this
FEASIBILITY_TOL = 1e-6
INF = np.inf

# ---------------------------------------------------------------------------------------------------------------
# Robots

#: The LBR iiwa 14 R820 (KUKA's data sheet): per joint, the offset along the parent's z axis of the upright arm
#: (m), the rotation axis, the range (±deg), the maximum torque (N·m) and speed (deg/s); then the link it moves:
#: an estimated mass (kg) and radius (m) of a uniform cylinder spanning to the next joint. The upright arm
#: (q = 0) has every frame parallel to the base's, so the axes alternate z, y, z, −y, z, y, z.
IIWA14_JOINTS = (
    (0.1575, (0, 0, 1), 170, 320, 85, 3.9, 0.070),
    (0.2025, (0, 1, 0), 120, 320, 85, 4.5, 0.070),
    (0.2045, (0, 0, 1), 170, 176, 100, 2.5, 0.065),
    (0.2155, (0, -1, 0), 120, 176, 75, 2.6, 0.065),
    (0.1845, (0, 0, 1), 170, 110, 130, 2.0, 0.060),
    (0.2155, (0, 1, 0), 120, 40, 135, 1.6, 0.055),
    (0.0810, (0, 0, 1), 175, 40, 135, 0.4, 0.045),
)
IIWA14_FLANGE = 0.045  # last joint → flange


def iiwa14_urdf() -> str:
    """IIWA14_JOINTS as URDF text: base → iiwa_joint_1 → iiwa_link_1 → ... → iiwa_link_7 → flange (fixed)."""
    offsets = [row[0] for row in IIWA14_JOINTS[1:]] + [IIWA14_FLANGE]
    parts = ['<?xml version="1.0"?>\n<robot name="iiwa14">\n  <link name="iiwa_link_0"/>']
    for k, ((offset, axis, rng, effort, speed, mass, radius), length) in enumerate(
        zip(IIWA14_JOINTS, offsets), 1
    ):
        ixx = mass * (3 * radius**2 + length**2) / 12
        izz = mass * radius**2 / 2
        parts.append(
            f"""
  <joint name="iiwa_joint_{k}" type="revolute">
    <parent link="iiwa_link_{k - 1}"/>
    <child link="iiwa_link_{k}"/>
    <origin xyz="0 0 {offset!r}" rpy="0 0 0"/>
    <axis xyz="{axis[0]} {axis[1]} {axis[2]}"/>
    <limit lower="{-float(np.radians(rng))!r}" upper="{float(np.radians(rng))!r}" effort="{effort}" velocity="{float(np.radians(speed))!r}"/>
  </joint>
  <link name="iiwa_link_{k}">
    <inertial>
      <origin xyz="0 0 {length / 2!r}" rpy="0 0 0"/>
      <mass value="{mass!r}"/>
      <inertia ixx="{ixx!r}" ixy="0" ixz="0" iyy="{ixx!r}" iyz="0" izz="{izz!r}"/>
    </inertial>
  </link>"""
        )
    parts.append(
        f"""
  <joint name="iiwa_flange_joint" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="iiwa_flange"/>
    <origin xyz="0 0 {IIWA14_FLANGE!r}" rpy="0 0 0"/>
  </joint>
  <link name="iiwa_flange"/>
</robot>
"""
    )
    return "".join(parts)


_ROBOTS = {}
#: set by main(--iiwa-urdf): a URDF file used for "iiwa" instead of iiwa14_urdf()
IIWA_URDF_PATH = None


def load_robot(name: str):
    """The kido.Robot of a name in ROBOTS (cached per process)."""
    import kido

    key = (name, IIWA_URDF_PATH if name == "iiwa" else None)
    if key not in _ROBOTS:
        if name == "panda":
            _ROBOTS[key] = kido.robots.load("panda")
        elif name == "iiwa":
            _ROBOTS[key] = (
                kido.Robot.from_urdf(IIWA_URDF_PATH)
                if IIWA_URDF_PATH
                else kido.Robot.from_urdf_string(iiwa14_urdf())
            )
        else:
            raise ValueError(f"unknown robot {name!r}; ROBOTS: {ROBOTS}")
    return _ROBOTS[key]


_DYNAMICS = {}


class Dynamics:
    """pinocchio's algorithms on the robot's own (reduced) model, for the many evaluations of the certificates
    and the hold argument (kido.Robot.rnea is the same function, with a per-call overhead): M(q) (CRBA,
    symmetrised), RNEA and gravity."""

    def __init__(self, robot):
        import pinocchio as pin

        self.pin, self.model = pin, robot.model
        self.data = self.model.createData()
        self.zero = np.zeros(robot.nv)

    def mass(self, q):
        M = np.array(self.pin.crba(self.model, self.data, q), copy=True)
        return np.triu(M) + np.triu(M, 1).T

    def rnea(self, q, v, a):
        return np.array(self.pin.rnea(self.model, self.data, q, v, a), copy=True)

    def gravity(self, q):
        return self.rnea(q, self.zero, self.zero)


def dynamics(robot) -> Dynamics:
    if id(robot) not in _DYNAMICS:
        _DYNAMICS[id(robot)] = (robot, Dynamics(robot))  # keeps robot alive: ids are not reused
    return _DYNAMICS[id(robot)][1]


# ---------------------------------------------------------------------------------------------------------------
# Instances


@dataclass
class Instance:
    seed: int
    kind: str
    robot: str
    T: float
    N: int
    q0: np.ndarray
    v0: np.ndarray
    #: torque box on u_0..u_{N-1} when u_box (±inf entries: no bound on that joint)
    u_lower: np.ndarray
    u_upper: np.ndarray
    u_box: bool
    #: velocity box on v_k..v_{N-1}, k = v_from (None: no running velocity box), and on v_N if v_terminal
    v_lower: np.ndarray
    v_upper: np.ndarray
    v_from: object
    v_terminal: bool
    #: position box on q_k..q_{N-1}, k = q_from (None: none), and on q_N if q_terminal
    q_lower: np.ndarray
    q_upper: np.ndarray
    q_from: object
    q_terminal: bool
    #: "feasible" (certificate), "infeasible" (by construction) or "unknown"
    expected: str = "unknown"
    #: what proves `expected`: the certificate, the violated stage-0 bound, the hold inequality's numbers
    proof: str = ""
    note: str = ""

    @property
    def dt(self):
        return self.T / self.N

    @property
    def nv(self):
        return self.q0.size

    def position_bounded(self, i):
        return (self.q_from is not None and self.q_from <= i < self.N) or (i == self.N and self.q_terminal)

    def velocity_bounded(self, i):
        return (self.v_from is not None and self.v_from <= i < self.N) or (i == self.N and self.v_terminal)

    def stage_bounds(self):
        """((q_lo, q_hi), (v_lo, v_hi)) of shape (N+1, nv) and (u_lo, u_hi) of shape (N, nv), ±inf where
        unbounded."""
        N, n = self.N, self.nv
        q_lo, q_hi = np.full((N + 1, n), -INF), np.full((N + 1, n), INF)
        v_lo, v_hi = np.full((N + 1, n), -INF), np.full((N + 1, n), INF)
        for i in range(N + 1):
            if self.position_bounded(i):
                q_lo[i], q_hi[i] = self.q_lower, self.q_upper
            if self.velocity_bounded(i):
                v_lo[i], v_hi[i] = self.v_lower, self.v_upper
        u_lo, u_hi = np.full((N, n), -INF), np.full((N, n), INF)
        if self.u_box:
            u_lo[:], u_hi[:] = self.u_lower, self.u_upper
        return (q_lo, q_hi), (v_lo, v_hi), (u_lo, u_hi)

    def describe(self):
        def box(lo, hi):
            return "[" + ", ".join(f"{a:.3g}..{b:.3g}" for a, b in zip(lo, hi)) + "]"

        parts = [
            f"{self.robot} N={self.N} T={self.T:g}",
            f"q0={np.round(self.q0, 3)} v0={np.round(self.v0, 3)}",
        ]
        if self.u_box:
            parts.append(f"u{box(self.u_lower, self.u_upper)}")
        if self.v_from is not None or self.v_terminal:
            parts.append(
                f"v{box(self.v_lower, self.v_upper)} from {self.v_from}{' +N' if self.v_terminal else ''}"
            )
        if self.q_from is not None or self.q_terminal:
            parts.append(
                f"q{box(self.q_lower, self.q_upper)} from {self.q_from}{' +N' if self.q_terminal else ''}"
            )
        return " ".join(parts)

    def to_json(self):
        return {key: _jsonable(value) for key, value in asdict(self).items()}


def _jsonable(value):
    if isinstance(value, np.ndarray):
        return [None if not np.isfinite(x) else float(x) for x in value.ravel()]
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


def _urdf_limits(robot):
    lo, hi = np.array(robot.lower_position_limit), np.array(robot.upper_position_limit)
    return lo, hi, np.array(robot.upper_effort_limit), np.array(robot.upper_velocity_limit)


def initial_configuration(robot, rng):
    """The paper's q̄: uniform in [-1, 1] per joint, clipped 0.05 rad inside the joint range."""
    lo, hi, _, _ = _urdf_limits(robot)
    return np.clip(rng.uniform(-1.0, 1.0, robot.nv), lo + 0.05, hi - 0.05)


def _raised_shoulder(robot, rng, tries=200):
    """A q̄ as initial_configuration whose shoulder (index 1) carries at least 40 % of the largest shoulder
    gravity torque among the tries (rejection sampling, deterministic in rng)."""
    candidates = [initial_configuration(robot, rng) for _ in range(tries)]
    g1 = np.array([abs(robot.gravity_torque(q)[1]) for q in candidates])
    good = np.flatnonzero(g1 >= 0.4 * g1.max())
    return candidates[int(good[rng.integers(good.size)])]


def make_instance(seed: int, T: float = T_DEFAULT, N: int = N_DEFAULT) -> Instance:
    """The instance of a seed (see the module's docstring for the kinds and their classification)."""
    rng = np.random.default_rng(seed)
    robot_name = ROBOTS[seed % 2]
    kind = KINDS[(seed // 2) % len(KINDS)]
    robot = load_robot(robot_name)
    n = robot.nv
    lo, hi, effort, speed = _urdf_limits(robot)
    full = np.full(n, INF)
    b = dict(
        u_lower=-full,
        u_upper=full.copy(),
        u_box=False,
        v_lower=-full,
        v_upper=full.copy(),
        v_from=None,
        v_terminal=False,
        q_lower=-full,
        q_upper=full.copy(),
        q_from=None,
        q_terminal=False,
    )
    q0 = initial_configuration(robot, rng)
    v0 = np.zeros(n)
    note = ""

    def torque_box(fraction):
        b["u_upper"] = fraction * effort
        b["u_lower"] = -b["u_upper"] if rng.uniform() < 0.5 else -rng.uniform(0.3, 1.0, n) * effort
        b["u_box"] = True

    def position_box(tighter):
        if tighter:
            b["q_lower"] = np.maximum(lo, q0 - rng.uniform(0.2, 1.0, n))
            b["q_upper"] = np.minimum(hi, q0 + rng.uniform(0.2, 1.0, n))
        else:
            b["q_lower"], b["q_upper"] = lo.copy(), hi.copy()

    def velocity_box(fraction):
        b["v_upper"] = fraction * speed
        b["v_lower"] = -b["v_upper"] if rng.uniform() < 0.5 else -rng.uniform(0.3, 1.0, n) * speed

    if kind == "reach":
        present = rng.uniform(size=3) < (0.7, 0.5, 0.5)  # torque, velocity, position: at least one
        present[int(rng.integers(3))] = True
        if present[0]:
            torque_box(rng.uniform(0.3, 1.0, n))
            if rng.uniform() < 0.25:
                g = np.abs(robot.gravity_torque(q0))
                j = int(np.argmax(g / effort))
                b["u_upper"][j] = rng.uniform(0.5, 0.95) * g[j]
                b["u_lower"][j] = -rng.uniform(0.5, 0.95) * g[j]
                note = f"joint {j + 1}'s torque box {b['u_upper'][j] / g[j]:.2f} of its gravity torque at q̄"
        if present[1]:
            velocity_box(rng.uniform(0.3, 1.0, n))
            b["v_from"], b["v_terminal"] = 0, bool(rng.uniform() < 0.5)
            v0 = (
                np.zeros(n)
                if rng.uniform() < 0.5
                else rng.uniform(0.0, 0.8, n)
                * rng.choice([-1.0, 1.0], n)
                * np.where(rng.uniform(size=n) < 0.5, b["v_upper"], -b["v_lower"])
            )
            v0 = np.clip(v0, b["v_lower"] * 0.8, b["v_upper"] * 0.8)
        else:
            v0 = [np.zeros(n), rng.uniform(-1.0, 1.0, n), rng.uniform(-10.0, 10.0, n)][int(rng.integers(3))]
        if present[2]:
            position_box(tighter=rng.uniform() < 0.5)
            b["q_from"], b["q_terminal"] = 0, bool(rng.uniform() < 0.5)
    elif kind == "rest":
        g = np.abs(robot.gravity_torque(q0))
        b["u_upper"] = np.minimum(
            effort, np.maximum(rng.uniform(0.3, 1.0, n) * effort, rng.uniform(1.05, 1.5, n) * g)
        )
        b["u_lower"] = -np.minimum(
            effort, np.maximum(rng.uniform(0.3, 1.0, n) * effort, rng.uniform(1.05, 1.5, n) * g)
        )
        b["u_box"] = True
        if rng.uniform() < 0.5:
            velocity_box(rng.uniform(0.3, 1.0, n))
            b["v_from"], b["v_terminal"] = 0, bool(rng.uniform() < 0.5)
        position_box(tighter=rng.uniform() < 0.5)
        b["q_from"], b["q_terminal"] = 0, bool(rng.uniform() < 0.5)
    elif kind == "moving":
        torque_box(rng.uniform(0.5, 1.0, n))
        velocity_box(rng.uniform(0.5, 1.0, n))
        b["v_from"], b["v_terminal"] = 0, bool(rng.uniform() < 0.5)
        v0 = rng.uniform(0.3, 0.8, n) * np.where(rng.uniform(size=n) < 0.5, b["v_upper"], b["v_lower"])
        if rng.uniform() < 0.5:
            position_box(tighter=False)
        else:
            b["q_lower"] = np.maximum(lo, q0 - rng.uniform(0.5, 1.5, n))
            b["q_upper"] = np.minimum(hi, q0 + rng.uniform(0.5, 1.5, n))
        b["q_from"], b["q_terminal"] = 0, bool(rng.uniform() < 0.5)
    elif kind == "start_outside":
        torque_box(rng.uniform(0.6, 1.0, n))
        k = int(rng.integers(int(0.2 * N), int(0.5 * N) + 1))
        which = ("position", "velocity", "both")[int(rng.integers(3))]
        if which in ("position", "both"):
            j = int(rng.integers(n))
            offset = rng.uniform(0.05, 0.3)
            q0[j] = hi[j] + offset if rng.uniform() < 0.5 else lo[j] - offset
            position_box(tighter=False)
            b["q_from"], b["q_terminal"] = k, True
            note = f"q̄[{j + 1}] {offset:.3f} rad outside the URDF range"
        if which in ("velocity", "both"):
            v0 = rng.uniform(-10.0, 10.0, n)
            j = int(np.argmax(np.abs(v0) / speed))
            if abs(v0[j]) <= speed[j]:
                v0[j] = np.sign(v0[j]) * speed[j] * rng.uniform(1.2, 3.0)
            b["v_lower"], b["v_upper"] = -speed, speed.copy()
            b["v_from"], b["v_terminal"] = k, bool(rng.uniform() < 0.5)
            note += ("; " if note else "") + "v̄ the paper's, outside the URDF velocity limits"
        note += f"; the boxes from stage {k}"
    elif kind == "weak_torque":
        q0 = _raised_shoulder(robot, rng)
        g = robot.gravity_torque(q0)
        torque_box(rng.uniform(0.5, 1.0, n))
        fraction = rng.uniform(0.75, 0.97)
        b["u_upper"][1], b["u_lower"][1] = fraction * abs(g[1]), -fraction * abs(g[1])
        position_box(tighter=False)
        b["q_from"], b["q_terminal"] = 0, True
        if rng.uniform() < 0.5:
            b["v_lower"], b["v_upper"] = -speed, speed.copy()
            b["v_from"] = 0
        note = f"shoulder torque box {fraction:.2f} of its gravity torque {abs(g[1]):.3g} at q̄"
    elif kind in ("tight_hold", "infeasible_hold"):
        q0 = _raised_shoulder(robot, rng)
        delta, v_s = rng.uniform(0.01, 0.03), rng.uniform(0.02, 0.05)
        b["q_lower"], b["q_upper"] = q0 - delta, q0 + delta
        b["q_from"], b["q_terminal"] = 0, True
        b["v_lower"], b["v_upper"] = np.full(n, -v_s), np.full(n, v_s)
        b["v_from"], b["v_terminal"] = 0, True
        b["u_lower"], b["u_upper"], b["u_box"] = -effort, effort.copy(), True
        g1 = np.array([robot.gravity_torque(q)[1] for q in _box_samples(q0, delta, rng)])
        if kind == "tight_hold":
            fraction = rng.uniform(1.05, 1.3)
            b["u_upper"][1], b["u_lower"][1] = fraction * np.abs(g1).max(), -fraction * np.abs(g1).max()
        else:
            fraction = rng.uniform(0.1, 0.4)
            b["u_upper"][1], b["u_lower"][1] = fraction * np.abs(g1).min(), -fraction * np.abs(g1).min()
        note = f"every joint held at q̄ ± {delta:.3f}, |v| <= {v_s:.3f}, shoulder torque box {fraction:.2f} of its gravity torque"
    elif kind == "infeasible_start":
        torque_box(rng.uniform(0.5, 1.0, n))
        variant = int(rng.integers(3))
        if variant == 0:
            v0 = rng.uniform(-10.0, 10.0, n)
            j = int(np.argmax(np.abs(v0) / speed))
            if abs(v0[j]) <= speed[j]:
                v0[j] = np.sign(v0[j]) * speed[j] * rng.uniform(1.2, 3.0)
            b["v_lower"], b["v_upper"] = -speed, speed.copy()
            b["v_from"], b["v_terminal"] = 0, bool(rng.uniform() < 0.5)
            if rng.uniform() < 0.5:
                position_box(tighter=False)
                b["q_from"], b["q_terminal"] = 0, True
        else:
            j = int(rng.integers(n))
            offset = rng.uniform(0.02, 0.3)
            if variant == 1:
                q0[j] = hi[j] + offset if rng.uniform() < 0.5 else lo[j] - offset
                position_box(tighter=False)
            else:
                position_box(tighter=True)
                if rng.uniform() < 0.5 and q0[j] - offset > lo[j]:
                    b["q_upper"][j] = q0[j] - offset
                    b["q_lower"][j] = max(lo[j], b["q_upper"][j] - 0.5)
                else:
                    b["q_lower"][j] = q0[j] + offset
                    b["q_upper"][j] = max(b["q_lower"][j] + 0.5, min(hi[j], b["q_lower"][j] + 0.5))
            b["q_from"], b["q_terminal"] = 0, bool(rng.uniform() < 0.5)
            if rng.uniform() < 0.5:
                velocity_box(rng.uniform(0.5, 1.0, n))
                b["v_from"] = 0
    else:
        raise AssertionError(kind)

    p = Instance(seed=seed, kind=kind, robot=robot_name, T=T, N=N, q0=q0, v0=v0, **b, note=note)
    expected, proof = classify_by_construction(p, robot)
    p.expected, p.proof = expected, proof
    return p


def _box_samples(center, delta, rng, count=64):
    """The box center ± delta: its center, its 2^n corners and `count` uniform points."""
    n = center.size
    corners = np.array(np.meshgrid(*[[-1.0, 1.0]] * n)).reshape(n, -1).T
    return np.vstack([center, center + delta * corners, center + rng.uniform(-delta, delta, (count, n))])


# ---------------------------------------------------------------------------------------------------------------
# Classification by construction


def classify_by_construction(p: Instance, robot):
    """("infeasible", why) for a bound the fixed q_0, v_0, q_1 violate (fixed_state_violation) or a hold that hold_argument() proves impossible;
    ("feasible", which certificate) when one holds (certificates()); ("unknown", "") otherwise."""
    why = fixed_state_violation(p, robot)
    if why:
        return "infeasible", why
    if p.kind == "infeasible_hold":
        ok, why = hold_argument(p, robot)
        return ("infeasible", why) if ok else ("unknown", "hold argument inconclusive: " + why)
    for name, trajectory in certificates(p, robot):
        check = check_trajectory(p, robot, *trajectory)
        if check["dynamics"] <= 1e-9 and check["min_slack"] >= CERTIFICATE_MARGIN:
            return "feasible", f"{name} (min slack {check['min_slack']:.2g})"
    return "unknown", ""


def fixed_state_violation(p: Instance, robot) -> str:
    """Which bound on a fixed state the start violates ('' if none): then no trajectory is feasible, since (3)
    fixes q_0 = q̄ and v_0 = v̄, and with them q_1 = q̄ ⊕ Δτ v̄ (the first Euler step of (4))."""
    q1 = robot.integrate(p.q0, p.dt * p.v0)
    for name, x, stage, bounded, lower, upper in (
        ("position", p.q0, 0, p.position_bounded(0), p.q_lower, p.q_upper),
        ("velocity", p.v0, 0, p.velocity_bounded(0), p.v_lower, p.v_upper),
        ("position", q1, 1, p.position_bounded(1), p.q_lower, p.q_upper),
    ):
        if bounded:
            excess = np.maximum(lower - x, x - upper)
            j = int(np.argmax(excess))
            if excess[j] > 0:
                return f"the start violates the stage-{stage} {name} box on joint {j + 1} by {excess[j]:.3g}"
    return ""


def hold_argument(p: Instance, robot, safety=2.0):
    """Whether the shoulder (joint j = index 1) cannot be held: (proved, numbers).

    Every q_i (i = 0..N) is in the box B = q̄ ± δ and every v_i (v_0 = v̄ = 0, i = 0..N) in [-v_s, v_s]; g_j
    has one sign s on B with |g_j| >= g_min there, and s u_j <= ū_j (the torque box). With u_i = M(q_i) a_i +
    c(q_i, v_i) + g(q_i) (c quadratic in v: c_j = vᵀ Γ_j(q) v) and Δτ a_i = v_{i+1} - v_i, summing over the
    stages:
        Σ Δτ M(q_i) a_i = M(q̄) v_N + Σ (M(q_i) - M(q̄)) (v_{i+1} - v_i),
    so |Σ Δτ [M a]_j| <= |M(q̄)_j|₁ v_s + 2 N v_s e_M, with e_M = max over B of |M(q)_j - M(q̄)_j|₁, and
    |c_j| <= v_s² c_M, c_M = max over B of Σ_kl |Γ_j,kl(q)|. Then s Σ Δτ u_ij <= T ū_j contradicts
        s Σ Δτ u_ij >= T g_min - T v_s² c_M - |M(q̄)_j|₁ v_s - 2 N v_s e_M
    when T (g_min - ū_j) > T v_s² c_M + |M(q̄)_j|₁ v_s + 2 N v_s e_M: the problem is infeasible.

    The constants over B are evaluated on its centre, corners and 64 random points (pinocchio on the robot's
    model: M(q) by CRBA, Γ by polarisation of RNEA(q, v, 0) - g(q)), with g_min lowered by the samples'
    spread of g_j, e_M and c_M doubled, and the right-hand side multiplied by `safety`: a sampled, not
    interval, bound, whose margin is reported (about 10-100x on these instances)."""
    n, j = p.nv, 1
    delta = float(np.max(p.q_upper - p.q0))
    v_s = float(np.max(np.abs(np.concatenate([p.v_lower, p.v_upper]))))
    held = all(p.position_bounded(i) and p.velocity_bounded(i) for i in range(p.N + 1))
    if not held or np.any(p.v0 != 0):
        return False, "not held on every stage"
    samples = _box_samples(p.q0, delta, np.random.default_rng(p.seed + 1))
    dyn = dynamics(robot)
    eye = np.eye(n)

    def row(q):
        return dyn.mass(q)[j]

    def gamma_sum(q):
        """Σ_kl |Γ_j,kl(q)|: c_j(e_k) = Γ_kk, c_j(e_k + e_l) = Γ_kk + Γ_ll + 2 Γ_kl (Γ symmetric)."""
        g = dyn.gravity(q)[j]
        single = np.array([dyn.rnea(q, eye[k], dyn.zero)[j] - g for k in range(n)])
        pair = np.array([[dyn.rnea(q, eye[k] + eye[m], dyn.zero)[j] - g for m in range(n)] for k in range(n)])
        gamma = (pair - single[:, None] - single[None, :]) / 2
        np.fill_diagonal(gamma, single)
        return np.abs(gamma).sum()

    g = np.array([dyn.gravity(q)[j] for q in samples])
    s = np.sign(g[0])
    if not np.all(s * g > 0):
        return False, "g_j changes sign on the box"
    g_min = float(np.min(s * g) - (np.max(g) - np.min(g)))
    bound = float(p.u_upper[j] if s > 0 else -p.u_lower[j])
    m0 = row(p.q0)
    e_m = 2 * max(np.abs(row(q) - m0).sum() for q in samples)
    c_m = 2 * max(gamma_sum(q) for q in samples)
    lhs = p.T * (g_min - bound)
    rhs = p.T * v_s**2 * c_m + np.abs(m0).sum() * v_s + 2 * p.N * v_s * e_m
    text = (
        f"hold: T(g_min - ū) = {lhs:.3g} > {safety:g} x {rhs:.3g} (g_min {g_min:.3g}, ū {bound:.3g}, "
        f"|M(q̄)_j|₁ {np.abs(m0).sum():.3g}, e_M {e_m:.2g}, c_M {c_m:.2g}; margin {lhs / rhs:.0f}x)"
    )
    return bool(lhs > safety * rhs), text


def rest(p: Instance, robot):
    """Staying at q̄ (when v̄ = 0): a_i = 0, u_i = g(q̄)."""
    N = p.N
    q, v = np.tile(p.q0, (N + 1, 1)), np.tile(p.v0, (N + 1, 1))
    return q, v, np.zeros((N, p.nv)), np.array([robot.rnea(p.q0, p.v0, np.zeros(p.nv))] * N)


def _shrunk(lo, hi, fraction=1e-3):
    """The box pulled in by `fraction` of its width (by 1e-3 on a side unbounded on the other)."""
    width = np.where(np.isfinite(hi - lo), hi - lo, 1.0)
    return lo + fraction * width, hi - fraction * width


def saturated_acceleration(robot, q, v, a_des, u_lo, u_hi):
    """The acceleration of a computed-torque law saturated joint by joint: joints whose torque
    RNEA(q, v, a_des) leaves [u_lo, u_hi] are held at the bound and their accelerations follow from the
    dynamics (M_SS a_S = u_S - h_S - M_SF a_des_F), the others keep a_des_F (repeated until no free joint's
    torque leaves its box). Clipping the torques alone would throw the light wrist joints around: a saturated
    shoulder changes every joint's acceleration through M."""
    n = q.size
    dyn = dynamics(robot)
    h = dyn.rnea(q, v, dyn.zero)
    M = dyn.mass(q)
    held = np.zeros(n, dtype=bool)
    u_held = np.zeros(n)
    a = a_des.copy()
    for _ in range(n):
        a = a_des.copy()
        if held.any():
            free = ~held
            rhs = u_held[held] - h[held] - M[np.ix_(held, free)] @ a_des[free]
            a[held] = np.linalg.solve(M[np.ix_(held, held)], rhs)
        u = M @ a + h
        out = ~held & ((u > u_hi) | (u < u_lo))
        if not out.any():
            break
        u_held[out] = np.clip(u[out], u_lo[out], u_hi[out])
        held |= out
    return a


def rollout(p: Instance, robot, target, omega):
    """A saturated computed-torque PD law from (q̄, v̄): a_des = -ω²(q - target) - 2ω v, limited so that
    v_{i+1} stays inside the next stage's velocity box (when it has one), saturated joint by joint into the
    torque box (saturated_acceleration; both boxes pulled in by 1e-3 of their width); then u_i =
    RNEA(q_i, v_i, a_i), q_{i+1} = q_i ⊕ Δτ v_i, v_{i+1} = v_i + Δτ a_i (kido's discretisation)."""
    N, n, dt = p.N, p.nv, p.dt
    _, (v_lo, v_hi), (u_lo, u_hi) = p.stage_bounds()
    v_lo, v_hi = _shrunk(v_lo, v_hi)
    u_lo, u_hi = _shrunk(u_lo, u_hi)
    q, v, a, u = np.zeros((N + 1, n)), np.zeros((N + 1, n)), np.zeros((N, n)), np.zeros((N, n))
    q[0], v[0] = p.q0, p.v0
    for i in range(N):
        a_des = -(omega**2) * robot.difference(target, q[i]) - 2 * omega * v[i]
        a_des = np.clip(a_des, (v_lo[i + 1] - v[i]) / dt, (v_hi[i + 1] - v[i]) / dt)
        if not (np.all(np.isfinite(a_des)) and np.abs(v[i]).max() < 1e3):  # diverged: not a certificate
            q[i + 1 :], v[i + 1 :], a[i:], u[i:] = np.nan, np.nan, np.nan, np.nan
            break
        a[i] = saturated_acceleration(robot, q[i], v[i], a_des, u_lo[i], u_hi[i])
        u[i] = dynamics(robot).rnea(q[i], v[i], a[i])
        q[i + 1] = robot.integrate(q[i], dt * v[i])
        v[i + 1] = v[i] + dt * a[i]
    return q, v, a, u


def _inside(x, lo, hi, fraction=0.1):
    """x clipped into the box pulled in by `fraction` of its width (unbounded sides left as they are)."""
    lo_s, hi_s = _shrunk(lo, hi, fraction)
    return np.clip(x, np.where(np.isfinite(lo), lo_s, -INF), np.where(np.isfinite(hi), hi_s, INF))


def low_gravity_target(p: Instance, robot):
    """q̄ with the elbow (index 3) folded to where the shoulder's (index 1) gravity torque is smallest: a grid
    of 41 elbow angles 10 % inside its range (the position box's, else the URDF's)."""
    lo, hi, _, _ = _urdf_limits(robot)
    lo = np.maximum(lo, np.where(np.isfinite(p.q_lower), p.q_lower, lo))
    hi = np.minimum(hi, np.where(np.isfinite(p.q_upper), p.q_upper, hi))
    lo, hi = _shrunk(lo, hi, 0.1)
    best, best_q = abs(robot.gravity_torque(p.q0)[1]), p.q0.copy()
    for x in np.linspace(lo[3], hi[3], 41):
        q = p.q0.copy()
        q[3] = x
        if abs(robot.gravity_torque(q)[1]) < best:
            best, best_q = abs(robot.gravity_torque(q)[1]), q
    return best_q


def certificates(p: Instance, robot):
    """(name, trajectory) candidates, cheapest first: rest (v̄ = 0), then rollouts for ω in (3, 6, 10, 15)
    towards q̄ and the position box's centre (each pulled 10 % inside the box that holds at the end), the
    upright arm (q = 0) and, for weak_torque, low_gravity_target."""
    if not np.any(p.v0):
        yield "rest", rest(p, robot)
    lo, hi = p.q_lower, p.q_upper
    if p.q_from is None and not p.q_terminal:
        lo, hi = np.full(p.nv, -INF), np.full(p.nv, INF)
    finite = np.isfinite(lo) & np.isfinite(hi)
    centre = np.where(finite, (np.where(finite, lo, 0) + np.where(finite, hi, 0)) / 2, p.q0)
    targets = [
        ("q̄", _inside(p.q0, lo, hi)),
        ("centre", _inside(centre, lo, hi)),
        ("upright", _inside(0 * p.q0, lo, hi)),
    ]
    if p.kind == "weak_torque":
        targets.insert(0, ("low-gravity", low_gravity_target(p, robot)))
    for omega in (3.0, 6.0, 10.0, 15.0):
        for name, target in targets:
            yield f"rollout ω={omega:g} to {name}", rollout(p, robot, target, omega)


# ---------------------------------------------------------------------------------------------------------------
# Checks of a trajectory


def check_trajectory(p: Instance, robot, q, v, a, u) -> dict:
    """dynamics: max |residual| of the initial state, the Euler steps (q_{i+1} ⊖ (q_i ⊕ Δτ v_i)) and
    u_i - RNEA(q_i, v_i, a_i); violation: the largest bound violation (0 if none); min_slack: the smallest
    distance to a bound (negative if violated); inf for a trajectory that is not finite."""
    q, v, a, u = (np.asarray(x, dtype=float) for x in (q, v, a, u))
    if not all(np.all(np.isfinite(x)) for x in (q, v, a, u)):
        return {"dynamics": INF, "violation": INF, "min_slack": -INF, "finite": False}
    N = p.N
    residuals = [np.abs(q[0] - p.q0).max(), np.abs(v[0] - p.v0).max()]
    for i in range(N):
        residuals.append(np.abs(robot.difference(robot.integrate(q[i], p.dt * v[i]), q[i + 1])).max())
        residuals.append(np.abs(v[i + 1] - v[i] - p.dt * a[i]).max())
        residuals.append(np.abs(u[i] - robot.rnea(q[i], v[i], a[i])).max())
    slack = INF
    for x, (lo, hi) in zip((q, v, u), p.stage_bounds()):
        slack = min(slack, float(np.min(x - lo)), float(np.min(hi - x)))
    return {
        "dynamics": float(max(residuals)),
        "violation": max(0.0, -slack),
        "min_slack": slack,
        "finite": True,
    }


# ---------------------------------------------------------------------------------------------------------------
# kido


def kido_problem(p: Instance, robot=None):
    """The instance as a kido.Problem: kido.paper.reaching_problem plus the boxes (running ones stage by stage
    when they start after stage 0)."""
    import kido
    from kido import paper

    robot = robot if robot is not None else load_robot(p.robot)
    problem = paper.reaching_problem(robot, p.q0, p.v0, T=p.T, N=p.N)
    if p.u_box:
        problem.add_running_constraint(kido.TorqueLimits(robot, lower=p.u_lower, upper=p.u_upper))
    for limits, first, terminal in (
        (kido.VelocityLimits(robot, lower=p.v_lower, upper=p.v_upper), p.v_from, p.v_terminal),
        (kido.PositionLimits(robot, lower=p.q_lower, upper=p.q_upper), p.q_from, p.q_terminal),
    ):
        if first == 0:
            problem.add_running_constraint(limits)
        elif first is not None:
            for i in range(first, p.N):
                problem.add_running_constraint(limits, stage=i)
        if terminal:
            problem.add_terminal_constraint(limits)
    return problem


#: outcome of a kido status
OUTCOMES = ("converged", "infeasible", "failed")


@dataclass
class Run:
    instance: Instance
    status: str
    reason: str
    iterations: int
    time_s: float
    kkt_error: float
    restorations: int
    cost: float
    check: dict
    failures: list = field(default_factory=list)

    @property
    def outcome(self):
        return self.status if self.status in ("converged", "infeasible") else "failed"

    @property
    def passes(self):
        return not self.failures

    def line(self):
        p, c = self.instance, self.check
        return (
            f"seed {p.seed:4d} {p.robot:5s} {p.kind:16s} {p.expected:10s} {self.outcome:10s} "
            f"{'ok  ' if self.passes else 'FAIL'} {self.status} ({self.iterations} it, {1e3 * self.time_s:.0f} ms, "
            f"kkt {self.kkt_error:.1e}, viol {c['violation']:.1e}, dyn {c['dynamics']:.1e}, restorations "
            f"{self.restorations}) J={self.cost:.8g}"
        )

    def to_json(self):
        out = {k: _jsonable(v) for k, v in asdict(self).items() if k != "instance"}
        return out | {"outcome": self.outcome, "passes": self.passes, "instance": self.instance.to_json()}


def property_failures(p: Instance, status: str, check: dict) -> list:
    """The property's violations on one result (empty: it holds)."""
    out = []
    if status == "converged" and not (
        check["finite"] and check["dynamics"] <= FEASIBILITY_TOL and check["violation"] <= FEASIBILITY_TOL
    ):
        out.append(
            f"converged but invalid (dynamics {check['dynamics']:.1e}, violation {check['violation']:.1e})"
        )
    if p.expected == "feasible" and status != "converged":
        out.append(f"certified feasible ({p.proof}) but {status}")
    if p.expected == "infeasible" and status != "infeasible":
        out.append(f"infeasible by construction ({p.proof}) but {status}")
    return out


def run_instance(p: Instance, options=None) -> Run:
    """kido's Solver (default options, or `options`: SolverOptions attributes) on the instance, checked."""
    import kido

    robot = load_robot(p.robot)
    solver_options = kido.SolverOptions()
    for key, value in (options or {}).items():
        setattr(solver_options, key, value)
    solver = kido.Solver(kido_problem(p, robot), solver_options)
    start = time.perf_counter()
    r = solver.solve()
    elapsed = time.perf_counter() - start
    check = check_trajectory(p, robot, r.q, r.v, r.a, r.u)
    return Run(
        instance=p,
        status=r.status,
        reason=r.reason,
        iterations=int(r.iterations),
        time_s=elapsed,
        kkt_error=float(r.kkt_error),
        restorations=int(r.restorations),
        cost=float(r.cost),
        check=check,
        failures=property_failures(p, r.status, check),
    )


def run_suite(seeds, options=None, progress=None):
    runs = []
    for seed in seeds:
        run = run_instance(make_instance(seed), options)
        runs.append(run)
        if progress is not None:
            print(run.line(), file=progress, flush=True)
    return runs


# ---------------------------------------------------------------------------------------------------------------
# CLI


def _median(xs):
    return statistics.median(xs) if xs else float("nan")


CLASSES = ("feasible", "infeasible", "unknown")


def counts(runs):
    """{class: {robot: {outcome: count}}}, with "all" for both robots."""
    out = {}
    for cls in CLASSES:
        out[cls] = {}
        for robot in ROBOTS + ("all",):
            subset = [r for r in runs if r.instance.expected == cls and robot in (r.instance.robot, "all")]
            out[cls][robot] = {o: sum(r.outcome == o for r in subset) for o in OUTCOMES}
    return out


def summarise(runs, out=None):
    """Prints the counts per class and robot (converged / infeasible / failed, iterations, times), per kind, and
    a line per property failure and per failed solve; returns counts(runs)."""
    out = out if out is not None else sys.stdout
    table = counts(runs)
    print(f"\n{len(runs)} instances (class by construction × outcome):", file=out)
    print(
        f"  {'class':10s} {'robot':5s} {'n':>4s} {'conv':>5s} {'infeas':>6s} {'failed':>6s}  "
        f"{'median it':>9s} {'worst it':>8s} {'median ms':>9s}",
        file=out,
    )
    for cls in CLASSES:
        for robot in ROBOTS + ("all",):
            subset = [r for r in runs if r.instance.expected == cls and robot in (r.instance.robot, "all")]
            if not subset:
                continue
            its = [r.iterations for r in subset]
            c = table[cls][robot]
            print(
                f"  {cls:10s} {robot:5s} {len(subset):4d} {c['converged']:5d} {c['infeasible']:6d} "
                f"{c['failed']:6d}  {_median(its):9.1f} {max(its):8d} {1e3 * _median([r.time_s for r in subset]):9.1f}",
                file=out,
            )
    print("  per kind (class: outcomes):", file=out)
    for kind in KINDS:
        subset = [r for r in runs if r.instance.kind == kind]
        if not subset:
            continue
        tally = {}
        for r in subset:
            key = f"{r.instance.expected}→{r.outcome}"
            tally[key] = tally.get(key, 0) + 1
        print(f"    {kind:16s} {len(subset):4d}  {tally}", file=out)
    statuses = {}
    for r in runs:
        statuses[r.status] = statuses.get(r.status, 0) + 1
    print(f"  kido statuses: {statuses}", file=out)
    bad = [r for r in runs if not r.passes]
    print(
        f"  the property holds on {len(runs) - len(bad)}/{len(runs)} instances "
        f"(total solve time {sum(r.time_s for r in runs):.1f} s)",
        file=out,
    )
    if bad:
        print(f"\nproperty failures ({len(bad)}):", file=out)
        for r in bad:
            print("  " + r.line(), file=out)
            for f in r.failures:
                print(f"       {f}", file=out)
            print(f"       kido reason: {r.reason}", file=out)
            print(f"       {r.instance.describe()}", file=out)
    others = [r for r in runs if r.passes and r.outcome != "converged" and r.instance.expected == "unknown"]
    if others:
        print(f"\nunknown-class instances kido did not solve ({len(others)}):", file=out)
        for r in others:
            print(f"  {r.line()}\n       kido reason: {r.reason}", file=out)
    return table


def main(argv=None):
    global IIWA_URDF_PATH
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    suite_cli.add_suite_arguments(parser, "write every instance, its result and its checks here")
    parser.add_argument("--iiwa-urdf", help="a URDF for 'iiwa' instead of the built-in IIWA14 model")
    args = parser.parse_args(argv)
    IIWA_URDF_PATH = args.iiwa_urdf
    seeds = range(args.seed, args.seed + args.instances)
    options = suite_cli.kido_options(args)
    start = time.perf_counter()
    runs = run_suite(seeds, options, progress=None if args.quiet else sys.stdout)
    table = summarise(runs)
    print(f"\nwall time {time.perf_counter() - start:.1f} s", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(
                {
                    "seeds": [int(s) for s in seeds],
                    "options": options or {},
                    "iiwa_urdf": args.iiwa_urdf or "built-in IIWA14",
                    "counts": table,
                    "instances": [r.to_json() for r in runs],
                },
                f,
                indent=1,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
