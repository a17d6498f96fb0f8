"""Inequality constraints against an independent reference: the 2-link arm of reference_ocp.py solved by scipy's
SLSQP (polished by Newton's method on its active set) on the same discretised problem."""

import numpy as np
import pinocchio as pin
import pytest

import kido
from reference_ocp import TWO_LINK_URDF, TwoLinkProblem, gravity_torque, solve_with_scipy, two_link_model


@pytest.fixture(scope="module")
def problem():
    return TwoLinkProblem()


@pytest.fixture(scope="module")
def constrained(problem):
    return solve_with_scipy(problem)


@pytest.fixture(scope="module")
def unconstrained(problem):
    return solve_with_scipy(problem.without_bounds())


def kido_problem(p: TwoLinkProblem, constraints=True):
    robot = kido.Robot.from_urdf_string(TWO_LINK_URDF)
    u_ref = gravity_torque(two_link_model(), p.q_ref)
    problem = kido.Problem(robot, T=p.T, N=p.N)
    problem.set_initial_state(q0=p.q0, v0=p.v0)
    problem.add_running_cost(kido.ConfigurationCost(robot, p.w_q, p.q_ref))
    problem.add_running_cost(kido.VelocityCost(robot, p.w_v))
    problem.add_running_cost(kido.AccelerationCost(robot, p.w_a))
    problem.add_running_cost(kido.TorqueCost(robot, p.w_u, u_ref))
    problem.add_terminal_cost(kido.ConfigurationCost(robot, p.w_qN, p.q_ref))
    problem.add_terminal_cost(kido.VelocityCost(robot, p.w_vN))
    if constraints:
        problem.add_running_constraint(kido.TorqueLimits(robot, lower=p.u_lower, upper=p.u_upper))
        problem.add_running_constraint(kido.VelocityLimits(robot, lower=p.v_lower, upper=p.v_upper))
        problem.add_running_constraint(kido.PositionLimits(robot, lower=p.q_lower, upper=p.q_upper))
        problem.add_terminal_constraint(kido.PositionLimits(robot, lower=p.q_lower, upper=p.q_upper))
    return problem


def test_scipy_solution_is_a_strict_local_optimum(problem, constrained, unconstrained):
    s = constrained
    assert s.success and s.polished, s.message
    assert s.dynamics_residual < 1e-12
    assert s.bound_violation <= 1e-8
    # KKT: stationarity with least-squares multipliers, active bounds' multipliers strictly positive (strict
    # complementarity), positive curvature on the tangent space of the active constraints.
    assert s.stationarity < 1e-10
    assert s.min_active_multiplier > 1e-3
    assert s.min_reduced_curvature > 0
    kinds = {name.split("[")[0] for name in s.active}
    assert len(s.active) >= 2 and kinds == {"q", "v", "u"}, s.active
    assert "q[20, 0] upper" in s.active  # the terminal position limit

    # The dynamics hold in the forward direction too: pinocchio's ABA at scipy's torques gives its accelerations.
    model = two_link_model()
    data = model.createData()
    a = np.array([pin.aba(model, data, s.q[i], s.v[i], s.u[i]) for i in range(problem.N)])
    np.testing.assert_allclose(a, s.a, atol=1e-9)

    # Without the bounds, the optimum violates the torque and velocity limits by > 40 %, the position limit too,
    # and costs less.
    free = unconstrained
    assert free.success and free.polished and free.stationarity < 1e-10
    assert np.all(free.u.max(axis=0) > 1.4 * problem.u_upper)
    assert free.v[:-1, 0].max() > 1.4 * problem.v_upper[0]
    assert free.v[:-1, 1].min() < 1.4 * problem.v_lower[1]
    assert free.q[-1, 0] > problem.q_upper[0] + 0.05
    assert free.cost < constrained.cost - 0.5


def test_reference_discretisation_is_kidos(problem, unconstrained):
    """Without inequalities (kido's present scope) the two solvers agree: the numpy problem is kido's. Verified:
    cost to 3e-16 relative, trajectories to 4e-10 (a, u) and 9e-12 (q)."""
    options = kido.SolverOptions()
    options.kkt_tolerance = 1e-10
    result = kido.Solver(kido_problem(problem, constraints=False), options).solve()
    assert result.converged, result.reason
    assert result.cost == pytest.approx(unconstrained.cost, rel=1e-10)
    for name in ("q", "v", "a", "u"):
        np.testing.assert_allclose(getattr(result, name), getattr(unconstrained, name), rtol=0, atol=1e-8)


def test_kido_matches_scipy_on_the_constrained_two_link_arm(problem, constrained):
    """Measured: cost within 8e-11 (relative), q/v/a/u within 3e-10/3e-9/7e-8/3e-8 of the reference; the
    asserted 1e-5 (cost) and 1e-6 (trajectories) leave room for the final barrier ε = 1e-10, which moves a most
    (the reference optimum's smallest curvature on its active set is ~5e-5, the acceleration weight times Δτ)."""
    options = kido.SolverOptions()
    options.kkt_tolerance = 1e-9
    result = kido.Solver(kido_problem(problem), options).solve()
    assert result.converged, result.reason
    assert result.max_violation <= 1e-8
    assert result.cost == pytest.approx(constrained.cost, rel=1e-5)
    for name in ("q", "v", "a", "u"):
        np.testing.assert_allclose(getattr(result, name), getattr(constrained, name), rtol=0, atol=1e-6)
