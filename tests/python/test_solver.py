"""The IDRR solver: the paper's Fig. 2 claims, dynamic consistency with pinocchio's forward dynamics,
optimality checked by single shooting, threads, warm start, feedback gain, status reporting."""

import numpy as np
import pinocchio as pin
import pytest

import kido
from kido import paper

from conftest import solve_reaching


# Seed 10 (q̄, v̄ from numpy's default_rng(10)) is a counterexample to the paper's claim on the Panda: the
# KKT error rises once, 0.417 -> 0.902 at iteration 5 (Gauss-Newton) or 3.9 -> 18 at iteration 3 (exact
# Hessian), before converging. strict=True: if the solver changes so that the claim holds, this must be
# revisited.
MONOTONE_COUNTEREXAMPLES = {10}


@pytest.mark.parametrize(
    "seed",
    [
        pytest.param(s, marks=pytest.mark.xfail(strict=True, reason="KKT error rises once (see above)"))
        if s in MONOTONE_COUNTEREXAMPLES
        else s
        for s in range(20)
    ],
)
def test_fig2_full_newton_kkt_error_decreases_at_every_iteration(robot, seed):
    """Paper, Section IV-C: full Newton steps, no regularisation; the KKT error falls at every iteration."""
    _, _, result = solve_reaching(robot, seed, line_search=False, switch=False)
    kkt = result.history["kkt_error"]
    assert np.all(np.diff(kkt) < 0), kkt


def solve_fig2_trial(robot, seed, exact_hessian):
    q0, v0 = paper.random_initial_state(robot, np.random.default_rng(seed))
    options = kido.SolverOptions()
    options.line_search = False
    options.switch_to_exact_hessian = False  # the paper's Gauss-Newton method throughout
    options.exact_hessian = exact_hessian
    return kido.Solver(paper.reaching_problem(robot, q0, v0), options).solve()


def test_fig2_all_twenty_trials_converge(robot):
    """All 20 trials reach KKT <= 1e-8 with full Newton steps. Gauss-Newton converges linearly (up to ~200
    iterations in the hardest trial), the exact Hessian quadratically, to the same solution."""
    exact_iterations = []
    for seed in range(20):
        gauss_newton = solve_fig2_trial(robot, seed, exact_hessian=False)
        exact = solve_fig2_trial(robot, seed, exact_hessian=True)
        for result in (gauss_newton, exact):
            assert result.converged and result.kkt_error <= 1e-8, (seed, result)
        np.testing.assert_allclose(exact.q, gauss_newton.q, atol=1e-6)
        exact_iterations.append(exact.iterations)
    assert max(exact_iterations) <= 12, exact_iterations


def test_slow_gauss_newton_switches_to_the_exact_hessian(robot):
    """Default options: Gauss-Newton until it contracts slowly, then the exact Hessian. The slowest of the
    20 trials converges in far fewer iterations to the same solution; fast trials never switch."""
    pure = {seed: solve_reaching(robot, seed, switch=False)[2] for seed in range(20)}
    slowest = max(pure, key=lambda seed: pure[seed].iterations)
    assert pure[slowest].converged and pure[slowest].iterations > 100, pure[slowest].iterations
    switched = solve_reaching(robot, slowest)[2]
    assert switched.converged and switched.iterations < pure[slowest].iterations / 3
    flags = switched.history["exact_hessian"]
    first = int(np.argmax(flags))
    assert first >= 10 and np.all(flags[:first] == 0) and np.all(flags[first:] == 1), flags
    np.testing.assert_allclose(switched.q, pure[slowest].q, atol=1e-6)
    for seed, result in pure.items():
        if result.iterations <= 15:
            default = solve_reaching(robot, seed)[2]
            assert not default.history["exact_hessian"].any(), seed
            assert default.iterations == result.iterations


@pytest.mark.parametrize("seed", [0, 5, 11])
def test_line_search_converges_to_the_same_solution(robot, seed):
    _, _, full = solve_reaching(robot, seed, line_search=False)
    _, _, searched = solve_reaching(robot, seed, line_search=True)
    assert searched.converged
    np.testing.assert_allclose(searched.q, full.q, atol=1e-7)
    assert searched.cost == pytest.approx(full.cost, rel=1e-9)


def simulate(model, q0, v0, u, dt):
    """Forward Euler of (4) with pinocchio's ABA: q_{i+1} = q_i ⊕ v_i dt, v_{i+1} = v_i + aba(q_i, v_i, u_i) dt."""
    data = model.createData()
    q, v = [q0], [v0]
    for ui in u:
        a = pin.aba(model, data, q[-1], v[-1], ui)
        q.append(pin.integrate(model, q[-1], v[-1] * dt))
        v.append(v[-1] + a * dt)
    return np.array(q), np.array(v)


def test_solution_is_dynamically_consistent(robot):
    problem, _, result = solve_reaching(robot, 4, tol=1e-10)
    assert result.converged
    q, v = simulate(robot.model, problem.q0, problem.v0, result.u, problem.dt)
    # The KKT error bounds the residuals of (2)-(4); ABA's own round-off is ~1e-12. The trajectories agree
    # to that level times the amplification of 50 Euler steps (a few units with |M^-1| ~ 10).
    np.testing.assert_allclose(q, result.q, atol=1e-8)
    np.testing.assert_allclose(v, result.v, atol=1e-7)


def test_solution_is_a_stationary_point_of_the_single_shooting_cost(robot):
    """An independent oracle: with u as the only variable (pinocchio ABA rollout), the finite-difference
    gradient of the total cost vanishes at kido's torques."""
    N = 10
    problem, _, result = solve_reaching(robot, 8, N=N, tol=1e-11)
    model = robot.model
    q_ref = paper.reference_configuration(robot)
    u_ref = robot.gravity_torque(q_ref)

    def total_cost(u_flat):
        q, v = simulate(model, problem.q0, problem.v0, u_flat.reshape(N, 7), problem.dt)
        running = 0.5 * np.sum((q[:N] - q_ref) ** 2) + 0.5 * np.sum(v[:N] ** 2)
        running += 0.5e-3 * np.sum((u_flat.reshape(N, 7) - u_ref) ** 2)
        return problem.dt * running + 0.5 * np.sum((q[N] - q_ref) ** 2) + 0.5 * np.sum(v[N] ** 2)

    # ABA's M^-1 (up to ~200 on the Panda's wrist) makes the third derivative of J huge (~5e6): central
    # differences need a small step, their error is then round-off (~1e-8).
    def gradient(u_flat, eps=1e-7):
        g = np.zeros_like(u_flat)
        for j in range(u_flat.size):
            e = np.zeros_like(u_flat)
            e[j] = eps
            g[j] = (total_cost(u_flat + e) - total_cost(u_flat - e)) / (2 * eps)
        return g

    u_star = result.u.ravel()
    assert total_cost(u_star) == pytest.approx(result.cost, rel=1e-9)
    g_star = gradient(u_star)
    g_off = gradient(u_star + 0.5 * np.random.default_rng(0).standard_normal(u_star.size))
    assert np.abs(g_star).max() < 1e-6
    assert np.abs(g_star).max() < 1e-4 * np.abs(g_off).max()


def test_threads_give_the_same_iterates(robot):
    _, _, one = solve_reaching(robot, 2, N=100, threads=1)
    _, _, two = solve_reaching(robot, 2, N=100, threads=2)
    assert one.iterations == two.iterations
    np.testing.assert_allclose(two.history["kkt_error"], one.history["kkt_error"], rtol=1e-12, atol=0)
    for name in ("q", "v", "a", "u", "beta", "lam", "gamma"):
        np.testing.assert_allclose(getattr(two, name), getattr(one, name), rtol=0, atol=1e-12)


def test_warm_start_and_initial_guess(robot):
    problem, solver, first = solve_reaching(robot, 1)
    again = solver.solve()
    assert again.converged and again.iterations == 0
    # A user-given guess: the previous primal trajectories (multipliers kept) converge at once too.
    fresh = kido.Solver(problem)
    fresh.set_initial_guess(q=first.q, v=first.v, a=first.a, u=first.u)
    guessed = fresh.solve()
    assert guessed.converged and guessed.iterations < first.iterations
    with pytest.raises(ValueError, match=r"must have shape \(51, 7\)"):
        fresh.set_initial_guess(q=first.q[:-1])
    bad = first.u.copy()
    bad[3, 2] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        fresh.set_initial_guess(u=bad)
    solver.reset()
    assert solver.solve().iterations == first.iterations


def test_torque_feedback_gain_predicts_the_perturbed_solution(robot):
    """Δu_0 ≈ K_u Δx_0: re-solving from a perturbed initial state moves u_0 as the gain says. The gain is the
    exact sensitivity with the exact Hessian; the Gauss-Newton gain is only an approximation of it."""
    for exact_hessian, tolerance in ((True, 1e-3), (False, 0.2)):
        q0, v0 = paper.random_initial_state(robot, np.random.default_rng(6))
        problem = paper.reaching_problem(robot, q0, v0)
        options = kido.SolverOptions()
        options.exact_hessian = exact_hessian
        options.switch_to_exact_hessian = False
        options.kkt_tolerance = 1e-11
        solver = kido.Solver(problem, options)
        base = solver.solve()
        assert base.converged
        assert base.torque_gain.shape == (7, 14) and base.acceleration_gain.shape == (7, 14)
        dx = 1e-5 * np.random.default_rng(1).standard_normal(14)
        problem.set_initial_state(q0 + dx[:7], v0 + dx[7:])
        perturbed = solver.solve()
        assert perturbed.converged
        du = perturbed.u[0] - base.u[0]
        np.testing.assert_allclose(base.torque_gain @ dx, du, atol=tolerance * np.abs(du).max())


def test_status_reporting(robot):
    problem, solver, _ = solve_reaching(robot, 3, max_iterations=1)
    assert solver.solve().status in ("max_iterations", "converged")
    one = kido.Solver(problem)
    options = one.options
    options.max_iterations = 1
    r = one.solve()
    assert r.status == "max_iterations" and not r.converged and r.iterations == 1
    assert "maximum number of iterations" in r.reason

    # Without any torque or acceleration cost, Q_ww = B^T P B is singular at the last stage.
    singular = kido.Problem(robot, 1.0, 10)
    singular.add_terminal_cost(kido.ConfigurationCost(robot, 1.0, np.zeros(7)))
    singular.set_initial_state(np.full(7, 0.3), np.zeros(7))
    r = kido.Solver(singular).solve()
    assert r.status == "numerical_failure"
    assert "not positive definite" in r.reason


def test_options_are_validated(robot):
    problem = paper.reaching_problem(robot, np.zeros(7), np.zeros(7), N=5)
    solver = kido.Solver(problem)
    solver.options.threads = 0
    with pytest.raises(ValueError, match="threads must be >= 1"):
        solver.solve()
    options = kido.SolverOptions()
    options.kkt_tolerance = -1.0
    with pytest.raises(ValueError, match="kkt_tolerance"):
        kido.Solver(problem, options)


def test_verbose_prints_an_iteration_table(robot, capfd):
    problem = paper.reaching_problem(robot, np.full(7, 0.5), np.zeros(7), N=10)
    options = kido.SolverOptions()
    options.verbose = True
    kido.Solver(problem, options).solve()
    out = capfd.readouterr().out
    for column in ("iter", "objective", "kkt_error", "inf_pr", "inf_du", "alpha", "hess", "time[ms]"):
        assert column in out
    assert "status: converged" in out
