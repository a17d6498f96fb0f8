"""Problem and cost definitions: the reported cost is the documented sum, bad input raises ValueError."""

import numpy as np
import pinocchio as pin
import pytest

import kido
from kido import paper


def test_reported_cost_is_the_documented_sum(robot):
    q0, v0 = paper.random_initial_state(robot, np.random.default_rng(7))
    problem = paper.reaching_problem(robot, q0, v0, T=1.0, N=20)
    result = kido.Solver(problem).solve()
    assert result.converged
    q_ref = paper.reference_configuration(robot)
    u_ref = robot.gravity_torque(q_ref)
    dt = problem.dt
    running = sum(
        0.5 * np.sum((result.q[i] - q_ref) ** 2)
        + 0.5 * np.sum(result.v[i] ** 2)
        + 0.5e-3 * np.sum((result.u[i] - u_ref) ** 2)
        for i in range(20)
    )
    terminal = 0.5 * np.sum((result.q[20] - q_ref) ** 2) + 0.5 * np.sum(result.v[20] ** 2)
    assert result.cost == pytest.approx(dt * running + terminal, rel=1e-12)


def test_frame_costs_reach_their_targets(robot):
    q_start = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
    target_q = np.array([0.4, 0.2, -0.3, -1.6, 0.2, 2.0, 0.5])
    target = robot.frame_placement(target_q, "panda_hand")
    for cost in (
        kido.FramePositionCost(robot, "panda_hand", 1e3, target[:3, 3]),
        kido.FramePlacementCost(robot, "panda_hand", 1e3, pin.SE3(target)),
    ):
        problem = kido.Problem(robot, 1.0, 30)
        problem.set_initial_state(q_start, np.zeros(7))
        problem.add_running_cost(kido.VelocityCost(robot, 1e-2))
        problem.add_running_cost(kido.TorqueCost(robot, 1e-4, robot.gravity_torque(q_start)))
        problem.add_terminal_cost(cost)
        problem.add_terminal_cost(kido.VelocityCost(robot, 1.0))
        result = kido.Solver(problem).solve()
        assert result.converged, result
        reached = robot.frame_placement(result.q[-1], "panda_hand")
        assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) < 5e-3
        if isinstance(cost, kido.FramePlacementCost):
            rotation_error = pin.log3(reached[:3, :3].T @ target[:3, :3])
            assert np.linalg.norm(rotation_error) < 2e-2


def test_stage_wise_references(robot):
    """A different reference per stage: the solution follows a moving target."""
    N = 20
    problem = kido.Problem(robot, 1.0, N)
    problem.set_initial_state(np.zeros(7), np.zeros(7))
    targets = [np.full(7, 0.02 * i) for i in range(N)]
    for i, target in enumerate(targets):
        problem.add_running_cost(kido.ConfigurationCost(robot, 100.0, target), stage=i)
    problem.add_running_cost(kido.TorqueCost(robot, 1e-6))
    assert problem.num_running_costs(0) == 2
    result = kido.Solver(problem).solve()
    assert result.converged
    errors = [np.abs(result.q[i] - targets[i]).max() for i in range(N // 2, N)]
    assert max(errors) < 0.05


def test_weights_and_references_can_be_changed(robot):
    cost = kido.TorqueCost(robot, 1e-3)
    np.testing.assert_array_equal(cost.reference, np.zeros(7))
    cost.weight = 2.0
    np.testing.assert_array_equal(cost.weight, np.full(7, 2.0))
    cost.reference = np.ones(7)
    np.testing.assert_array_equal(cost.reference, np.ones(7))
    with pytest.raises(ValueError, match=">= 0"):
        cost.weight = -1.0
    with pytest.raises(ValueError, match="expected size 7"):
        cost.reference = np.ones(3)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda r: kido.Problem(r, 1.0, 0), "N must be >= 1"),
        (lambda r: kido.Problem(r, 0.0, 10), "horizon T must be a finite positive"),
        (lambda r: kido.Problem(r, float("nan"), 10), "horizon T must be a finite positive"),
        (
            lambda r: kido.Problem(r, 1.0, 10).set_initial_state(np.zeros(6), np.zeros(7)),
            "nq = 7, got size 6",
        ),
        (lambda r: kido.Problem(r, 1.0, 10).set_initial_state(np.zeros(7), np.full(7, np.nan)), "NaN"),
        (lambda r: kido.ConfigurationCost(r, np.ones(3), np.zeros(7)), "weight: expected size 7"),
        (lambda r: kido.ConfigurationCost(r, 1.0, np.zeros(5)), "reference"),
        (lambda r: kido.VelocityCost(r, np.full(7, np.nan)), "NaN"),
        (lambda r: kido.FramePositionCost(r, "no_such_frame", 1.0, np.zeros(3)), "unknown frame"),
        (lambda r: kido.FramePlacementCost(r, "panda_hand", 1.0, np.full((4, 4), 2.0)), "not a rotation"),
        (lambda r: kido.Problem(r, 1.0, 10).add_terminal_cost(kido.TorqueCost(r, 1.0)), "terminal stage"),
        (
            lambda r: kido.Problem(r, 1.0, 10).add_running_cost(kido.TorqueCost(r, 1.0), stage=10),
            "out of range",
        ),
    ],
)
def test_bad_problem_input_raises_value_error(robot, call, message):
    with pytest.raises(ValueError, match=message):
        call(robot)


def test_costs_are_handed_back_as_the_objects_added(robot):
    """Problem.running_costs(i) / terminal_costs: the user's own cost objects (their types, references and
    weights), so that e.g. an MPC loop can move each stage's reference; a stage out of range is a ValueError."""
    import kido

    problem = kido.Problem(robot, 0.5, 5)
    q_ref = np.full(robot.nq, 0.1)
    posture = [kido.ConfigurationCost(robot, 1.0, q_ref + 0.01 * i) for i in range(5)]
    for i, cost in enumerate(posture):
        problem.add_running_cost(cost, i)
    torque = kido.TorqueCost(robot, 1e-3)
    problem.add_running_cost(torque)
    problem.add_terminal_cost(kido.VelocityCost(robot, 2.0))
    for i in range(5):
        costs = problem.running_costs(i)
        assert [type(c).__name__ for c in costs] == ["ConfigurationCost", "TorqueCost"]
        assert np.allclose(costs[0].reference, q_ref + 0.01 * i) and np.allclose(costs[1].weight, 1e-3)
    assert [type(c).__name__ for c in problem.terminal_costs] == ["VelocityCost"]
    problem.running_costs(3)[0].reference = q_ref + 1.0  # the same object as posture[3]
    assert np.allclose(posture[3].reference, q_ref + 1.0)
    for stage in (-1, 5):
        with pytest.raises(ValueError, match="running stage"):
            problem.running_costs(stage)
