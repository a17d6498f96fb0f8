# kido is imported where it is used, so that tests that do not need its compiled core (test_mujoco_sim.py)
# also run where it is not installed.
import numpy as np
import pytest


@pytest.fixture(scope="session")
def robot():
    import kido

    return kido.robots.load("panda")


@pytest.fixture(scope="session")
def urdf_path():
    import kido

    return kido.robots.urdf_path("panda")


def solve_reaching(robot, seed, N=50, line_search=True, threads=1, max_iterations=300, tol=1e-8, switch=True):
    import kido
    from kido import paper

    q0, v0 = paper.random_initial_state(robot, np.random.default_rng(seed))
    problem = paper.reaching_problem(robot, q0, v0, T=1.0, N=N)
    options = kido.SolverOptions()
    options.line_search = line_search
    options.switch_to_exact_hessian = switch
    options.threads = threads
    options.max_iterations = max_iterations
    options.kkt_tolerance = tol
    solver = kido.Solver(problem, options)
    return problem, solver, solver.solve()
