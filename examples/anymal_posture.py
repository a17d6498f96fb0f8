"""kido example: the paper's Fig. 3 posture problem on ANYmal (floating base, four rigid point contacts).

T = 1 s, N = 20, joint position/velocity/torque limits and linearised friction cones (μ = 0.5) by the interior
point, the feet held where they stand (Baumgarte equalities), the base driven to a posture target. Solves one
target after another from the standing pose (shifted forward, back, left, right, lowered, pitched), prints the
iteration table of the first, and writes plots of the base trajectory against the target and of each foot's
normal force, and a rendered picture of the final posture (MuJoCo, offscreen; skipped with a note when no
OpenGL backend is available).

    python examples/anymal_posture.py [--robot anymal] [--threads 1] [--out out/anymal_posture]
"""

import argparse
import os

import numpy as np

import kido
from kido import legged

TARGETS = {
    "forward": dict(base_offset=(0.05, 0.0, 0.0)),
    "back": dict(base_offset=(-0.05, 0.0, 0.0)),
    "left": dict(base_offset=(0.0, 0.05, 0.0)),
    "right": dict(base_offset=(0.0, -0.05, 0.0)),
    "lowered": dict(base_offset=(0.0, 0.0, -0.06)),
    "pitched": dict(base_rpy=(0.0, 0.15, 0.0)),
}


def plot(results, problem, out_prefix):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.arange(problem.N + 1) * problem.dt
    fig, axes = plt.subplots(2, len(results), figsize=(3.2 * len(results), 6), squeeze=False)
    frames = problem.contact_frames
    for col, (name, (result, q_ref)) in enumerate(results.items()):
        ax = axes[0][col]
        for k, label in enumerate("xyz"):
            ax.plot(t, result.q[:, k] - result.q[0, k], label=f"base {label}")
            ax.axhline(q_ref[k] - result.q[0, k], ls="--", lw=0.8, color=f"C{k}")
        ax.set_title(f"{name}: {result.iterations} it")
        ax.set_xlabel("t [s]")
        if col == 0:
            ax.set_ylabel("base position - start [m] (dashed: target)")
            ax.legend(fontsize=7)
        ax = axes[1][col]
        normal = np.array([[f[3 * k + 2] for k in range(len(frames))] for f in result.f])
        for k, frame in enumerate(frames):
            ax.step(t[:-1], normal[:, k], where="post", label=frame)
        ax.set_xlabel("t [s]")
        if col == 0:
            ax.set_ylabel("normal force [N]")
            ax.legend(fontsize=7)
    fig.tight_layout()
    path = out_prefix + "_trajectories.png"
    fig.savefig(path, dpi=110)
    print(f"plot written to {path}")


def render(robot, robot_name, frames, q, out_prefix):
    """The final posture, rendered offscreen by MuJoCo from the same URDF."""
    from kido import mujoco_render, mujoco_sim

    path = out_prefix + "_final.png"
    mj_model = mujoco_sim.build_mujoco_model(
        kido.robots.urdf_path(robot_name), floating_base=True, foot_frames=frames
    )
    sim = mujoco_sim.MujocoSim(robot.model, mj_model)
    try:
        mujoco_render.render(sim, q, path)
        print(f"picture written to {path}")
    except RuntimeError as e:  # no OpenGL backend: the message says how to get one
        print(f"render skipped: {e}")


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--robot", default="anymal", help="a legged robot of example-robot-data")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--out", default=os.path.join("out", "anymal_posture"))
    args = parser.parse_args()

    robot = kido.robots.load(args.robot)
    contacts = legged.feet(args.robot)
    results, ok = {}, True
    for k, (name, target) in enumerate(TARGETS.items()):
        problem = legged.posture_problem(robot, contacts, sole=legged.sole(args.robot), **target)
        options = kido.SolverOptions()
        options.verbose = k == 0
        options.threads = args.threads
        result = kido.Solver(problem, options).solve()
        q_ref = legged.base_target(legged.standing_configuration(robot), **target)
        results[name] = (result, q_ref)
        ok = ok and result.converged
        print(
            f"{name:8s} {result.status:18s} {result.iterations:3d} iterations  KKT {result.kkt_error:.1e}  "
            f"{result.solve_time_ms:7.1f} ms  final base error {np.linalg.norm(result.q[-1, :3] - q_ref[:3]):.3f} m"
        )
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    plot(results, problem, args.out)
    render(robot, args.robot, contacts[0], results["pitched"][0].q[-1], args.out)
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
