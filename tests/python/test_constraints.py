"""Inequality constraints by the primal-dual interior point method on the Panda: tight torque and velocity
limits the unconstrained optimum violates, random starts (some outside the position limits), the fixed-barrier
mode, input validation and the iteration table."""

import numpy as np
import pinocchio as pin
import pytest

import kido
from kido import paper


def limited_problem(robot, q0, v0, u_max=None, v_max=None, position_from_stage=None):
    problem = paper.reaching_problem(robot, q0, v0)
    if u_max is not None:
        problem.add_running_constraint(kido.TorqueLimits(robot, lower=-u_max, upper=u_max))
    if v_max is not None:
        problem.add_running_constraint(kido.VelocityLimits(robot, lower=-v_max, upper=v_max))
    if position_from_stage is not None:
        limits = kido.PositionLimits(robot)  # the URDF's
        for i in range(position_from_stage, problem.N):
            problem.add_running_constraint(limits, stage=i)
        problem.add_terminal_constraint(limits)
    return problem


@pytest.fixture(scope="module")
def tight(robot):
    """A reaching problem and tight limits: 60% of the unconstrained optimum's peak |u| and |v| per joint (but
    at least the gravity torque the motion needs, so the problem stays feasible)."""
    q0 = np.clip(
        np.random.default_rng(3).uniform(-1, 1, 7), robot.lower_position_limit, robot.upper_position_limit
    )
    v0 = np.zeros(7)
    free = kido.Solver(paper.reaching_problem(robot, q0, v0)).solve()
    assert free.converged
    gravity = np.max([np.abs(robot.gravity_torque(q)) for q in free.q], axis=0)
    u_max = np.maximum(0.6 * np.abs(free.u).max(axis=0), 1.2 * gravity)
    v_max = 0.6 * np.abs(free.v).max(axis=0)
    problem = limited_problem(robot, q0, v0, u_max=u_max, v_max=v_max)
    options = kido.SolverOptions()
    options.max_iterations = 300
    result = kido.Solver(problem, options).solve()
    return free, problem, result, u_max, v_max


def test_tight_limits_hold_to_1e8_and_the_kkt_error_vanishes(tight):
    free, problem, result, u_max, v_max = tight
    assert np.any(np.abs(free.u) > u_max) and np.any(np.abs(free.v[:-1]) > v_max), "limits must bind"
    assert result.converged and result.kkt_error <= 1e-8, (result.status, result.kkt_error)
    assert np.all(np.abs(result.u) <= u_max + 1e-8)
    assert np.all(np.abs(result.v[:-1]) <= v_max + 1e-8)  # running stages 0..N-1
    assert result.max_violation <= 1e-8
    # Some limits are active: the solution is not the unconstrained one moved a little.
    assert np.any(np.abs(result.u) >= u_max - 1e-6) and np.any(np.abs(result.v[:-1]) >= v_max - 1e-6)
    assert result.cost >= free.cost - 1e-12


def test_adaptive_barrier_reaches_the_monotone_optimum(tight):
    """Mehrotra's probing chooses another ε path; the optimum, the KKT conditions and the limits are the same."""
    free, problem, result, u_max, v_max = tight
    options = kido.SolverOptions()
    options.max_iterations = 300
    options.barrier_update = "adaptive"
    assert options.barrier_update == "adaptive"
    adaptive = kido.Solver(problem, options).solve()
    assert adaptive.converged and adaptive.kkt_error <= 1e-8, (adaptive.status, adaptive.kkt_error)
    assert abs(adaptive.cost - result.cost) <= 1e-6 * abs(result.cost), (adaptive.cost, result.cost)
    assert np.all(np.abs(adaptive.u) <= u_max + 1e-8) and np.all(np.abs(adaptive.v[:-1]) <= v_max + 1e-8)


@pytest.mark.parametrize("method", ["merit", "filter"])
def test_both_line_searches_reach_the_same_optimum(tight, method):
    """The filter (the default) and the l1 merit accept different steps; the optimum and the limits are the same."""
    free, problem, result, u_max, v_max = tight
    options = kido.SolverOptions()
    options.max_iterations = 300
    assert kido.SolverOptions().line_search_method == "filter"
    options.line_search_method = method
    assert options.line_search_method == method
    other = kido.Solver(problem, options).solve()
    assert other.converged and other.kkt_error <= 1e-8, (other.status, other.kkt_error)
    assert abs(other.cost - result.cost) <= 1e-6 * abs(result.cost), (other.cost, result.cost)
    assert np.all(np.abs(other.u) <= u_max + 1e-8) and np.all(np.abs(other.v[:-1]) <= v_max + 1e-8)


def test_complementarity_vanishes_with_the_barrier(tight):
    _, _, result, _, _ = tight
    barrier = result.history["barrier"]
    assert barrier[0] == pytest.approx(0.1) and result.barrier <= 1e-8
    assert np.all(np.diff(barrier) <= 0), "the monotone strategy never increases ε"
    products = np.concatenate([s * nu for s, nu in zip(result.s, result.nu)])
    slacks = np.concatenate(result.s)
    assert products.max() <= 1e-7 and slacks.min() > 0
    assert np.concatenate(result.nu).min() > 0


def test_constrained_solution_is_dynamically_consistent(robot, tight):
    """Simulating the torques through pinocchio's ABA (explicit Euler of (4)) reproduces the states."""
    _, problem, result, _, _ = tight
    model = pin.buildModelFromUrdf(kido.robots.urdf_path("panda"))
    model = pin.buildReducedModel(
        model,
        [model.getJointId(j) for j in ("panda_finger_joint1", "panda_finger_joint2")],
        pin.neutral(model),
    )
    data = model.createData()
    q, v = result.q[0].copy(), result.v[0].copy()
    for i in range(problem.N):
        a = pin.aba(model, data, q, v, result.u[i])
        np.testing.assert_allclose(a, result.a[i], atol=1e-6)
        q, v = q + problem.dt * v, v + problem.dt * a
    np.testing.assert_allclose(q, result.q[-1], atol=1e-6)


def test_a_start_outside_a_stage_zero_bound_is_reported_infeasible(robot):
    """(3) fixes q_0 and v_0 to the initial state: a bound on them at stage 0 that the start violates cannot
    hold. kido says so before iterating, naming the constraint and the stage."""
    q0 = np.clip(np.zeros(7), robot.lower_position_limit, robot.upper_position_limit)
    q0[3] = robot.upper_position_limit[3] + 0.05
    problem = paper.reaching_problem(robot, q0, np.zeros(7))
    problem.add_running_constraint(kido.PositionLimits(robot))
    result = kido.Solver(problem).solve()
    assert result.status == "infeasible" and not result.converged and result.iterations == 0
    assert "violates PositionLimits at stage 0 by 0.05" in result.reason, result.reason


def held_arm(robot, torque_fraction):
    """The Panda at rest with the shoulder raised, every joint within ±0.03 rad and |v| <= 0.05 on every stage,
    and a shoulder torque box of torque_fraction times its gravity torque."""
    q0 = np.zeros(7)
    q0[1], q0[3] = 1.0, -1.5
    problem = paper.reaching_problem(robot, q0, np.zeros(7), N=20)
    tau = np.full(7, 80.0)
    tau[1] = torque_fraction * abs(robot.gravity_torque(q0)[1])
    box = kido.PositionLimits(robot, lower=q0 - 0.03, upper=q0 + 0.03)
    problem.add_running_constraint(kido.TorqueLimits(robot, lower=-tau, upper=tau))
    problem.add_running_constraint(box)
    problem.add_running_constraint(
        kido.VelocityLimits(robot, lower=np.full(7, -0.05), upper=np.full(7, 0.05))
    )
    problem.add_terminal_constraint(box)
    return problem


def test_an_arm_that_cannot_hold_itself_is_reported_infeasible(robot):
    """30% of the gravity torque cannot hold the shoulder inside the boxes: the main phase's line search stalls,
    the restoration phase minimises the violation and ends at a stationary point of it, 'infeasible', naming the
    constraint that stays violated. The trajectory returned satisfies the dynamics. With 1.5x the gravity
    torque the same problem converges."""
    result = kido.Solver(held_arm(robot, 0.3)).solve()
    assert result.status == "infeasible", (result.status, result.reason)
    assert "locally infeasible" in result.reason and "stays violated on stages" in result.reason, (
        result.reason
    )
    assert result.restorations >= 1 and result.history["restoration"].max() == 1.0
    assert result.max_violation > 1e-3 and np.isfinite(result.cost)
    for i in range(20):
        np.testing.assert_allclose(result.u[i], robot.rnea(result.q[i], result.v[i], result.a[i]), atol=1e-6)
    holdable = kido.Solver(held_arm(robot, 1.5)).solve()
    assert holdable.converged, holdable.reason
    assert holdable.max_violation <= 1e-8


@pytest.mark.parametrize("seed", range(20))
def test_random_starts_converge_some_outside_the_position_limits(robot, seed):
    """q̄ in [-1, 1] (every 4th trial pushed 0.05 rad outside a joint limit), v̄ in [-1, 1], torque and
    velocity limits, and the URDF's position limits from stage 10 on (0.2 s: (3) and (4) fix q_0 and q_1, and
    the torque limits need time to bring a joint back). The trajectory starts at q̄ everywhere, so the start
    violates the position limits."""
    rng = np.random.default_rng(100 + seed)
    lo, hi = robot.lower_position_limit, robot.upper_position_limit
    q0 = np.clip(rng.uniform(-1, 1, 7), lo + 0.1, hi - 0.1)
    if seed % 4 == 0:
        joint = seed % 7
        q0[joint] = hi[joint] + 0.05
    v0 = rng.uniform(-1, 1, 7)
    problem = limited_problem(
        robot,
        q0,
        v0,
        u_max=np.array([87, 87, 87, 87, 12, 12, 12.0]),
        v_max=np.full(7, 2.0),
        position_from_stage=10,
    )
    result = kido.Solver(problem).solve()
    assert result.converged and result.kkt_error <= 1e-8, (result.status, result.iterations, result.kkt_error)
    assert np.all(result.q[10:] <= hi + 1e-8) and np.all(result.q[10:] >= lo - 1e-8)


def test_fixed_barrier_solves_the_barrier_subproblem(robot):
    """MPC use: warm-started from a solution, the fixed barrier converges to the ε = 1e-3 central path."""
    q0 = np.clip(
        np.random.default_rng(5).uniform(-1, 1, 7), robot.lower_position_limit, robot.upper_position_limit
    )
    problem = limited_problem(
        robot, q0, np.zeros(7), u_max=np.array([87, 87, 87, 87, 12, 12, 12.0]), v_max=np.full(7, 0.8)
    )
    solver = kido.Solver(problem)
    assert solver.solve().converged
    options = solver.options
    options.barrier_update = "fixed"
    options.barrier_init = 1e-3
    result = solver.solve()
    assert result.converged and result.barrier == 1e-3
    assert np.all(result.history["barrier"] == 1e-3)
    products = np.concatenate([s * nu for s, nu in zip(result.s, result.nu)])
    np.testing.assert_allclose(products, 1e-3, rtol=1e-4)  # s∘ν = ε: the central path, not the limit


def test_bad_constraint_input_raises_before_solving(robot):
    n = robot.nv
    with pytest.raises(ValueError, match="infeasible bounds at entry 2"):
        bad = np.ones(n)
        bad[2] = -2.0
        kido.TorqueLimits(robot, lower=-np.ones(n), upper=bad)
    with pytest.raises(ValueError, match="size nv"):
        kido.VelocityLimits(robot, lower=-np.ones(n + 1), upper=np.ones(n + 1))
    with pytest.raises(ValueError, match="NaN"):
        kido.AccelerationLimits(robot, lower=np.full(n, np.nan), upper=np.ones(n))
    with pytest.raises(ValueError, match="columns"):
        kido.AffineInequality(robot, np.ones((2, 3 * n)), np.ones(2))
    problem = paper.reaching_problem(robot, N=5)
    with pytest.raises(ValueError, match="terminal stage"):
        problem.add_terminal_constraint(kido.TorqueLimits(robot))
    with pytest.raises(ValueError, match="out of range"):
        problem.add_running_constraint(kido.TorqueLimits(robot), stage=5)
    with pytest.raises(ValueError, match="barrier_update"):
        kido.SolverOptions().barrier_update = "sometimes"
    with pytest.raises(ValueError, match="'merit' or 'filter'"):
        kido.SolverOptions().line_search_method = "wolfe"


def test_urdf_limits_are_the_defaults(robot):
    assert np.array_equal(kido.PositionLimits(robot).upper, robot.upper_position_limit)
    torque = kido.TorqueLimits(robot)
    assert torque.dimension == 14 and np.all(torque.upper > 0) and np.array_equal(torque.lower, -torque.upper)


def test_affine_inequality_on_the_joint_sum(robot):
    """A user-defined limit: q_1 + q_3 <= 0.5 on the terminal state (C over (q, v))."""
    q0 = np.zeros(7)
    C = np.zeros((1, 14))
    C[0, [1, 3]] = 1.0
    problem = paper.reaching_problem(robot, q0, np.zeros(7))
    problem.add_terminal_constraint(kido.AffineInequality(robot, C, np.array([0.5])))
    result = kido.Solver(problem).solve()
    assert result.converged
    assert result.q[-1][1] + result.q[-1][3] <= 0.5 + 1e-8
    assert result.q[-1][1] + result.q[-1][3] >= 0.5 - 1e-4  # active: the reference wants more


def test_verbose_table_has_the_interior_point_columns(robot, capfd):
    problem = limited_problem(robot, np.full(7, 0.3), np.zeros(7), u_max=np.full(7, 20.0))
    options = kido.SolverOptions()
    options.verbose = True
    kido.Solver(problem, options).solve()
    out = capfd.readouterr().out
    for column in ("barrier", "viol", "alpha_pr", "alpha_du", "interior point: 700 inequalities"):
        assert column in out, out


def test_no_inequalities_means_no_barrier_columns(robot):
    result = kido.Solver(paper.reaching_problem(robot, np.full(7, 0.3), np.zeros(7), N=10)).solve()
    assert result.converged and result.barrier == 0 and result.max_violation == 0
    assert not result.history["barrier"].any() and not result.history["step_size_dual"].any()
