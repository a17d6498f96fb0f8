"""kido demo: the paper's Fig. 2 set-up on the 7-DOF Panda arm (fingers locked).

T = 1 s, N = 50, Qq = Qv = I, Qu = 0.001 I, q_ref = [0, π/2, 0, π/2, 0, π/2, 0] clipped into the joint range,
u_ref = gravity torque at q_ref, random (q̄, v̄) with q̄ in [-1, 1] and v̄ in [-10, 10]. Prints the iteration
table and writes a plot of the KKT error per iteration and of the joint trajectories.

    python examples/arm_reaching.py [--seed 0] [--full-newton] [--threads 1] [--limits] [--out out/arm_reaching.png]

--limits adds hard limits (interior point): the URDF's joint position limits from stage 10 on and at the
end, |v| <= 2 rad/s from stage 10 on (v̄ itself may exceed it), and torques within 40% of the URDF's effort
limits, which the unconstrained motion exceeds.
"""

import argparse
import os

import numpy as np

import kido
from kido import paper
from kido.plot import plot_solve


def add_limits(robot, problem, first_stage=10):
    """The first stages are pinned by the initial state (v̄ up to 10 rad/s): limits on q and v start later."""
    torque = kido.TorqueLimits(robot)
    problem.add_running_constraint(
        kido.TorqueLimits(robot, lower=0.4 * torque.lower, upper=0.4 * torque.upper)
    )
    position, velocity = (
        kido.PositionLimits(robot),
        kido.VelocityLimits(robot, lower=np.full(7, -2.0), upper=np.full(7, 2.0)),
    )
    for i in range(first_stage, problem.N):
        problem.add_running_constraint(position, stage=i)
        problem.add_running_constraint(velocity, stage=i)
    problem.add_terminal_constraint(position)


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the random initial state")
    parser.add_argument("--full-newton", action="store_true", help="full Newton steps, as in the paper")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--limits", action="store_true", help="position, velocity and torque limits")
    parser.add_argument("--out", default=os.path.join("out", "arm_reaching.png"))
    args = parser.parse_args()

    robot = kido.robots.load("panda")
    q0, v0 = paper.random_initial_state(robot, np.random.default_rng(args.seed))
    problem = paper.reaching_problem(robot, q0, v0, T=1.0, N=50)
    if args.limits:
        add_limits(robot, problem)

    options = kido.SolverOptions()
    options.verbose = True
    options.threads = args.threads
    options.line_search = not args.full_newton
    result = kido.Solver(problem, options).solve()

    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    plot_solve(result, problem.dt, args.out, title="kido IDRR, Panda reaching (paper Fig. 2 set-up)")
    print(f"plot written to {args.out}")
    return 0 if result.converged else 1


if __name__ == "__main__":
    raise SystemExit(main())
