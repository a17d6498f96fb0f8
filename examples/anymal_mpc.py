"""kido example: the paper's Fig. 3 whole-body MPC of ANYmal, closed loop in MuJoCo.

ANYmal stands on four point contacts (friction cones μ = 0.5, joint position/velocity/torque limits),
T = 1 s, N = 20, one Newton iteration per 2.5 ms control period (400 Hz), the Riccati feedback applied at
every 0.5 ms simulator step. The posture target switches every second: forward, back, left, right, down,
pitched, back to nominal (9 s). A second run pushes the standing robot sideways. Writes plots, a video of
each run (offscreen MuJoCo rendering; skipped with a note when no OpenGL backend is available) and a JSON
summary, and exits non-zero if the robot falls, a foot slips or lifts, or a limit is exceeded.

    python examples/anymal_mpc.py [--threads 1] [--push 80] [--no-video] [--out out/anymal_mpc]
"""

import argparse
import json
import os
import sys

from kido import closed_loop, mpc_plots

TARGETS = [  # (time from which it holds, base offset [m], base roll/pitch/yaw [rad])
    (0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
    (1.0, (0.04, 0.0, 0.0), (0.0, 0.0, 0.0)),
    (2.0, (-0.04, 0.0, 0.0), (0.0, 0.0, 0.0)),
    (3.0, (0.0, 0.04, 0.0), (0.0, 0.0, 0.0)),
    (4.0, (0.0, -0.04, 0.0), (0.0, 0.0, 0.0)),
    (5.0, (0.0, 0.0, -0.05), (0.0, 0.0, 0.0)),
    (6.0, (0.0, 0.0, 0.0), (0.0, 0.12, 0.0)),
    (7.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
]
# What a successful run keeps within (asserted here and by tests/python/test_mpc.py).
BOUNDS = dict(
    base_height_drop_max=0.08, base_tilt_max_deg=12.0, foot_slip_max_m=0.005, foot_clearance_max_m=0.001
)


def build(threads: int, targets=TARGETS):
    """(MPC, MujocoSim, q_rest, feet, schedule) of ANYmal: kido.closed_loop.legged_posture_mpc."""
    return closed_loop.legged_posture_mpc("anymal", targets, threads=threads)


def check(summary: dict, q_rest) -> list:
    """The bounds a run violated (empty: none)."""
    failures = []
    if q_rest[2] - summary["base_height_min"] > BOUNDS["base_height_drop_max"]:
        failures.append(f"base dropped to {summary['base_height_min']:.3f} m")
    for key in ("base_tilt_max_deg", "foot_slip_max_m", "foot_clearance_max_m"):
        if summary[key] > BOUNDS[key]:
            failures.append(f"{key} = {summary[key]:.4g} > {BOUNDS[key]}")
    if summary["position_limit_excess_max"] > 0 or summary["velocity_use_max"] > 1.0:
        failures.append("a joint left its position or velocity limits")
    if summary["torque_use_max"] > 1.0 + 1e-9:
        failures.append(f"a torque exceeded its limit ({summary['torque_use_max']:.3f} of it)")
    if summary["feet_in_contact_min"] < 4:
        failures.append("a foot lost contact")
    if summary["updates_failed"] or not summary["init_converged"]:
        failures.append("an MPC update failed or init did not converge")
    return failures


def run_case(name, duration, push, args, out):
    targets = TARGETS if push is None else TARGETS[:1]  # the push: standing still
    mpc, sim, q_rest, feet, schedule = build(args.threads, targets)
    render_every = 0 if args.no_video else int(round(1 / (15 * 0.0025)))  # ~15 frames per second
    log = closed_loop.run(
        mpc,
        sim,
        duration,
        feet=feet,
        target=closed_loop.piecewise_constant(schedule),
        push=push,
        render_every=render_every,
    )
    if log.render_error:
        print(f"  (no video: {log.render_error})")
    summary = log.summary()
    plots = mpc_plots.plot_closed_loop(log, os.path.join(out, f"{name}.png"), title=f"ANYmal MPC, {name}")
    files = [plots]
    if log.frames:
        files.append(mpc_plots.save_animation(log.frames, os.path.join(out, name), log.frame_rate))
    failures = check(summary, q_rest)
    print(
        f"{name}: {duration:.1f} s simulated, MPC update median {summary['update_ms_median']:.2f} ms, "
        f"99th pct {summary['update_ms_p99']:.2f} ms, max {summary['update_ms_max']:.2f} ms "
        f"({args.threads} thread(s))"
    )
    print(
        f"  base height {summary['base_height_min']:.3f}..{summary['base_height_max']:.3f} m, tilt <= "
        f"{summary['base_tilt_max_deg']:.1f} deg, foot slip <= {1e3 * summary['foot_slip_max_m']:.2f} mm, "
        f"peak |tau|/limit {summary['torque_use_max']:.2f}; wrote {', '.join(files)}"
    )
    for failure in failures:
        print(f"  FAILED: {failure}")
    return summary, failures


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--push", type=float, default=80.0, help="lateral push on the base [N] for 0.2 s")
    parser.add_argument("--duration", type=float, default=9.0)
    parser.add_argument("--no-video", action="store_true")
    parser.add_argument("--out", default="out/anymal_mpc")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    results, failed = {}, False
    results["posture"], failures = run_case("posture", args.duration, None, args, args.out)
    failed |= bool(failures)
    if args.push > 0:
        push = closed_loop.Push(force=(0.0, args.push, 0.0), start=0.5, duration=0.2)
        print(f"push: {args.push:.0f} N sideways on the base for {push.duration} s at t = {push.start} s")
        results["push"], failures = run_case("push", 2.5, push, args, args.out)
        failed |= bool(failures)
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(results, f, indent=2)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
