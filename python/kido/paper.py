"""The paper's experimental set-up (Katayama & Ohtsuka 2021, Section IV), shared by the demo, the tests
and the benchmarks: costs (28)/(29) on a 7-DOF arm reaching q_ref from a random initial state."""

import numpy as np

from . import robots
from ._kido import ConfigurationCost, Problem, Robot, TorqueCost, VelocityCost

#: q_ref of Section IV-C, before clipping into the joint range.
Q_REF = np.array([0.0, np.pi / 2, 0.0, np.pi / 2, 0.0, np.pi / 2, 0.0])


def reference_configuration(robot: Robot) -> np.ndarray:
    """Q_REF clipped into the robot's joint range (the Panda's joint 4 cannot reach +π/2)."""
    if robot.nv != Q_REF.size:
        raise ValueError(f"the paper's q_ref is for a 7-DOF arm; this robot has nv = {robot.nv}")
    return np.clip(Q_REF, robot.lower_position_limit, robot.upper_position_limit)


def random_initial_state(robot: Robot, rng: np.random.Generator):
    """q̄ uniform in [-1, 1] (clipped into the joint range), v̄ uniform in [-10, 10], per joint."""
    q0 = np.clip(rng.uniform(-1.0, 1.0, robot.nv), robot.lower_position_limit, robot.upper_position_limit)
    v0 = rng.uniform(-10.0, 10.0, robot.nv)
    return q0, v0


def reaching_problem(robot: Robot = None, q0=None, v0=None, T: float = 1.0, N: int = 50) -> Problem:
    """Costs (28)/(29): Qq = I, Qv = I, Qu = 0.001 I, v_ref = 0, u_ref = gravity torque at q_ref."""
    robot = robot if robot is not None else robots.load("panda")
    q_ref = reference_configuration(robot)
    u_ref = robot.gravity_torque(q_ref)
    problem = Problem(robot, T, N)
    problem.add_running_cost(ConfigurationCost(robot, 1.0, q_ref))
    problem.add_running_cost(VelocityCost(robot, 1.0))
    problem.add_running_cost(TorqueCost(robot, 1e-3, u_ref))
    problem.add_terminal_cost(ConfigurationCost(robot, 1.0, q_ref))
    problem.add_terminal_cost(VelocityCost(robot, 1.0))
    if q0 is not None or v0 is not None:
        problem.set_initial_state(
            q0 if q0 is not None else robot.neutral_configuration(),
            v0 if v0 is not None else np.zeros(robot.nv),
        )
    return problem
