"""kido (軌道): inverse-dynamics based optimal control for rigid-body robots.

The method of Katayama & Ohtsuka, "Efficient solution method based on inverse dynamics for optimal
control problems of rigid body systems", ICRA 2021: multiple shooting over (q, v, a, u), the inverse
dynamics as an equality constraint, the torques condensed out of the Newton system and a Riccati
recursion that exploits the sparse state equation.

    import kido
    robot = kido.robots.load("panda")          # or kido.Robot(pinocchio_model) / kido.Robot.from_urdf(path)
    problem = kido.Problem(robot, T=1.0, N=50)
    problem.add_running_cost(kido.ConfigurationCost(robot, 1.0, q_ref))
    ...
    result = kido.Solver(problem).solve()
"""

import pinocchio as _pinocchio  # noqa: F401  (registers pinocchio.Model with Boost.Python before _kido uses it)

from ._kido import (
    AccelerationCost,
    AccelerationLimits,
    AffineInequality,
    BoxConstraint,
    CenterOfMassCost,
    ConfigurationCost,
    ContactForceCost,
    ContactSet,
    ContactType,
    CostTerm,
    FrameCost,
    FramePlacementCost,
    FrameVelocityCost,
    FramePositionCost,
    Inequality,
    MPC,
    MPCOptions,
    MPCUpdateStats,
    PositionLimits,
    Problem,
    Robot,
    Solver,
    SolverOptions,
    SolverResult,
    StageVariable,
    TangentCost,
    TorqueCost,
    TorqueLimits,
    VelocityCost,
    VelocityLimits,
    contact_inverse_dynamics,
    contact_inverse_dynamics_derivatives,
    contact_jacobian,
    contact_residual,
    contact_residual_derivatives,
    simd_instruction_set,
)
from . import legged, paper, robots
from ._paths import cmake_prefix_path

__version__ = "0.1.0"

__all__ = [
    "AccelerationCost",
    "AccelerationLimits",
    "AffineInequality",
    "BoxConstraint",
    "CenterOfMassCost",
    "ConfigurationCost",
    "ContactForceCost",
    "ContactSet",
    "ContactType",
    "CostTerm",
    "FrameCost",
    "FramePlacementCost",
    "FrameVelocityCost",
    "FramePositionCost",
    "Inequality",
    "MPC",
    "MPCOptions",
    "MPCUpdateStats",
    "PositionLimits",
    "Problem",
    "Robot",
    "Solver",
    "SolverOptions",
    "SolverResult",
    "StageVariable",
    "TangentCost",
    "TorqueCost",
    "TorqueLimits",
    "VelocityCost",
    "VelocityLimits",
    "cmake_prefix_path",
    "legged",
    "contact_inverse_dynamics",
    "contact_inverse_dynamics_derivatives",
    "contact_jacobian",
    "contact_residual",
    "contact_residual_derivatives",
    "paper",
    "robots",
    "simd_instruction_set",
]
