"""kido example: MPC of a 7-DOF arm (the Panda) tracking a moving end-effector target in MuJoCo.

The hand's target runs around a circle (radius 15 cm, one turn per 2 s) in front of the robot; the MPC
(T = 0.5 s, N = 20, one Newton iteration per 2.5 ms period, torque limits by the interior point) sees the
target's future along its horizon: every stage's FramePositionCost follows the target at its own time.
Writes a plot of the tracking (hand against target, error), the closed-loop plots (joints, torques
against their limits, MPC time per update) and a video, and exits non-zero if the tracking error after
the first second exceeds 2 cm or a torque leaves its limits.

    python examples/arm_mpc.py [--duration 6] [--threads 1] [--no-video] [--out out/arm_mpc]
"""

import argparse
import os
import sys

import numpy as np
import pinocchio as pin

import kido
from kido import closed_loop, mpc_plots
from kido import mujoco_sim as ms

FRAME = "panda_hand_tcp"
CENTER, RADIUS, PERIOD = np.array([0.45, 0.0, 0.45]), 0.15, 2.0


def target(t: float) -> np.ndarray:
    """The hand's target at time t: a circle in the y-z plane, started from its centre over 0.5 s."""
    ramp = min(1.0, t / 0.5)
    phase = 2 * np.pi * t / PERIOD
    return (
        CENTER + ramp * RADIUS * np.array([0.0, np.sin(phase), 1.0 - np.cos(phase)]) - [0, 0, ramp * RADIUS]
    )


def build(threads: int, N: int = 20, T: float = 0.5):
    robot = kido.robots.load("panda")
    n = robot.nv
    q0 = robot.reference_configuration("default")
    problem = kido.Problem(robot, T=T, N=N)
    problem.set_initial_state(q0, np.zeros(n))
    hand = []  # one cost per stage: each follows the target at its own time
    for i in range(N):
        hand.append(kido.FramePositionCost(robot, FRAME, 2000.0, target(i * problem.dt)))
        problem.add_running_cost(hand[-1], i)
    hand.append(kido.FramePositionCost(robot, FRAME, 4000.0, target(T)))
    problem.add_terminal_cost(hand[-1])
    problem.add_running_cost(kido.ConfigurationCost(robot, 1.0, q0))  # a posture for the null space
    problem.add_running_cost(kido.VelocityCost(robot, 1.0))
    problem.add_running_cost(kido.TorqueCost(robot, 1e-3, robot.gravity_torque(q0)))
    problem.add_terminal_cost(kido.VelocityCost(robot, 10.0))
    problem.add_running_constraint(kido.TorqueLimits(robot))
    options = kido.MPCOptions()
    options.threads = threads
    mpc = kido.MPC(problem, options)

    def move_targets(t, q, v):
        for i, cost in enumerate(hand):
            cost.reference = target(t + i * problem.dt)

    urdf = kido.robots.urdf_path("panda")
    mj_model = ms.build_mujoco_model(urdf, floating_base=False, timestep=5e-4)
    fingers = {name: 0.02 for name in ("panda_finger_joint1", "panda_finger_joint2")}  # locked in kido
    sim = ms.MujocoSim(robot.model, mj_model, mj_only=fingers)
    return mpc, sim, move_targets


def hand_positions(robot_model, q_log):
    data = robot_model.createData()
    frame = robot_model.getFrameId(FRAME)
    out = []
    for q in q_log:
        pin.framesForwardKinematics(robot_model, data, q)
        out.append(data.oMf[frame].translation.copy())
    return np.array(out)


def plot_tracking(t, hand, goal, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(12, 4))
    for k, name in enumerate("xyz"):
        ax[0].plot(t, hand[:, k], color=f"C{k}", label=f"hand {name}")
        ax[0].plot(t, goal[:, k], "--", color=f"C{k}", lw=0.9)
    ax[0].set(xlabel="t [s]", ylabel="position [m] (dashed: target)")
    ax[1].plot(t, 1e3 * np.linalg.norm(hand - goal, axis=1))
    ax[1].set(xlabel="t [s]", ylabel="tracking error [mm]")
    for a in ax:
        a.grid(True, alpha=0.3)
    ax[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=6.0)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--no-video", action="store_true")
    parser.add_argument("--out", default="out/arm_mpc")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    mpc, sim, move_targets = build(args.threads)
    render_every = 0 if args.no_video else int(round(1 / (15 * 0.0025)))
    log = closed_loop.run(mpc, sim, args.duration, before_update=move_targets, render_every=render_every)
    if log.render_error:
        print(f"(no video: {log.render_error})")
    hand = hand_positions(sim.map.pin_model, log.q)
    goal = np.array([target(t) for t in log.t])
    error = np.linalg.norm(hand - goal, axis=1)
    files = [os.path.join(args.out, "tracking.png"), os.path.join(args.out, "closed_loop.png")]
    plot_tracking(log.t, hand, goal, files[0])
    mpc_plots.plot_closed_loop(log, files[1], title="Panda MPC, moving hand target")
    if log.frames:
        files.append(mpc_plots.save_animation(log.frames, os.path.join(args.out, "arm_mpc"), log.frame_rate))
    s = log.summary()
    settled = error[log.t >= 1.0]
    print(
        f"Panda MPC: {args.duration:.1f} s simulated, update median {s['update_ms_median']:.2f} ms, 99th pct "
        f"{s['update_ms_p99']:.2f} ms, max {s['update_ms_max']:.2f} ms ({args.threads} thread(s))"
    )
    print(
        f"  hand tracking error after 1 s: median {1e3 * np.median(settled):.1f} mm, max "
        f"{1e3 * settled.max():.1f} mm; peak |tau|/limit {s['torque_use_max']:.2f}; wrote {', '.join(files)}"
    )
    failed = settled.max() > 0.02 or s["torque_use_max"] > 1.0 + 1e-9 or s["updates_failed"] > 0
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
