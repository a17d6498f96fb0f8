"""An independent oracle for kido's interior point: Ipopt (through casadi) on small arms whose dynamics are
written here symbolically, and a random-instance suite that compares kido against it (issue 11).

    python tests/python/ipopt_oracle.py --instances 100 [--seed S] [--json out.json]

The arms (ARMS): "two_link", the planar 2-link arm of reference_ocp.py (joints about y, gravity −z, in the plane
of motion), and "three_link", a spatial arm (joints about y, x, y; off-centre centres of mass, full inertia
tensors). Each is an Arm: URDF text for kido and pinocchio, and the same rigid-body data fed to a hand-written
recursive Newton-Euler algorithm in casadi (rnea_expression). pinocchio is not used for the oracle's dynamics
(test_ipopt_oracle.py checks the two against each other to 1e-12).

The problem is kido's discretisation (reference_ocp.py; Katayama & Ohtsuka 2021), stages i = 0..N-1, Δτ = T/N:

    q_0 = q̄,  v_0 = v̄,  q_{i+1} = q_i + Δτ v_i,  v_{i+1} = v_i + Δτ a_i,  u_i = RNEA(q_i, v_i, a_i)
    J = Σ_i Δτ [½|q_i − q_ref|²_Wq + ½|v_i|²_Wv + ½|a_i|²_Wa + ½|u_i − u_ref|²_Wu] + ½|q_N − q_ref|²_WqN + ½|v_N|²_WvN

with boxes as kido applies them: kido.TorqueLimits as a running constraint (u_i, i = 0..N-1),
kido.VelocityLimits / kido.PositionLimits as running constraints from a first stage k on (i = k..N-1, added
stage by stage; a running constraint at stage 0 acts on the fixed v_0 = v̄, q_0 = q̄) and optionally as terminal
constraints (v_N, q_N). Ipopt gets every q, v, a, u as a variable, the equalities as constraints and the boxes as
variable bounds; both solvers start from kido's initial iterate (q_i = q̄, v_i = v̄, a_i = 0, u_i = 0).

Instances (make_instance: seed → Instance, deterministic) are of seven kinds, by seed % 10 (KIND_BY_DIGIT); the
two "infeasible_*" kinds are infeasible by construction, "must_fall", "swing_up" and "tight_hold" feasible by a
certificate (a trajectory checked against every constraint), the others left to the oracle. compare() classifies a pair of
results (CLASSES); the issue's criterion (kido_passes) is: where Ipopt solves, kido converges to the same cost
(1e-6 relative) or a lower one; where Ipopt detects infeasibility, kido reports "infeasible".
"""

import argparse
import json
import statistics
import sys
import time
from dataclasses import asdict, dataclass, field
from functools import cached_property

import casadi as ca
import numpy as np

import suite_cli

GRAVITY = (0.0, 0.0, -9.81)  # pinocchio's default, which its URDF parser keeps

# ---------------------------------------------------------------------------------------------------------------
# Arms: rigid-body data, URDF text, symbolic inverse dynamics


@dataclass(frozen=True)
class Link:
    """A body: its mass, centre of mass and inertia tensor about the centre of mass, in the link's frame (which
    is the frame of the joint that moves it)."""

    name: str
    mass: float
    com: tuple
    inertia: tuple  # ((ixx, ixy, ixz), (ixy, iyy, iyz), (ixz, iyz, izz))


@dataclass(frozen=True)
class Joint:
    """A revolute joint about a unit axis of the child link's frame, placed at `origin` in the parent link's
    frame (no rotation: the frames of a chain at q = 0 are parallel)."""

    name: str
    axis: tuple
    origin: tuple
    lower: float  # URDF position limits (kido.PositionLimits' defaults; the instances pass their own)
    upper: float


@dataclass(frozen=True)
class Arm:
    """A serial chain base → joint_0 → link_0 → ... → joint_{n-1} → link_{n-1} → tip (fixed)."""

    name: str
    joints: tuple
    links: tuple
    tip: tuple  # the tip frame's origin in the last link's frame

    @property
    def nv(self):
        return len(self.joints)

    def urdf(self) -> str:
        links = "".join(_urdf_link(link) for link in self.links)
        joints = []
        parent = "base"
        for joint, link in zip(self.joints, self.links):
            joints.append(
                f"""
  <joint name="{joint.name}" type="revolute">
    <parent link="{parent}"/>
    <child link="{link.name}"/>
    <origin xyz="{_xyz(joint.origin)}" rpy="0 0 0"/>
    <axis xyz="{_xyz(joint.axis)}"/>
    <limit lower="{joint.lower!r}" upper="{joint.upper!r}" effort="100" velocity="10"/>
  </joint>"""
            )
            parent = link.name
        joints.append(
            f"""
  <joint name="tip_joint" type="fixed">
    <parent link="{parent}"/>
    <child link="tip"/>
    <origin xyz="{_xyz(self.tip)}" rpy="0 0 0"/>
  </joint>"""
        )
        return f"""<?xml version="1.0"?>
<robot name="{self.name}">
  <link name="base"/>{links}
  <link name="tip"/>{"".join(joints)}
</robot>
"""

    def pinocchio_model(self):
        import pinocchio as pin

        return pin.buildModelFromXML(self.urdf())

    def kido_robot(self):
        import kido

        return kido.Robot.from_urdf_string(self.urdf())

    @cached_property
    def rnea(self) -> ca.Function:
        """casadi Function (q, v, a) → τ, the symbolic RNEA (numeric calls return casadi DM)."""
        q, v, a = (ca.SX.sym(name, self.nv) for name in ("q", "v", "a"))
        return ca.Function("rnea", [q, v, a], [rnea_expression(self, q, v, a)], ["q", "v", "a"], ["tau"])

    @cached_property
    def mass_matrix_function(self) -> ca.Function:
        q, v, a = (ca.SX.sym(name, self.nv) for name in ("q", "v", "a"))
        tau = rnea_expression(self, q, v, a)
        return ca.Function("M", [q], [ca.substitute(ca.jacobian(tau, a), v, ca.DM.zeros(self.nv))])

    def inverse_dynamics(self, q, v, a) -> np.ndarray:
        return np.array(self.rnea(q, v, a)).ravel()

    def gravity(self, q) -> np.ndarray:
        zero = np.zeros(self.nv)
        return self.inverse_dynamics(q, zero, zero)

    def mass_matrix(self, q) -> np.ndarray:
        return np.array(self.mass_matrix_function(q))

    def forward_dynamics(self, q, v, u) -> np.ndarray:
        h = self.inverse_dynamics(q, v, np.zeros(self.nv))
        return np.linalg.solve(self.mass_matrix(q), np.asarray(u, dtype=float) - h)

    @property
    def lower_position_limit(self):
        return np.array([j.lower for j in self.joints])

    @property
    def upper_position_limit(self):
        return np.array([j.upper for j in self.joints])


def _xyz(x):
    return " ".join(repr(float(c)) for c in x)


def _urdf_link(link: Link) -> str:
    (ixx, ixy, ixz), (_, iyy, iyz), (_, _, izz) = link.inertia
    return f"""
  <link name="{link.name}">
    <inertial>
      <origin xyz="{_xyz(link.com)}" rpy="0 0 0"/>
      <mass value="{link.mass!r}"/>
      <inertia ixx="{ixx!r}" ixy="{ixy!r}" ixz="{ixz!r}" iyy="{iyy!r}" iyz="{iyz!r}" izz="{izz!r}"/>
    </inertial>
  </link>"""


def _rod(name, mass, length):
    """reference_ocp.py's link: a slender rod hanging along −z from its joint."""
    i_perp = mass * length**2 / 12.0
    return Link(name, mass, (0.0, 0.0, -length / 2), ((i_perp, 0, 0), (0, i_perp, 0), (0, 0, 1e-3 * mass)))


#: reference_ocp.py's arm (TWO_LINK_URDF): the same masses, lengths, inertias and URDF limits.
TWO_LINK = Arm(
    name="two_link_arm",
    joints=(
        Joint("joint1", (0.0, 1.0, 0.0), (0.0, 0.0, 0.0), -2.0, 2.0),
        Joint("joint2", (0.0, 1.0, 0.0), (0.0, 0.0, -0.5), -2.5, 2.5),
    ),
    links=(_rod("link1", 1.0, 0.5), _rod("link2", 0.8, 0.4)),
    tip=(0.0, 0.0, -0.4),
)

#: A spatial arm: shoulder pitch (y), shoulder roll (x), elbow (y); centres of mass off the links' axes and
#: inertia tensors with products of inertia, so that every term of the Newton-Euler recursion is exercised.
THREE_LINK = Arm(
    name="three_link_arm",
    joints=(
        Joint("shoulder_pitch", (0.0, 1.0, 0.0), (0.0, 0.0, 0.0), -2.5, 2.5),
        Joint("shoulder_roll", (1.0, 0.0, 0.0), (0.0, 0.02, -0.45), -2.5, 2.5),
        Joint("elbow", (0.0, 1.0, 0.0), (0.01, 0.0, -0.38), -2.5, 2.5),
    ),
    links=(
        Link(
            "link1",
            1.2,
            (0.01, 0.0, -0.22),
            ((0.021, 0.001, -0.002), (0.001, 0.022, 0.0005), (-0.002, 0.0005, 0.004)),
        ),
        Link(
            "link2",
            0.9,
            (0.0, 0.012, -0.18),
            ((0.011, -0.0004, 0.0003), (-0.0004, 0.012, 0.001), (0.0003, 0.001, 0.002)),
        ),
        Link(
            "link3",
            0.5,
            (0.005, -0.004, -0.12),
            ((0.003, 0.0002, 0.0), (0.0002, 0.0032, -0.0003), (0.0, -0.0003, 0.0008)),
        ),
    ),
    tip=(0.0, 0.0, -0.25),
)

ARMS = {"two_link": TWO_LINK, "three_link": THREE_LINK}


def _rotation(axis, angle):
    """Rodrigues: the rotation by `angle` about the unit vector `axis` (a casadi expression)."""
    K = ca.skew(ca.DM(axis))
    return ca.DM.eye(3) + ca.sin(angle) * K + (1 - ca.cos(angle)) * ca.mtimes(K, K)


def rnea_expression(arm: Arm, q, v, a):
    """τ = M(q) a + C(q, v) v + g(q) by the recursive Newton-Euler algorithm, every vector in its link's frame.

    Forward pass, for joint i (axis z_i, at r_i in the parent's frame, rotation R_i(q_i) child → parent):
        ω_i = R_iᵀ ω_p + z_i v_i,   ω̇_i = R_iᵀ ω̇_p + z_i a_i + (R_iᵀ ω_p) × z_i v_i
        α_i = R_iᵀ (α_p + ω̇_p × r_i + ω_p × (ω_p × r_i))          (the link origin's linear acceleration)
        F_i = m_i (α_i + ω̇_i × c_i + ω_i × (ω_i × c_i)),   N_i = I_i ω̇_i + ω_i × I_i ω_i
    with α = −g at the base (gravity as an upward acceleration of the base). Backward pass:
        f_i = F_i + R_{i+1} f_{i+1},   n_i = N_i + c_i × F_i + R_{i+1} n_{i+1} + r_{i+1} × R_{i+1} f_{i+1},
        τ_i = z_iᵀ n_i.
    """
    n = arm.nv
    omega, domega = ca.DM.zeros(3), ca.DM.zeros(3)
    alpha = -ca.DM(GRAVITY)
    rotations, forces, moments = [], [], []
    for i, (joint, link) in enumerate(zip(arm.joints, arm.links)):
        z, r = ca.DM(joint.axis), ca.DM(joint.origin)
        R = _rotation(joint.axis, q[i])
        alpha = ca.mtimes(R.T, alpha + ca.cross(domega, r) + ca.cross(omega, ca.cross(omega, r)))
        omega_parent = ca.mtimes(R.T, omega)
        omega = omega_parent + z * v[i]
        domega = ca.mtimes(R.T, domega) + z * a[i] + ca.cross(omega_parent, z * v[i])
        c, inertia = ca.DM(link.com), ca.DM(np.array(link.inertia, dtype=float))
        acc_com = alpha + ca.cross(domega, c) + ca.cross(omega, ca.cross(omega, c))
        F = link.mass * acc_com
        N = ca.mtimes(inertia, domega) + ca.cross(omega, ca.mtimes(inertia, omega))
        rotations.append(R)
        forces.append(F)
        moments.append(N + ca.cross(c, F))
    tau = [None] * n
    f, m = ca.DM.zeros(3), ca.DM.zeros(3)
    for i in reversed(range(n)):
        if i + 1 < n:
            R_next, r_next = rotations[i + 1], ca.DM(arm.joints[i + 1].origin)
            f_child = ca.mtimes(R_next, f)
            m = moments[i] + ca.mtimes(R_next, m) + ca.cross(r_next, f_child)
            f = forces[i] + f_child
        else:
            f, m = forces[i], moments[i]
        tau[i] = ca.dot(ca.DM(arm.joints[i].axis), m)
    return ca.vertcat(*tau)


# ---------------------------------------------------------------------------------------------------------------
# Instances

INF = np.inf


@dataclass
class Instance:
    seed: int
    kind: str
    arm: str
    T: float
    N: int
    q0: np.ndarray
    v0: np.ndarray
    q_ref: np.ndarray
    u_ref: np.ndarray
    w_q: np.ndarray
    w_v: np.ndarray
    w_a: np.ndarray
    w_u: np.ndarray
    w_qN: np.ndarray
    w_vN: np.ndarray
    #: torque box on u_0..u_{N-1} (±inf: no bound)
    u_lower: np.ndarray
    u_upper: np.ndarray
    #: velocity box on v_k..v_{N-1} with k = v_from (None: no running velocity limits), and on v_N if v_terminal
    v_lower: np.ndarray
    v_upper: np.ndarray
    v_from: object
    v_terminal: bool
    #: position box on q_k..q_{N-1} with k = q_from (None: none), and on q_N if q_terminal
    q_lower: np.ndarray
    q_upper: np.ndarray
    q_from: object
    q_terminal: bool
    #: "feasible" (a certificate trajectory satisfies every constraint), "infeasible" (by construction, see
    #: the kind's generator) or "unknown"
    expected: str = "unknown"
    note: str = ""

    @property
    def dt(self):
        return self.T / self.N

    @property
    def model(self) -> Arm:
        return ARMS[self.arm]

    def position_bounded(self, i):
        return (self.q_from is not None and self.q_from <= i < self.N) or (i == self.N and self.q_terminal)

    def velocity_bounded(self, i):
        return (self.v_from is not None and self.v_from <= i < self.N) or (i == self.N and self.v_terminal)

    def describe(self):
        def box(lo, hi):
            return "[" + ", ".join(f"{a:.3g}..{b:.3g}" for a, b in zip(lo, hi)) + "]"

        parts = [
            f"{self.arm} N={self.N} T={self.T:.2f}",
            f"q0={np.round(self.q0, 3)} v0={np.round(self.v0, 3)}",
        ]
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
        out = {}
        for key, value in asdict(self).items():
            out[key] = _jsonable(value)
        return out


def _jsonable(value):
    if isinstance(value, np.ndarray):
        return [None if not np.isfinite(x) else float(x) for x in value.ravel()]
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


#: seed % 10 → kind: 40 % generic reaching tasks, 20 % infeasible by construction.
KIND_BY_DIGIT = {
    0: "reach",
    1: "reach",
    2: "reach",
    3: "reach",
    4: "tight_hold",
    5: "start_outside",
    6: "must_fall",
    7: "infeasible_start",
    8: "infeasible_hold",
    9: "swing_up",
}


def _log_uniform(rng, lo, hi, size):
    return np.exp(rng.uniform(np.log(lo), np.log(hi), size))


def _gravity_scale(arm: Arm):
    """Per joint, the largest |g_j(q)| over a grid of configurations in [-π/2, π/2]^n (a torque scale)."""
    grid = np.linspace(-np.pi / 2, np.pi / 2, 7)
    mesh = np.stack(np.meshgrid(*([grid] * arm.nv)), axis=-1).reshape(-1, arm.nv)
    return np.max(np.abs([arm.gravity(q) for q in mesh]), axis=0)


_GRAVITY_SCALE = {}


def gravity_scale(arm_name):
    if arm_name not in _GRAVITY_SCALE:
        _GRAVITY_SCALE[arm_name] = _gravity_scale(ARMS[arm_name])
    return _GRAVITY_SCALE[arm_name]


def make_instance(seed: int) -> Instance:
    """The instance of a seed (numpy's default_rng(seed); the kind from seed % 10, KIND_BY_DIGIT).

    Common to every kind: the arm (two_link or three_link, 1/2 each), N uniform in 10..50, T in [0.5, 2] s,
    weights log-uniform per joint (w_q in [1, 100], w_v in [1e-3, 1], w_a in [1e-4, 1e-2], w_u in [1e-3, 1e-1],
    w_qN in [10, 1000], w_vN in [0.1, 100]), u_ref the gravity torque at q_ref (or 0, 1 time in 4). G_j below is
    joint j's largest gravity torque over [-π/2, π/2]^n (gravity_scale).

    - reach: q̄ in [-1, 1]^n, v̄ 0 or in [-1, 1]^n, q_ref in [-2, 2]^n. Each box is present with probability
      0.7 (torque: |u_j| <= (0.6..2.5) G_j, possibly asymmetric), 0.5 (velocity: |v_j| <= |v̄_j| + 0.2..2 from
      stage 0, terminal 1/2) and 0.5 (position: q̄_j − 0.05..1 <= q_j <= q̄_j + 0.05..1, stages 0..N).
    - start_outside: as reach with every box, but q̄ 0.05..0.3 rad outside the position box on one joint (and
      v̄ 0.2..1 rad/s outside the velocity box on one joint, 1/2), the limits from stage k = 30..60 % of N;
      torque boxes 2..4 G_j, so that the arm can come back in time.
    - must_fall: at rest with the shoulder raised (|q̄_0| in [1.1, 1.6]), the shoulder's torque box 0.1..0.4 of
      its gravity torque at q̄: it cannot hold the arm, which must fall; wide position boxes (±3), no velocity
      limit. Feasible when one of the certificates satisfies every constraint: the passive rollout (u = 0) or
      a computed-torque PD law towards hanging down saturated by the torque box (_fall_certificates).
    - swing_up: at rest hanging (q̄ near 0), q_ref with the shoulder at ±(1.5..2.5), the shoulder's torque box
      0.3..1.2 G_0, velocity box ±(3..6) from stage 0: a swing-up (pumping) for the small boxes. Feasible:
      staying at rest (u_i = g(q̄)) is checked against every constraint.
    - infeasible_start: q̄ 0.05..0.5 rad outside the position box on one joint, or v̄ 0.1..1 rad/s outside the
      velocity box on one joint, the box holding from stage 0: q_0 = q̄, v_0 = v̄ cannot satisfy it.
    - infeasible_hold: at rest with the shoulder (the pitch joint 0, or the roll joint 1 of three_link) raised
      (|q̄_j| in [0.8, 1.5]), every joint in [q̄ − δ, q̄ + δ] (δ in [0.02, 0.05]) and |v| <= v_s (0.05..0.1)
      on every stage 0..N, and joint j's torque box 0.2..0.5 of min |g_j| over the position box. Infeasible:
      summing u = M a + C v + g over the horizon, Σ Δτ M(q_i) a_i = M(q̄) v_N − O(δ v_s N) stays within
      |M| v_s + Δτ (ū + |g|) + O(δ v_s N), C v = O(v_s²), so Σ Δτ u_i ≈ Σ Δτ g(q_i) ≥ T min|g_j| would be
      needed, against T · 0.5 min|g_j| available (N >= 10: a margin of about T min|g_j| / 3).
    - tight_hold: as infeasible_hold, but joint j's torque box 1.02..1.3 of max |g_j| over the position box, and
      q_ref anywhere in [-1.5, 1.5]^n (it pulls the arm against the boxes). Feasible: staying at rest is checked
      against every constraint. A narrow feasible set: the interior point's slacks start near zero.
    """
    rng = np.random.default_rng(seed)
    kind = KIND_BY_DIGIT[seed % 10]
    arm_name = "two_link" if rng.uniform() < 0.5 else "three_link"
    arm = ARMS[arm_name]
    n = arm.nv
    G = gravity_scale(arm_name)
    N = int(rng.integers(10, 51))
    T = float(rng.uniform(0.5, 2.0))
    w = dict(
        w_q=_log_uniform(rng, 1, 100, n),
        w_v=_log_uniform(rng, 1e-3, 1, n),
        w_a=_log_uniform(rng, 1e-4, 1e-2, n),
        w_u=_log_uniform(rng, 1e-3, 1e-1, n),
        w_qN=_log_uniform(rng, 10, 1000, n),
        w_vN=_log_uniform(rng, 0.1, 100, n),
    )
    zero_u_ref = rng.uniform() < 0.25
    full = np.full(n, INF)
    box = dict(
        u_lower=-full,
        u_upper=full.copy(),
        v_lower=-full,
        v_upper=full.copy(),
        v_from=None,
        v_terminal=False,
        q_lower=-full,
        q_upper=full.copy(),
        q_from=None,
        q_terminal=False,
    )
    expected, note = "unknown", ""
    q_ref = rng.uniform(-1.5, 1.5, n)
    q0 = rng.uniform(-1, 1, n)
    v0 = np.zeros(n) if rng.uniform() < 0.5 else rng.uniform(-1, 1, n)

    if kind == "reach":
        q_ref = rng.uniform(-2.0, 2.0, n)
        if rng.uniform() < 0.7:
            box["u_upper"] = G * rng.uniform(0.6, 2.5, n)
            box["u_lower"] = -box["u_upper"] if rng.uniform() < 0.5 else -G * rng.uniform(0.6, 2.5, n)
        if rng.uniform() < 0.5:
            box["v_upper"] = np.abs(v0) + rng.uniform(0.2, 2.0, n)
            box["v_lower"] = -(np.abs(v0) + rng.uniform(0.2, 2.0, n))
            box["v_from"], box["v_terminal"] = 0, bool(rng.uniform() < 0.5)
        if rng.uniform() < 0.5:
            box["q_lower"] = q0 - rng.uniform(0.05, 1.0, n)
            box["q_upper"] = q0 + rng.uniform(0.05, 1.0, n)
            box["q_from"], box["q_terminal"] = 0, True
    elif kind == "start_outside":
        box["u_upper"] = G * rng.uniform(2.0, 4.0, n)
        box["u_lower"] = -G * rng.uniform(2.0, 4.0, n)
        box["q_lower"] = np.minimum(q0 - rng.uniform(0.1, 1.0, n), q_ref - 0.2)
        box["q_upper"] = np.maximum(q0 + rng.uniform(0.1, 1.0, n), q_ref + 0.2)
        j = int(rng.integers(n))
        if rng.uniform() < 0.5:
            box["q_upper"][j] = q0[j] - rng.uniform(0.05, 0.3)
            box["q_lower"][j] = min(box["q_lower"][j], box["q_upper"][j] - 0.5)
        else:
            box["q_lower"][j] = q0[j] + rng.uniform(0.05, 0.3)
            box["q_upper"][j] = max(box["q_upper"][j], box["q_lower"][j] + 0.5)
        box["q_from"], box["q_terminal"] = int(rng.integers(int(0.3 * N), int(0.6 * N) + 1)), True
        box["v_upper"] = np.abs(v0) + rng.uniform(0.5, 2.0, n)
        box["v_lower"] = -(np.abs(v0) + rng.uniform(0.5, 2.0, n))
        if rng.uniform() < 0.5:
            j = int(rng.integers(n))
            v0[j] = rng.choice([-1.0, 1.0]) * max(abs(v0[j]), 0.3)
            side = "v_upper" if v0[j] > 0 else "v_lower"
            box[side][j] = v0[j] - np.sign(v0[j]) * rng.uniform(0.2, 1.0)
        box["v_from"], box["v_terminal"] = int(rng.integers(int(0.3 * N), int(0.6 * N) + 1)), False
        note = "q̄ (maybe v̄) outside its box, the box from a later stage"
    elif kind == "must_fall":
        q0 = rng.uniform(-0.3, 0.3, n)
        q0[0] = rng.choice([-1.0, 1.0]) * rng.uniform(1.1, 1.6)
        v0 = np.zeros(n)
        q_ref = q0.copy() if rng.uniform() < 0.5 else rng.uniform(-1.5, 1.5, n)
        hold = abs(arm.gravity(q0)[0])
        box["u_upper"] = G * rng.uniform(1.5, 3.0, n)
        box["u_lower"] = -G * rng.uniform(1.5, 3.0, n)
        box["u_upper"][0] = hold * rng.uniform(0.1, 0.4)
        box["u_lower"][0] = -hold * rng.uniform(0.1, 0.4)
        box["q_lower"], box["q_upper"] = np.full(n, -3.0), np.full(n, 3.0)
        box["q_from"], box["q_terminal"] = 0, True
        note = f"shoulder torque box {box['u_upper'][0] / hold:.2f} of its gravity torque {hold:.3g} at q̄"
    elif kind == "swing_up":
        q0 = rng.uniform(-0.1, 0.1, n)
        v0 = np.zeros(n)
        q_ref = rng.uniform(-0.5, 0.5, n)
        q_ref[0] = rng.choice([-1.0, 1.0]) * rng.uniform(1.5, 2.5)
        box["u_upper"] = G * rng.uniform(1.0, 2.0, n)
        box["u_lower"] = -G * rng.uniform(1.0, 2.0, n)
        box["u_upper"][0] = G[0] * rng.uniform(0.3, 1.2)
        box["u_lower"][0] = -G[0] * rng.uniform(0.3, 1.2)
        box["v_upper"] = rng.uniform(3.0, 6.0, n)
        box["v_lower"] = -rng.uniform(3.0, 6.0, n)
        box["v_from"] = 0
        note = f"shoulder torque box {box['u_upper'][0] / G[0]:.2f} G_0, target shoulder {q_ref[0]:.2f}"
    elif kind == "infeasible_start":
        box["q_lower"] = q0 - rng.uniform(0.2, 1.0, n)
        box["q_upper"] = q0 + rng.uniform(0.2, 1.0, n)
        box["v_upper"] = np.abs(v0) + rng.uniform(0.5, 2.0, n)
        box["v_lower"] = -(np.abs(v0) + rng.uniform(0.5, 2.0, n))
        box["u_upper"] = G * rng.uniform(1.5, 3.0, n)
        box["u_lower"] = -G * rng.uniform(1.5, 3.0, n)
        j = int(rng.integers(n))
        if rng.uniform() < 0.5:
            offset = rng.uniform(0.05, 0.5)
            if rng.uniform() < 0.5:
                box["q_upper"][j] = q0[j] - offset
                box["q_lower"][j] = min(box["q_lower"][j], box["q_upper"][j] - 0.3)
            else:
                box["q_lower"][j] = q0[j] + offset
                box["q_upper"][j] = max(box["q_upper"][j], box["q_lower"][j] + 0.3)
            box["q_from"], box["q_terminal"] = 0, True
            note = f"q̄[{j}] {offset:.3f} rad outside the position box at stage 0"
        else:
            v0[j] = rng.choice([-1.0, 1.0]) * rng.uniform(0.5, 1.5)
            offset = rng.uniform(0.1, 1.0)
            box["v_upper"][j] = v0[j] - offset if v0[j] > 0 else abs(v0[j]) + 1.0
            box["v_lower"][j] = v0[j] + offset if v0[j] < 0 else -abs(v0[j]) - 1.0
            box["v_from"], box["v_terminal"] = 0, bool(rng.uniform() < 0.5)
            if rng.uniform() < 0.5:
                box["q_from"], box["q_terminal"] = 0, True
            note = f"v̄[{j}] {offset:.3f} rad/s outside the velocity box at stage 0"
        expected = "infeasible"
    elif kind in ("infeasible_hold", "tight_hold"):
        j = 0 if arm_name == "two_link" or rng.uniform() < 0.5 else 1
        q0 = rng.uniform(-0.3, 0.3, n)
        q0[j] = rng.choice([-1.0, 1.0]) * rng.uniform(0.8, 1.5)
        v0 = np.zeros(n)
        delta, v_s = rng.uniform(0.02, 0.05), rng.uniform(0.05, 0.1)
        box["q_lower"], box["q_upper"] = q0 - delta, q0 + delta
        box["q_from"], box["q_terminal"] = 0, True
        box["v_lower"], box["v_upper"] = np.full(n, -v_s), np.full(n, v_s)
        box["v_from"], box["v_terminal"] = 0, True
        corners = np.stack(np.meshgrid(*[[lo, hi] for lo, hi in zip(q0 - delta, q0 + delta)]), -1).reshape(
            -1, n
        )
        samples = np.vstack([corners, q0 + rng.uniform(-delta, delta, (64, n))])
        g_box = np.abs([arm.gravity(q)[j] for q in samples])
        box["u_upper"] = G * rng.uniform(2.0, 3.0, n)
        box["u_lower"] = -G * rng.uniform(2.0, 3.0, n)
        if kind == "infeasible_hold":
            fraction = rng.uniform(0.2, 0.5)
            box["u_upper"][j], box["u_lower"][j] = fraction * g_box.min(), -fraction * g_box.min()
            q_ref = q0.copy() if rng.uniform() < 0.5 else q_ref
            expected = "infeasible"
            note = f"joint {j} held at {q0[j]:.2f} ± {delta:.3f} with {fraction:.2f} of its gravity torque"
        else:
            fraction = rng.uniform(1.02, 1.3)
            box["u_upper"][j], box["u_lower"][j] = fraction * g_box.max(), -fraction * g_box.max()
            note = f"joint {j} held at {q0[j]:.2f} ± {delta:.3f} with {fraction:.2f} of its gravity torque"
    else:
        raise AssertionError(kind)

    u_ref = np.zeros(n) if zero_u_ref else arm.gravity(q_ref)
    instance = Instance(
        seed=seed,
        kind=kind,
        arm=arm_name,
        T=T,
        N=N,
        q0=q0,
        v0=v0,
        q_ref=q_ref,
        u_ref=u_ref,
        **w,
        **box,
        note=note,
    )
    if expected == "unknown" and kind in ("must_fall", "swing_up", "tight_hold"):
        certificates = _fall_certificates(instance) if kind == "must_fall" else [_rest(instance)]
        if any(violation(instance, *c) <= 0.0 for c in certificates):
            expected = "feasible"
    instance.expected = expected
    return instance


def _rest(p: Instance):
    """Staying at q̄ (v̄ must be 0): a = 0, u = g(q̄)."""
    N, n = p.N, p.model.nv
    q, v = np.tile(p.q0, (N + 1, 1)), np.tile(p.v0, (N + 1, 1))
    return q, v, np.zeros((N, n)), np.tile(p.model.gravity(p.q0), (N, 1))


def _rollout(p: Instance, policy):
    """u_i = clip(policy(q_i, v_i), torque box): the forward dynamics of the symbolic model, integrated by the
    problem's explicit Euler steps."""
    N, n = p.N, p.model.nv
    q, v, a, u = np.zeros((N + 1, n)), np.zeros((N + 1, n)), np.zeros((N, n)), np.zeros((N, n))
    q[0], v[0] = p.q0, p.v0
    for i in range(N):
        u[i] = np.clip(policy(q[i], v[i]), p.u_lower, p.u_upper)
        a[i] = p.model.forward_dynamics(q[i], v[i], u[i])
        q[i + 1], v[i + 1] = q[i] + p.dt * v[i], v[i] + p.dt * a[i]
    return q, v, a, u


def _fall_certificates(p: Instance):
    """Falling trajectories for must_fall: passive (u = 0), and computed-torque PD laws towards hanging down
    (q = 0), saturated by the torque box, at a few gains (explicit Euler with a large Δτ needs low ones)."""
    arm = p.model
    yield _rollout(p, lambda q, v: np.zeros(arm.nv))
    for wn in (0.5, 1.0, 2.0, 4.0, 8.0):
        yield _rollout(
            p, lambda q, v, wn=wn: arm.gravity(q) + arm.mass_matrix(q) @ (-(wn**2) * q - 2 * wn * v)
        )


# ---------------------------------------------------------------------------------------------------------------
# Evaluation of a trajectory on an instance (used on both solvers' results)


def cost(p: Instance, q, v, a, u) -> float:
    dq, du = q - p.q_ref, u - p.u_ref
    running = dq[:-1] ** 2 @ p.w_q + v[:-1] ** 2 @ p.w_v + a**2 @ p.w_a + du**2 @ p.w_u
    return float(0.5 * p.dt * running.sum() + 0.5 * (dq[-1] ** 2 @ p.w_qN + v[-1] ** 2 @ p.w_vN))


def dynamics_residual(p: Instance, q, v, a, u) -> float:
    """max |residual| of the initial state, the Euler steps and u = RNEA(q, v, a) (the symbolic RNEA)."""
    rnea = np.array([p.model.inverse_dynamics(q[i], v[i], a[i]) for i in range(p.N)])
    residuals = [
        q[0] - p.q0,
        v[0] - p.v0,
        q[1:] - q[:-1] - p.dt * v[:-1],
        v[1:] - v[:-1] - p.dt * a,
        u - rnea,
    ]
    return float(max(np.abs(r).max() for r in residuals))


def _stage_bounds(p: Instance):
    """(lower, upper) arrays for q, v (N+1, n) and u (N, n), ±inf where unbounded."""
    N, n = p.N, p.model.nv
    q_lo, q_hi = np.full((N + 1, n), -INF), np.full((N + 1, n), INF)
    v_lo, v_hi = np.full((N + 1, n), -INF), np.full((N + 1, n), INF)
    for i in range(N + 1):
        if p.position_bounded(i):
            q_lo[i], q_hi[i] = p.q_lower, p.q_upper
        if p.velocity_bounded(i):
            v_lo[i], v_hi[i] = p.v_lower, p.v_upper
    u_lo, u_hi = np.tile(p.u_lower, (N, 1)), np.tile(p.u_upper, (N, 1))
    return (q_lo, q_hi), (v_lo, v_hi), (u_lo, u_hi)


def active_bounds(p: Instance, q, v, a, u, tol=1e-6) -> int:
    """How many scalar bounds hold within tol of equality."""
    count = 0
    for x, (lo, hi) in zip((q, v, u), _stage_bounds(p)):
        count += int(np.sum(np.abs(x - lo) <= tol) + np.sum(np.abs(hi - x) <= tol))
    return count


def violation(p: Instance, q, v, a, u) -> float:
    """Largest violation of a box (0 when all hold; inf for a trajectory that is not finite)."""
    if not all(np.all(np.isfinite(x)) for x in (q, v, a, u)):
        return INF
    worst = 0.0
    for x, (lo, hi) in zip((q, v, u), _stage_bounds(p)):
        worst = max(worst, float(np.max(lo - x)), float(np.max(x - hi)))
    return max(worst, 0.0)


# ---------------------------------------------------------------------------------------------------------------
# Ipopt


IPOPT_OPTIONS = {
    "tol": 1e-10,
    "constr_viol_tol": 1e-10,
    "dual_inf_tol": 1e-8,
    "compl_inf_tol": 1e-10,
    "acceptable_iter": 0,  # no "Solved_To_Acceptable_Level"
    "max_iter": 3000,
    "print_level": 0,
    "sb": "yes",
}


@dataclass
class OracleResult:
    solver: str
    status: str
    success: bool
    cost: float
    iterations: int
    time_s: float
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    u: np.ndarray
    #: the oracle's checks of the returned trajectories (symbolic RNEA, the instance's boxes, the cost)
    dynamics_residual: float
    violation: float
    evaluated_cost: float
    #: scalar bounds within 1e-6 of equality at the result
    active_bounds: int
    reason: str = ""
    kkt_error: float = float("nan")
    extra: dict = field(default_factory=dict)

    def summary(self):
        return {k: _jsonable(v) for k, v in asdict(self).items() if k not in ("q", "v", "a", "u")} | {
            "q_N": _jsonable(self.q[-1])
        }


def _finish(p, solver, status, success, reported_cost, iterations, elapsed, q, v, a, u, **extra):
    return OracleResult(
        solver=solver,
        status=status,
        success=success,
        cost=float(reported_cost),
        iterations=int(iterations),
        time_s=float(elapsed),
        q=q,
        v=v,
        a=a,
        u=u,
        dynamics_residual=dynamics_residual(p, q, v, a, u),
        violation=violation(p, q, v, a, u),
        evaluated_cost=cost(p, q, v, a, u),
        active_bounds=active_bounds(p, q, v, a, u) if np.all(np.isfinite(q)) else 0,
        **extra,
    )


def transcribe(p: Instance):
    """The NLP for casadi: x = (q_0..q_N, v_0..v_N, a_0..a_{N-1}, u_0..u_{N-1}), g = 0 for the initial state,
    the Euler steps and u − RNEA, the boxes as bounds on x. Returns (nlp, lbx, ubx, ng, split)."""
    N, n, dt = p.N, p.model.nv, p.dt
    nq = (N + 1) * n
    x = ca.SX.sym("x", 2 * nq + 2 * N * n)
    # casadi reshapes column-major: (n, N+1) matrices, stage i is column i
    Q = ca.reshape(x[:nq], n, N + 1)
    V = ca.reshape(x[nq : 2 * nq], n, N + 1)
    A = ca.reshape(x[2 * nq : 2 * nq + N * n], n, N)
    U = ca.reshape(x[2 * nq + N * n :], n, N)

    def wsq(weight, e):
        return ca.sumsqr(ca.DM(np.sqrt(weight)) * e)

    J = 0
    for i in range(N):
        J += (
            0.5
            * dt
            * (
                wsq(p.w_q, Q[:, i] - p.q_ref)
                + wsq(p.w_v, V[:, i])
                + wsq(p.w_a, A[:, i])
                + wsq(p.w_u, U[:, i] - p.u_ref)
            )
        )
    J += 0.5 * (wsq(p.w_qN, Q[:, N] - p.q_ref) + wsq(p.w_vN, V[:, N]))
    rnea = p.model.rnea.map(N)
    g = ca.vertcat(
        Q[:, 0] - p.q0,
        V[:, 0] - p.v0,
        ca.vec(Q[:, 1:] - Q[:, :-1] - dt * V[:, :-1]),
        ca.vec(V[:, 1:] - V[:, :-1] - dt * A),
        ca.vec(U - rnea(Q[:, :N], V[:, :N], A)),
    )
    (q_lo, q_hi), (v_lo, v_hi), (u_lo, u_hi) = _stage_bounds(p)
    a_inf = np.full((N, n), INF)
    lbx = np.concatenate([q_lo.ravel(), v_lo.ravel(), -a_inf.ravel(), u_lo.ravel()])
    ubx = np.concatenate([q_hi.ravel(), v_hi.ravel(), a_inf.ravel(), u_hi.ravel()])

    def split(z):
        z = np.asarray(z, dtype=float).ravel()
        return (
            z[:nq].reshape(N + 1, n),
            z[nq : 2 * nq].reshape(N + 1, n),
            z[2 * nq : 2 * nq + N * n].reshape(N, n),
            z[2 * nq + N * n :].reshape(N, n),
        )

    return {"x": x, "f": J, "g": g}, lbx, ubx, g.numel(), split


def initial_guess(p: Instance):
    """kido's initial iterate (Solver.reset): q_i = q̄, v_i = v̄, a_i = 0, u_i = 0."""
    N, n = p.N, p.model.nv
    return np.tile(p.q0, (N + 1, 1)), np.tile(p.v0, (N + 1, 1)), np.zeros((N, n)), np.zeros((N, n))


def solve_ipopt(p: Instance, options=None, guess=None) -> OracleResult:
    """Ipopt with the exact Hessian (casadi's automatic differentiation of the symbolic RNEA) at tol 1e-10, no
    acceptable-level termination. status: Ipopt's return_status ("Solve_Succeeded",
    "Infeasible_Problem_Detected", "Maximum_Iterations_Exceeded", "Restoration_Failed", ...)."""
    nlp, lbx, ubx, ng, split = transcribe(p)
    opts = {"ipopt." + k: v for k, v in (IPOPT_OPTIONS | (options or {})).items()}
    opts |= {"print_time": False, "error_on_fail": False}
    solver = ca.nlpsol("oracle", "ipopt", nlp, opts)
    guess = guess if guess is not None else initial_guess(p)
    x0 = np.concatenate([np.ravel(x) for x in guess])
    start = time.perf_counter()
    sol = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=np.zeros(ng), ubg=np.zeros(ng))
    elapsed = time.perf_counter() - start
    stats = solver.stats()
    status = stats["return_status"]
    q, v, a, u = split(sol["x"])
    return _finish(
        p,
        "ipopt",
        status,
        status == "Solve_Succeeded",
        float(sol["f"]),
        stats["iter_count"],
        elapsed,
        q,
        v,
        a,
        u,
        reason=status,
    )


# ---------------------------------------------------------------------------------------------------------------
# kido


def kido_problem(p: Instance, robot=None):
    """The instance as a kido.Problem: the costs as in transcribe(), the boxes as kido's constraints (running
    ones stage by stage when they start after stage 0)."""
    import kido

    robot = robot if robot is not None else p.model.kido_robot()
    problem = kido.Problem(robot, T=p.T, N=p.N)
    problem.set_initial_state(q0=p.q0, v0=p.v0)
    problem.add_running_cost(kido.ConfigurationCost(robot, p.w_q, p.q_ref))
    problem.add_running_cost(kido.VelocityCost(robot, p.w_v))
    problem.add_running_cost(kido.AccelerationCost(robot, p.w_a))
    problem.add_running_cost(kido.TorqueCost(robot, p.w_u, p.u_ref))
    problem.add_terminal_cost(kido.ConfigurationCost(robot, p.w_qN, p.q_ref))
    problem.add_terminal_cost(kido.VelocityCost(robot, p.w_vN))
    if np.isfinite(p.u_lower).any() or np.isfinite(p.u_upper).any():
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


def solve_kido(p: Instance, options=None) -> OracleResult:
    """kido's Solver with its default options (or `options`: a dict of SolverOptions attributes)."""
    import kido

    solver_options = kido.SolverOptions()
    for key, value in (options or {}).items():
        setattr(solver_options, key, value)
    solver = kido.Solver(kido_problem(p), solver_options)
    start = time.perf_counter()
    r = solver.solve()
    elapsed = time.perf_counter() - start
    h = r.history
    tail = slice(max(0, len(h["step_size"]) - 10), None)
    extra = {
        "solve_time_ms": float(r.solve_time_ms),
        "barrier": float(r.barrier),
        "max_violation": float(r.max_violation),
        "primal_residual": float(r.primal_residual),
        "dual_residual": float(r.dual_residual),
        # the last 10 iterations: what a failure looks like
        "last_step_sizes": [float(x) for x in h["step_size"][tail]],
        "last_dual_step_sizes": [float(x) for x in h["step_size_dual"][tail]],
        "last_kkt_errors": [float(x) for x in h["kkt_error"][tail]],
        "last_barriers": [float(x) for x in h["barrier"][tail]],
        "min_kkt_error": float(np.min(h["kkt_error"])) if len(h["kkt_error"]) else float("nan"),
        "exact_hessian_iterations": int(np.sum(h["exact_hessian"])),
    }
    return _finish(
        p,
        "kido",
        r.status,
        bool(r.converged),
        r.cost,
        r.iterations,
        elapsed,
        np.array(r.q),
        np.array(r.v),
        np.array(r.a),
        np.array(r.u),
        reason=r.reason,
        kkt_error=float(r.kkt_error),
        extra=extra,
    )


# ---------------------------------------------------------------------------------------------------------------
# Comparison

COST_RTOL = 1e-6
#: what a "converged" result must satisfy in the oracle's own evaluation
FEASIBILITY_TOL = 1e-6

#: class → (meaning, whether kido meets the issue's criterion on it; None: no requirement)
CLASSES = {
    "same_optimum": ("both converged, costs within 1e-6 relative", True),
    "kido_better": ("both converged, kido's cost lower by more than 1e-6 relative", True),
    "kido_worse": (
        "both converged, kido's cost higher by more than 1e-6 relative (another local optimum)",
        False,
    ),
    "kido_invalid": ("kido says converged but its trajectory violates the dynamics or a box (> 1e-6)", False),
    "kido_failed": ("Ipopt solved, kido did not converge", False),
    "both_infeasible": ("Ipopt detected infeasibility, kido reports 'infeasible'", True),
    "kido_missed_infeasible": ("Ipopt detected infeasibility, kido reports something else", False),
    "ipopt_failed_kido_converged": ("Ipopt failed otherwise (not infeasible), kido converged", None),
    "ipopt_failed_kido_failed": ("Ipopt failed otherwise (not infeasible), kido did not converge", None),
}


@dataclass
class Comparison:
    instance: Instance
    ipopt: OracleResult
    kido: OracleResult
    cls: str
    relative_cost_difference: float
    #: diagnose()'s findings, filled by run_suite for kido_failed / kido_worse
    diagnosis: dict = field(default_factory=dict)

    @property
    def passes(self):
        return CLASSES[self.cls][1]

    def line(self):
        k, i = self.kido, self.ipopt
        text = (
            f"seed {self.instance.seed:4d} {self.instance.kind:16s} {self.cls:28s} ipopt {i.status} "
            f"J={i.cost:.10g} ({i.iterations} it) | kido {k.status} J={k.cost:.10g} ({k.iterations} it, "
            f"kkt {k.kkt_error:.1e}, viol {k.violation:.1e}) active {i.active_bounds}"
        )
        if np.isfinite(self.relative_cost_difference):
            text += f" rel {self.relative_cost_difference:+.2e}"
        return text

    def to_json(self):
        return {
            "seed": self.instance.seed,
            "kind": self.instance.kind,
            "class": self.cls,
            "passes": self.passes,
            "relative_cost_difference": _jsonable(self.relative_cost_difference),
            "instance": self.instance.to_json(),
            "ipopt": self.ipopt.summary(),
            "kido": self.kido.summary(),
            "diagnosis": self.diagnosis,
        }


def classify(ipopt: OracleResult, kido: OracleResult):
    """(class, relative cost difference (J_kido − J_ipopt) / max(|J_ipopt|, 1e-12), nan when undefined)."""
    rel = float("nan")
    kido_valid = (
        kido.success and kido.dynamics_residual <= FEASIBILITY_TOL and kido.violation <= FEASIBILITY_TOL
    )
    if ipopt.status == "Solve_Succeeded":
        if not kido.success:
            return "kido_failed", rel
        rel = (kido.evaluated_cost - ipopt.evaluated_cost) / max(abs(ipopt.evaluated_cost), 1e-12)
        if not kido_valid:
            return "kido_invalid", rel
        if abs(rel) <= COST_RTOL:
            return "same_optimum", rel
        return ("kido_better" if rel < 0 else "kido_worse"), rel
    if ipopt.status == "Infeasible_Problem_Detected":
        return ("both_infeasible" if kido.status == "infeasible" else "kido_missed_infeasible"), rel
    if kido_valid:
        return "ipopt_failed_kido_converged", rel
    return "ipopt_failed_kido_failed", rel


def compare(p: Instance, kido_options=None, ipopt_options=None) -> Comparison:
    ipopt = solve_ipopt(p, ipopt_options)
    kido = solve_kido(p, kido_options)
    cls, rel = classify(ipopt, kido)
    return Comparison(p, ipopt, kido, cls, rel)


def diagnose(c: Comparison, max_iterations=3000) -> dict:
    """For a kido failure or a worse optimum: Ipopt warm-started at kido's final iterate (does it stay, i.e. is
    kido's point a local optimum, or where does it go), and kido again with a large iteration limit."""
    k = c.kido
    out = {}
    if np.all(np.isfinite(k.q)):
        i = solve_ipopt(c.instance, guess=(k.q, k.v, k.a, k.u))
        out["ipopt_from_kido"] = {
            "status": i.status,
            "cost": i.cost,
            "iterations": i.iterations,
            "moved": float(max(np.abs(i.q - k.q).max(), np.abs(i.u - k.u).max())),
        }
    if k.status == "max_iterations":
        longer = solve_kido(c.instance, {"max_iterations": max_iterations})
        out["kido_longer"] = {
            "status": longer.status,
            "cost": longer.cost,
            "iterations": longer.iterations,
            "kkt_error": longer.kkt_error,
        }
    return out


def kido_passes(c: Comparison) -> bool:
    """The issue's criterion on one instance: True / False, or None where Ipopt neither solved nor detected
    infeasibility (no requirement)."""
    return c.passes


# ---------------------------------------------------------------------------------------------------------------
# CLI


def _fmt(x):
    return f"{x:.10g}" if isinstance(x, float) else str(x)


def _median(xs):
    return statistics.median(xs) if xs else float("nan")


def summarise(comparisons, out=None):
    """Prints the counts per class, statuses, per-kind results, iterations and times, and a line per
    disagreement; returns the counts."""
    out = out if out is not None else sys.stdout
    total = len(comparisons)
    print(f"\n{total} instances; classes (kido vs Ipopt):", file=out)
    counts = {cls: sum(c.cls == cls for c in comparisons) for cls in CLASSES}
    for cls, (meaning, ok) in CLASSES.items():
        mark = {True: "pass", False: "FAIL", None: "  - "}[ok]
        print(f"  {counts[cls]:4d}  {mark}  {cls:28s} {meaning}", file=out)
    required = [c for c in comparisons if c.passes is not None]
    print(
        f"  kido meets the criterion on {sum(bool(c.passes) for c in required)}/{len(required)} instances "
        f"where Ipopt solved or detected infeasibility",
        file=out,
    )
    ipopt_status = {}
    for c in comparisons:
        ipopt_status[c.ipopt.status] = ipopt_status.get(c.ipopt.status, 0) + 1
    kido_status = {}
    for c in comparisons:
        kido_status[c.kido.status] = kido_status.get(c.kido.status, 0) + 1
    print(f"  Ipopt statuses: {ipopt_status}", file=out)
    print(f"  kido statuses:  {kido_status}", file=out)
    expected = {}
    for c in comparisons:
        key = (c.instance.expected, c.ipopt.status)
        expected[key] = expected.get(key, 0) + 1
    print(
        f"  by construction → Ipopt: { {f'{a} → {b}': n for (a, b), n in sorted(expected.items())} }",
        file=out,
    )
    kinds = sorted({c.instance.kind for c in comparisons})
    print("  per kind (pass/required):", file=out)
    for kind in kinds:
        subset = [c for c in comparisons if c.instance.kind == kind]
        req = [c for c in subset if c.passes is not None]
        classes = {}
        for c in subset:
            classes[c.cls] = classes.get(c.cls, 0) + 1
        print(f"    {kind:16s} {sum(bool(c.passes) for c in req):3d}/{len(req):<3d} {classes}", file=out)
    for name in ("kido", "ipopt"):
        results = [getattr(c, name) for c in comparisons]
        ok = [r for r in results if r.success]
        its = [r.iterations for r in ok]
        print(
            f"  {name:5s}: converged {len(ok)}/{total}; iterations of converged solves: median "
            f"{_median(its)}, worst {max(its) if its else 'n/a'}; time: median {1e3 * _median([r.time_s for r in ok]):.1f}"
            f" ms (converged), {1e3 * _median([r.time_s for r in results]):.1f} ms (all), total "
            f"{sum(r.time_s for r in results):.1f} s",
            file=out,
        )
    disagreements = [c for c in comparisons if c.passes is not True]
    if disagreements:
        print(f"\ndisagreements and unchecked instances ({len(disagreements)}):", file=out)
        for c in disagreements:
            print("  " + c.line(), file=out)
            k = c.kido
            print(
                f"       kido reason: {k.reason}; barrier {k.extra['barrier']:.1e}, last steps "
                f"{', '.join(f'{x:.1e}' for x in k.extra['last_step_sizes'][-5:])}, last kkt "
                f"{', '.join(f'{x:.1e}' for x in k.extra['last_kkt_errors'][-3:])}; expected {c.instance.expected}",
                file=out,
            )
            for key, d in c.diagnosis.items():
                print(f"       {key}: " + ", ".join(f"{a} {_fmt(b)}" for a, b in d.items()), file=out)
    return counts


def run_suite(seeds, kido_options=None, progress=None, diagnose_failures=True, ipopt_options=None):
    comparisons = []
    for seed in seeds:
        c = compare(make_instance(seed), kido_options, ipopt_options)
        if diagnose_failures and c.cls in ("kido_failed", "kido_worse", "kido_invalid"):
            c.diagnosis = diagnose(c)
        comparisons.append(c)
        if progress is not None:
            print(c.line(), file=progress, flush=True)
    return comparisons


def _parse_ipopt_options(parser, flag, items):
    options = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            parser.error(f"{flag} takes KEY=VALUE, got {item!r}")
        for convert in (int, float, str):
            try:
                options[key] = convert(value)
                break
            except ValueError:
                pass
    return options


def compare_ipopt_variant(seeds, reference_options, variant_options, out=None):
    """Ipopt with variant_options against Ipopt with reference_options, by kido's criterion: on the instances
    the reference solves, does the variant converge to the same cost (COST_RTOL) or a lower one? Prints and
    returns {kind: (solved by the reference, variant meets, variant worse, variant better)}."""
    out = out if out is not None else sys.stdout
    counts = {}
    for seed in seeds:
        p = make_instance(seed)
        reference = solve_ipopt(p, reference_options or None)
        if reference.status != "Solve_Succeeded":
            continue
        variant = solve_ipopt(p, variant_options)
        solved, meets, worse, better = counts.get(p.kind, (0, 0, 0, 0))
        ok = variant.status == "Solve_Succeeded" and variant.cost <= reference.cost * (1 + COST_RTOL) + 1e-12
        lower = ok and variant.cost < reference.cost * (1 - COST_RTOL)
        counts[p.kind] = (solved + 1, meets + ok, worse + (not ok), better + lower)
    print(
        f"Ipopt {variant_options} against Ipopt {reference_options or 'defaults'} (oracle's options under both):",
        file=out,
    )
    for kind, (solved, meets, worse, better) in sorted(counts.items()):
        print(f"  {kind:17s} meets {meets}/{solved}  (worse {worse}, better {better})", file=out)
    return counts


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    suite_cli.add_suite_arguments(parser, "write every instance, both results and the class here")
    parser.add_argument(
        "--no-diagnose",
        action="store_true",
        help="skip re-solving kido's failures (Ipopt from kido's iterate, kido with 3000 iterations)",
    )
    parser.add_argument(
        "--kind", choices=sorted(set(KIND_BY_DIGIT.values())), help="only the seeds of this kind (seed %% 10)"
    )
    parser.add_argument(
        "--ipopt-option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="an Ipopt option over the oracle's (repeatable), e.g. bound_mult_init_method=mu-based: on the "
        "nonconvex must_fall kind another local optimum is then Ipopt's",
    )
    parser.add_argument(
        "--ipopt-variant",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="instead of kido: Ipopt with this option (repeatable) against Ipopt without it, by the same "
        "local-optimum criterion (how often Ipopt's own optimum moves when one of its options changes)",
    )
    args = parser.parse_args(argv)
    seeds = [
        s for s in range(args.seed, args.seed + args.instances) if args.kind in (None, KIND_BY_DIGIT[s % 10])
    ]
    ipopt_options = _parse_ipopt_options(parser, "--ipopt-option", args.ipopt_option)
    start = time.perf_counter()
    if args.ipopt_variant:
        variant = ipopt_options | _parse_ipopt_options(parser, "--ipopt-variant", args.ipopt_variant)
        compare_ipopt_variant(seeds, ipopt_options, variant)
        print(f"\nwall time {time.perf_counter() - start:.1f} s", flush=True)
        return 0
    options = suite_cli.kido_options(args)
    comparisons = run_suite(
        seeds,
        options,
        progress=None if args.quiet else sys.stdout,
        diagnose_failures=not args.no_diagnose,
        ipopt_options=ipopt_options or None,
    )
    counts = summarise(comparisons)
    print(f"\nwall time {time.perf_counter() - start:.1f} s", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(
                {
                    "seeds": [int(s) for s in seeds],
                    "counts": counts,
                    "ipopt_options": IPOPT_OPTIONS | ipopt_options,
                    "instances": [c.to_json() for c in comparisons],
                },
                f,
                indent=1,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
