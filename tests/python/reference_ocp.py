"""An independent reference for kido's inequality constraints: the discretised optimal-control problem of a
2-link planar arm written out in numpy and solved with scipy's SLSQP, the dynamics from pinocchio's Python API.

The discretisation is kido's (README; Katayama & Ohtsuka 2021), stages i = 0..N-1, Δτ = T / N:

    q_0 = q̄,  v_0 = v̄,  q_{i+1} = q_i + Δτ v_i,  v_{i+1} = v_i + Δτ a_i,  u_i = RNEA(q_i, v_i, a_i)
    J = Σ_i Δτ [½|q_i − q_ref|²_Wq + ½|v_i|²_Wv + ½|a_i|²_Wa + ½|u_i − u_ref|²_Wu] + ½|q_N − q_ref|²_WqN + ½|v_N|²_WvN
    u_lo ≤ u_i ≤ u_hi, v_lo ≤ v_i ≤ v_hi (i = 0..N-1),  q_lo ≤ q_i ≤ q_hi (i = 0..N)

SLSQP works on w = (a, u): q and v are eliminated through the (linear) Euler steps, exactly; the inverse
dynamics stay equality constraints, the torque limits are bounds on u, the velocity and position limits linear
inequalities. SLSQP stops at ~1e-8 in the cost, which leaves ~1e-3 errors in u on this flat problem; Newton's
method on the KKT conditions of the full problem in (q, v, a, u), with SLSQP's active set, then polishes the
solution to stationarity ~1e-14 (_polish), and _kkt_check certifies it (multipliers' signs, second order).
"""

from dataclasses import dataclass, field, replace

import numpy as np
import pinocchio as pin
from scipy.linalg import null_space
from scipy.optimize import minimize


def _link(name, mass, length):
    """A slender rod hanging along −z from its joint, rotating about y (gravity −z acts in the plane of motion)."""
    i_perp = mass * length**2 / 12.0
    return f"""
  <link name="{name}">
    <inertial>
      <origin xyz="0 0 {-length / 2}" rpy="0 0 0"/>
      <mass value="{mass}"/>
      <inertia ixx="{i_perp}" ixy="0" ixz="0" iyy="{i_perp}" iyz="0" izz="{1e-3 * mass}"/>
    </inertial>
  </link>"""


LINK_LENGTHS = (0.5, 0.4)
LINK_MASSES = (1.0, 0.8)
#: The URDF's joint limits (the defaults of kido.PositionLimits); the velocity and effort attributes are only
#: URDF metadata, the limits of the reference problem are in TwoLinkProblem.
URDF_POSITION_LIMITS = (np.array([-2.0, -2.5]), np.array([2.0, 2.5]))

TWO_LINK_URDF = f"""<?xml version="1.0"?>
<robot name="two_link_arm">
  <link name="base"/>{_link("link1", LINK_MASSES[0], LINK_LENGTHS[0])}{_link("link2", LINK_MASSES[1], LINK_LENGTHS[1])}
  <link name="tip"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="{URDF_POSITION_LIMITS[0][0]}" upper="{URDF_POSITION_LIMITS[1][0]}" effort="100" velocity="10"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 {-LINK_LENGTHS[0]}" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="{URDF_POSITION_LIMITS[0][1]}" upper="{URDF_POSITION_LIMITS[1][1]}" effort="100" velocity="10"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="0 0 {-LINK_LENGTHS[1]}" rpy="0 0 0"/>
  </joint>
</robot>
"""


def two_link_model():
    return pin.buildModelFromXML(TWO_LINK_URDF)


def gravity_torque(model, q):
    return pin.computeGeneralizedGravity(model, model.createData(), np.asarray(q, dtype=float)).copy()


@dataclass
class TwoLinkProblem:
    """A reaching task: from rest hanging down (q̄ = 0, v̄ = 0) to q_ref in T = 1 s, against gravity."""

    T: float = 1.0
    N: int = 20
    q0: np.ndarray = field(default_factory=lambda: np.zeros(2))
    v0: np.ndarray = field(default_factory=lambda: np.zeros(2))
    q_ref: np.ndarray = field(default_factory=lambda: np.array([1.0, -0.5]))
    w_q: np.ndarray = field(default_factory=lambda: np.array([10.0, 10.0]))
    w_v: np.ndarray = field(default_factory=lambda: np.array([0.1, 0.1]))
    w_a: np.ndarray = field(default_factory=lambda: np.array([1e-3, 1e-3]))
    w_u: np.ndarray = field(default_factory=lambda: np.array([1e-2, 1e-2]))
    w_qN: np.ndarray = field(default_factory=lambda: np.array([100.0, 100.0]))
    w_vN: np.ndarray = field(default_factory=lambda: np.array([10.0, 10.0]))
    #: u_ref: the gravity torque at q_ref when None.
    u_ref: np.ndarray = None
    u_lower: np.ndarray = field(default_factory=lambda: np.array([-8.0, -1.8]))
    u_upper: np.ndarray = field(default_factory=lambda: np.array([8.0, 1.8]))
    v_lower: np.ndarray = field(default_factory=lambda: np.array([-2.0, -1.5]))
    v_upper: np.ndarray = field(default_factory=lambda: np.array([2.0, 1.5]))
    #: On q_0..q_N (running and terminal); tighter than the URDF's on joint 1, whose q_ref (1.0) is out of reach.
    q_lower: np.ndarray = field(default_factory=lambda: np.array([-2.0, -2.5]))
    q_upper: np.ndarray = field(default_factory=lambda: np.array([0.9, 2.5]))

    @property
    def dt(self):
        return self.T / self.N

    def without_bounds(self):
        inf = np.full(2, np.inf)
        return replace(self, u_lower=-inf, u_upper=inf, v_lower=-inf, v_upper=inf, q_lower=-inf, q_upper=inf)


@dataclass
class ReferenceSolution:
    q: np.ndarray  # (N+1, nq)
    v: np.ndarray  # (N+1, nv)
    a: np.ndarray  # (N, nv)
    u: np.ndarray  # (N, nv)
    cost: float
    success: bool
    #: the KKT conditions were refined by Newton's method on SLSQP's active set (see _polish)
    polished: bool
    message: str
    iterations: int
    #: max |residual| of the initial-state, Euler and inverse-dynamics equalities
    dynamics_residual: float
    #: largest violation of any bound (0 when all hold)
    bound_violation: float
    #: inf-norm of ∇J − Jᵀ_eq λ − μ, with λ and the active bounds' μ fitted by least squares
    stationarity: float
    #: smallest multiplier of an active bound with the sign the KKT conditions require (>= 0 at an optimum)
    min_active_multiplier: float
    #: smallest eigenvalue of the Lagrangian's Hessian on the tangent space of the active constraints (> 0: a
    #: strict local minimum)
    min_reduced_curvature: float
    #: "u[i, j] upper" etc.: the bounds within 1e-7 of the solution
    active: list


class _Layout:
    """z = (q_0..q_N, v_0..v_N, a_0..a_{N-1}, u_0..u_{N-1}), row-major per stage."""

    def __init__(self, N, n):
        self.N, self.n = N, n
        self.q = slice(0, (N + 1) * n)
        self.v = slice(self.q.stop, self.q.stop + (N + 1) * n)
        self.a = slice(self.v.stop, self.v.stop + N * n)
        self.u = slice(self.a.stop, self.a.stop + N * n)
        self.size = self.u.stop

    def split(self, z):
        N, n = self.N, self.n
        return (
            z[self.q].reshape(N + 1, n),
            z[self.v].reshape(N + 1, n),
            z[self.a].reshape(N, n),
            z[self.u].reshape(N, n),
        )

    def join(self, q, v, a, u):
        return np.concatenate([np.ravel(q), np.ravel(v), np.ravel(a), np.ravel(u)])

    def index(self, block, i, j):
        return getattr(self, block).start + i * self.n + j


class _Ocp:
    def __init__(self, model, p: TwoLinkProblem):
        self.model, self.data, self.p = model, model.createData(), p
        self.n = model.nv
        self.L = _Layout(p.N, self.n)
        self.u_ref = gravity_torque(model, p.q_ref) if p.u_ref is None else np.asarray(p.u_ref, dtype=float)

    def cost(self, z):
        p, dt = self.p, self.p.dt
        q, v, a, u = self.L.split(z)
        dq, du = q - p.q_ref, u - self.u_ref
        running = dq[:-1] ** 2 @ p.w_q + v[:-1] ** 2 @ p.w_v + a**2 @ p.w_a + du**2 @ p.w_u
        return 0.5 * dt * running.sum() + 0.5 * (dq[-1] ** 2 @ p.w_qN + v[-1] ** 2 @ p.w_vN)

    def cost_gradient(self, z):
        p, dt = self.p, self.p.dt
        q, v, a, u = self.L.split(z)
        gq = dt * (q - p.q_ref) * p.w_q
        gq[-1] = (q[-1] - p.q_ref) * p.w_qN
        gv = dt * v * p.w_v
        gv[-1] = v[-1] * p.w_vN
        return self.L.join(gq, gv, dt * a * p.w_a, dt * (u - self.u_ref) * p.w_u)

    def constraints(self, z):
        """Initial state, Euler steps, inverse dynamics: (2n + 2Nn + Nn,) residuals."""
        p, dt = self.p, self.p.dt
        q, v, a, u = self.L.split(z)
        rnea = np.array([pin.rnea(self.model, self.data, q[i], v[i], a[i]) for i in range(p.N)])
        return np.concatenate(
            [
                q[0] - p.q0,
                v[0] - p.v0,
                np.ravel(q[1:] - q[:-1] - dt * v[:-1]),
                np.ravel(v[1:] - v[:-1] - dt * a),
                np.ravel(u - rnea),
            ]
        )

    def constraints_jacobian(self, z):
        p, dt, n, L = self.p, self.p.dt, self.n, self.L
        q, v, a, _ = L.split(z)
        N = p.N
        J = np.zeros((2 * n + 3 * N * n, L.size))
        eye = np.eye(n)

        def put(row, block, i, value):
            col = L.index(block, i, 0)
            J[row : row + n, col : col + n] += value

        put(0, "q", 0, eye)
        put(n, "v", 0, eye)
        for i in range(N):
            r = 2 * n + i * n
            put(r, "q", i + 1, eye)
            put(r, "q", i, -eye)
            put(r, "v", i, -dt * eye)
            r = 2 * n + N * n + i * n
            put(r, "v", i + 1, eye)
            put(r, "v", i, -eye)
            put(r, "a", i, -dt * eye)
            r = 2 * n + 2 * N * n + i * n
            # The returned arrays alias data.dtau_dq, data.dtau_dv, data.M: copy. pinocchio fills only the upper
            # triangle of M in some versions (4.0.0's binding returns it full): symmetrise from the upper one.
            dtau_dq, dtau_dv, dtau_da = (
                np.array(m, copy=True)
                for m in pin.computeRNEADerivatives(self.model, self.data, q[i], v[i], a[i])
            )
            M = np.triu(dtau_da) + np.triu(dtau_da, 1).T
            put(r, "u", i, eye)
            put(r, "q", i, -dtau_dq)
            put(r, "v", i, -dtau_dv)
            put(r, "a", i, -M)
        return J

    def bounds(self):
        p, N, n = self.p, self.p.N, self.n
        inf = np.full((N + 1, n), np.inf)
        q_lo, q_hi = np.broadcast_to(p.q_lower, (N + 1, n)), np.broadcast_to(p.q_upper, (N + 1, n))
        v_lo, v_hi = inf * -1.0, inf.copy()
        v_lo[:N], v_hi[:N] = p.v_lower, p.v_upper  # running stages only: v_N is not bounded
        a_lo, a_hi = -inf[:N], inf[:N]
        u_lo, u_hi = np.broadcast_to(p.u_lower, (N, n)), np.broadcast_to(p.u_upper, (N, n))
        return self.L.join(q_lo, v_lo, a_lo, u_lo), self.L.join(q_hi, v_hi, a_hi, u_hi)

    def rollout(self, q0, v0, a):
        """q, v from the Euler steps: affine in (q0, v0, a)."""
        p = self.p
        q, v = np.zeros((p.N + 1, self.n)), np.zeros((p.N + 1, self.n))
        q[0], v[0] = q0, v0
        for i in range(p.N):
            q[i + 1] = q[i] + p.dt * v[i]
            v[i + 1] = v[i] + p.dt * a[i]
        return q, v

    def affine_parametrisation(self):
        """z = c + P w with w = (a, u): every z satisfies the initial-state and Euler equalities exactly, the
        inverse dynamics and the bounds remain. The same problem, in 4Nn instead of ~8Nn variables: SLSQP's dense
        QP is cubic in them."""
        N, n, L = self.p.N, self.n, self.L
        zeros = np.zeros((N, n))
        c = L.join(*self.rollout(self.p.q0, self.p.v0, zeros), zeros, zeros)
        P = np.zeros((L.size, 2 * N * n))
        for k in range(N * n):
            e = np.zeros(N * n)
            e[k] = 1.0
            a = e.reshape(N, n)
            P[:, k] = L.join(*self.rollout(np.zeros(n), np.zeros(n), a), a, zeros)
            P[L.u.start + k, N * n + k] = 1.0
        return c, P


ACTIVE_TOLERANCE = 1e-7


def _kkt_check(ocp, z, lo, hi):
    """Least-squares multipliers for the equalities and the active bounds at z; the stationarity residual and
    the smallest signed bound multiplier. ∇J = Jᵀ_eq λ + Σ_active μ_j s_j e_j with s_j = +1 at a lower bound,
    −1 at an upper bound; an optimum has μ_j >= 0."""
    grad = ocp.cost_gradient(z)
    A = [ocp.constraints_jacobian(z).T]
    at_lower, at_upper = _active_bounds(z, lo, hi)
    for indices, sign in ((at_lower, 1.0), (at_upper, -1.0)):
        E = np.zeros((z.size, indices.size))
        E[indices, np.arange(indices.size)] = sign
        A.append(E)
    A = np.hstack(A)
    multipliers = np.linalg.lstsq(A, grad, rcond=None)[0]
    stationarity = float(np.abs(A @ multipliers - grad).max())
    mu = multipliers[A.shape[1] - at_lower.size - at_upper.size :]
    min_mu = float(mu.min()) if mu.size else np.inf

    names = []
    for indices, side in ((at_lower, "lower"), (at_upper, "upper")):
        for k in indices:
            for block in ("q", "v", "a", "u"):
                s = getattr(ocp.L, block)
                if s.start <= k < s.stop:
                    i, j = divmod(k - s.start, ocp.n)
                    names.append(f"{block}[{i}, {j}] {side}")
    # Second-order sufficiency: the Lagrangian's Hessian is positive definite on the tangent space of the
    # equalities and the active bounds (the null space of Aᵀ).
    lam = multipliers[: ocp.constraints_jacobian(z).shape[0]]
    Z = null_space(A.T)
    curvature = (
        float(np.linalg.eigvalsh(Z.T @ _lagrangian_hessian(ocp, z, lam) @ Z).min()) if Z.size else np.inf
    )
    return stationarity, min_mu, curvature, sorted(names)


def _active_bounds(z, lo, hi):
    """Indices of z at a lower / upper bound (within ACTIVE_TOLERANCE)."""
    at_lower = np.flatnonzero(np.isfinite(lo) & (z - lo <= ACTIVE_TOLERANCE))
    at_upper = np.flatnonzero(np.isfinite(hi) & (hi - z <= ACTIVE_TOLERANCE))
    return at_lower, at_upper


def _lagrangian_hessian(ocp, z, lam, h=1e-6):
    """∇²J − Σ λ_k ∇²c_k. ∇²J is diagonal; the inverse-dynamics rows c_i = u_i − RNEA(q_i, v_i, a_i) add
    ∇²(λ_iᵀ RNEA) in (q_i, v_i, a_i), by central differences of the analytic RNEA derivatives (the KKT residual
    itself stays exact: an inexact Hessian only slows Newton's convergence, not its limit)."""
    p, n, L, dt = ocp.p, ocp.n, ocp.L, ocp.p.dt
    N = p.N
    ones = np.ones((N + 1, n))
    hq, hv = dt * ones * p.w_q, dt * ones * p.w_v
    hq[-1], hv[-1] = p.w_qN, p.w_vN
    H = np.diag(L.join(hq, hv, dt * ones[:N] * p.w_a, dt * ones[:N] * p.w_u))
    q, v, a, _ = L.split(z)
    lam_rnea = lam[2 * n + 2 * N * n :].reshape(N, n)

    def gradient(i, x):
        d = pin.computeRNEADerivatives(ocp.model, ocp.data, x[:n], x[n : 2 * n], x[2 * n :])
        return np.concatenate([np.array(m, copy=True).T @ lam_rnea[i] for m in d])

    for i in range(N):
        x = np.concatenate([q[i], v[i], a[i]])
        block = np.zeros((3 * n, 3 * n))
        for j in range(3 * n):
            e = np.zeros(3 * n)
            e[j] = h
            block[:, j] = (gradient(i, x + e) - gradient(i, x - e)) / (2 * h)
        idx = np.concatenate([L.index(b, i, 0) + np.arange(n) for b in ("q", "v", "a")])
        H[np.ix_(idx, idx)] += 0.5 * (block + block.T)
    return H


def _polish(ocp, z, lo, hi, iterations=8, tolerance=1e-13):
    """Newton's method on the KKT conditions of the full problem with SLSQP's active bounds held fixed.
    Returns the polished z, or None if it leaves the bounds or an active bound's multiplier has the wrong
    sign (SLSQP's active set was not the optimal one)."""
    at_lower, at_upper = _active_bounds(z, lo, hi)
    active = np.concatenate([at_lower, at_upper])
    E = np.zeros((z.size, active.size))
    E[active, np.arange(active.size)] = np.concatenate([np.ones(at_lower.size), -np.ones(at_upper.size)])
    target = np.concatenate([lo[at_lower], hi[at_upper]])
    z = z.copy()
    z[active] = target
    for _ in range(iterations):
        J = ocp.constraints_jacobian(z)
        A = np.hstack([J.T, E])
        multipliers = np.linalg.lstsq(A, ocp.cost_gradient(z), rcond=None)[0]
        lam = multipliers[: J.shape[0]]
        residual = np.concatenate([ocp.cost_gradient(z) - A @ multipliers, ocp.constraints(z)])
        if np.abs(residual).max() < tolerance:
            break
        m = A.shape[1]
        K = np.block([[_lagrangian_hessian(ocp, z, lam), -A], [-A.T, np.zeros((m, m))]])
        rhs = -np.concatenate([residual[: z.size], -residual[z.size :], np.zeros(active.size)])
        z = z + np.linalg.solve(K, rhs)[: z.size]
        z[active] = target
    mu = multipliers[J.shape[0] :]
    inactive = np.setdiff1d(np.arange(z.size), active)
    if np.any(mu < 0) or np.any(z[inactive] < lo[inactive]) or np.any(z[inactive] > hi[inactive]):
        return None
    return z


def solve_with_scipy(
    problem: TwoLinkProblem = None, model=None, ftol=1e-9, maxiter=1000, polish=True
) -> ReferenceSolution:
    """SLSQP with analytic gradient and Jacobians, from the static trajectory at q̄ (a = 0, u = gravity torque
    at q̄: feasible when v̄ = 0 and that torque is within the limits). The initial-state and Euler equalities are
    eliminated (z = c + P w, w = (a, u)); the inverse dynamics are SLSQP equality constraints, the torque
    limits simple bounds on u, the velocity and position limits linear inequalities in a. The result is
    checked on the full problem in z (residuals, bounds, KKT multipliers)."""
    problem = problem if problem is not None else TwoLinkProblem()
    model = model if model is not None else two_link_model()
    ocp = _Ocp(model, problem)
    N, n, L = problem.N, ocp.n, ocp.L
    lo, hi = ocp.bounds()
    c, P = ocp.affine_parametrisation()
    rnea_rows = slice(2 * n + 2 * N * n, None)

    # Bounds on q and v become rows of P; rows with P_j = 0 (q_0, v_0: fixed) are constants, checked below.
    qv = np.zeros(L.size, dtype=bool)
    qv[L.q] = qv[L.v] = True
    movable = np.abs(P).sum(axis=1) > 0
    rows_lo = np.flatnonzero(qv & movable & np.isfinite(lo))
    rows_hi = np.flatnonzero(qv & movable & np.isfinite(hi))
    fixed = qv & ~movable
    if np.any(c[fixed] < lo[fixed]) or np.any(c[fixed] > hi[fixed]):
        raise ValueError("the initial state violates the position or velocity limits")
    G = np.vstack([P[rows_lo], -P[rows_hi]])
    g0 = np.concatenate([c[rows_lo] - lo[rows_lo], hi[rows_hi] - c[rows_hi]])

    constraints = [
        {
            "type": "eq",
            "fun": lambda w: ocp.constraints(c + P @ w)[rnea_rows],
            "jac": lambda w: ocp.constraints_jacobian(c + P @ w)[rnea_rows] @ P,
        }
    ]
    if G.shape[0]:
        constraints.append({"type": "ineq", "fun": lambda w: g0 + G @ w, "jac": lambda w: G})
    u_bounds = [(None if np.isinf(b) else b, None if np.isinf(t) else t) for b, t in zip(lo[L.u], hi[L.u])]
    u0 = np.clip(np.tile(gravity_torque(model, problem.q0), N), lo[L.u], hi[L.u])
    res = minimize(
        lambda w: ocp.cost(c + P @ w),
        np.concatenate([np.zeros(N * n), u0]),
        jac=lambda w: P.T @ ocp.cost_gradient(c + P @ w),
        method="SLSQP",
        bounds=[(None, None)] * (N * n) + u_bounds,
        constraints=constraints,
        options={"ftol": ftol, "maxiter": maxiter},
    )
    z = c + P @ res.x
    polished = _polish(ocp, z, lo, hi) if polish else None
    z = polished if polished is not None else z
    stationarity, min_mu, curvature, active = _kkt_check(ocp, z, lo, hi)
    q, v, a, u = (x.copy() for x in ocp.L.split(z))
    return ReferenceSolution(
        q=q,
        v=v,
        a=a,
        u=u,
        cost=float(ocp.cost(z)),
        success=bool(res.success),
        polished=polished is not None,
        message=str(res.message),
        iterations=int(res.nit),
        dynamics_residual=float(np.abs(ocp.constraints(z)).max()),
        bound_violation=float(max(np.max(lo - z), np.max(z - hi), 0.0)),
        stationarity=stationarity,
        min_active_multiplier=min_mu,
        min_reduced_curvature=curvature,
        active=active,
    )


if __name__ == "__main__":
    import time

    for name, p in (("constrained", TwoLinkProblem()), ("unconstrained", TwoLinkProblem().without_bounds())):
        start = time.perf_counter()
        s = solve_with_scipy(p)
        elapsed = time.perf_counter() - start
        print(
            f"{name}: {s.message} (polished: {s.polished}) after {s.iterations} iterations, {elapsed:.2f} s"
        )
        print(
            f"  cost {s.cost:.12g}, dynamics residual {s.dynamics_residual:.1e}, bound violation "
            f"{s.bound_violation:.1e}, stationarity {s.stationarity:.1e}, min mu {s.min_active_multiplier:.3g}, "
            f"min curvature {s.min_reduced_curvature:.3g}"
        )
        print(f"  |u| max {np.abs(s.u).max(axis=0)}, u range {s.u.min(axis=0)} .. {s.u.max(axis=0)}")
        print(f"  v range {s.v[:-1].min(axis=0)} .. {s.v[:-1].max(axis=0)}, q_N {s.q[-1]}, v_N {s.v[-1]}")
        print(f"  q range {s.q.min(axis=0)} .. {s.q.max(axis=0)}")
        print(f"  active ({len(s.active)}): {s.active}")
