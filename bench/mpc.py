"""The MPC benchmark of issue 12: kido's and crocoddyl FDDP's time per MPC update, ANYmal, closed loop.

kido's posture MPC of ANYmal (N = 20, T = 1 s, 400 Hz, closed loop in MuJoCo, a base target switching every
second for 10 s), and crocoddyl FDDP doing the same MPC job in the same run: the same horizon and costs (its
contact forward dynamics, soft friction cones, no joint limits), warm-started from its previous solution, one
iteration per update, on the same measured states.

    PYTHONPATH=build/pykido .venv/bin/python bench/mpc.py [--threads 1,2] [--repeats 3] [--out PATH] [--quick]

Both are timed the same way (time.perf_counter around kido's MPC.update and crocoddyl's solve; kido's own C++
time_ms too), Python's garbage collector off during the runs. Prints the machine and a table per thread count
and writes a JSON of every run's statistics. Exit status 1 if a sanity check fails (crocoddyl not finite, a
kido update not ok, the robot left the example's bounds, the twin's first torque > 10% off kido's); the speed
goals are reported, never enforced. --quick: 1 s simulated, 1 repeat, 1 thread.
"""

import argparse
import gc
import importlib.util
import json
import os
import subprocess
import sys
import time

import crocoddyl
import numpy as np
import pinocchio as pin
from kido import closed_loop

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_spec = importlib.util.spec_from_file_location("anymal_mpc", os.path.join(ROOT, "examples", "anymal_mpc.py"))
example = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(example)
# The example's 9 s scenario (TARGETS, bounds) and a tenth second: a roll from 8 s, back to nominal at 9 s.
TARGETS = example.TARGETS + [(8.0, (0.0, 0.0, 0.0), (0.1, 0.0, 0.0)), (9.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))]
GOALS = dict(median=1.5, p99=2.5, ratio=0.5)  # ms, ms, kido / crocoddyl (medians)
STATS = dict(median=np.median, p99=lambda a: np.percentile(a, 99), max=np.max, mean=np.mean, min=np.min)
TIMINGS = dict(
    kido_py="kido MPC.update (Python)", kido_cpp="kido MPC.update (C++ time_ms)", croc="crocoddyl FDDP"
)


def stats(ms) -> dict:
    return {k: float(f(np.asarray(ms))) for k, f in STATS.items()} | dict(count=len(ms))


class CrocTwin:
    """crocoddyl's model of kido's posture problem as bench/src/croc.cpp builds it (the weights of
    kido.legged.posture_problem, written out: a kido.Problem does not give its costs back), but with
    enable_force, and one action model and CostModelSum per node so that node i's state reference follows the
    schedule at t + i dt (terminal: t + T). Not kido's problem exactly: soft friction cones, no joint limits,
    crocoddyl's semi-implicit Euler (q+ = q + dt v+). Called as closed_loop.run's before_update: the first
    call converges (not timed), each later one is one timed FDDP iteration from the previous solution."""

    def __init__(self, mpc, q_rest, feet, schedule, threads):
        problem, model = mpc.problem, mpc.problem.robot.model
        self.N, self.dt, self.T, self.nv, nv = problem.N, problem.dt, problem.T, model.nv, model.nv
        self.target, state = closed_loop.piecewise_constant(schedule), crocoddyl.StateMultibody(model)
        actuation, data = crocoddyl.ActuationModelFloatingBase(state), model.createData()
        nu = actuation.nu
        pin.framesForwardKinematics(model, data, q_rest)  # kido holds the contacts where they are at q_rest
        f_ref = pin.Force(np.array([0, 0, 9.81 * pin.computeTotalMass(model) / len(feet)]), np.zeros(3))
        cone = crocoddyl.FrictionCone(np.eye(3), 0.5, 4, True)  # inscribed pyramid, as kido's
        barrier = crocoddyl.ActivationModelQuadraticBarrier(crocoddyl.ActivationBounds(cone.lb, cone.ub))
        quad, Dynamics = (
            crocoddyl.ActivationModelWeightedQuad,
            crocoddyl.DifferentialActionModelContactFwdDynamics,
        )
        # kido's own weights, read from its problem (stage 0 and the terminal stage), by cost type
        w = {type(c).__name__: np.asarray(c.weight) for c in problem.running_costs(0)}
        w_end = {type(c).__name__: np.asarray(c.weight) for c in problem.terminal_costs}
        contacts, shared = crocoddyl.ContactModelMultiple(state, nu), []  # the running nodes' common costs
        shared.append(
            ("a", quad(w["AccelerationCost"]), crocoddyl.ResidualModelJointAcceleration(state, nu), 1)
        )
        shared.append(("u", quad(w["TorqueCost"][6:]), crocoddyl.ResidualModelControl(state, nu), 1))
        for frame in feet:
            fid, gains = model.getFrameId(frame), np.array(problem.baumgarte_gains)
            xref, lwa = data.oMf[fid].translation.copy(), pin.LOCAL_WORLD_ALIGNED
            contacts.addContact(frame, crocoddyl.ContactModel3D(state, fid, xref, lwa, nu, gains))
            force = crocoddyl.ResidualModelContactForce(state, fid, f_ref, 3, nu, True)
            shared.append((frame + "_f", quad(w["ContactForceCost"]), force, 1))
            cone_residual = crocoddyl.ResidualModelContactFrictionCone(state, fid, cone, nu, True)
            shared.append((frame + "_cone", barrier, cone_residual, 10))
        x_rest, self.references, models = np.r_[q_rest, np.zeros(nv)], [], []
        for i in range(self.N + 1):
            terminal, costs = i == self.N, crocoddyl.CostModelSum(state, nu)
            self.references.append(crocoddyl.ResidualModelState(state, x_rest, nu))
            weights = w_end if terminal else w
            w_x = np.r_[weights["ConfigurationCost"], weights["VelocityCost"]]
            entries = [("state", quad(w_x), self.references[-1], 1)] + ([] if terminal else shared)
            for name, activation, residual, weight in entries:
                costs.addCost(name, crocoddyl.CostModelResidual(state, activation, residual), weight)
            # enable_force = True: the force costs' derivatives (crocoddyl leaves them zero otherwise)
            dam = Dynamics(state, actuation, contacts, costs, 0, True)
            models.append(crocoddyl.IntegratedActionModelEuler(dam, 0.0 if terminal else self.dt))
        self.problem = crocoddyl.ShootingProblem(x_rest, models[:-1], models[-1])
        if hasattr(self.problem, "nthreads"):
            self.problem.nthreads = threads
        self.threads = int(getattr(self.problem, "nthreads", 1))
        self.solver = crocoddyl.SolverFDDP(self.problem)
        self.alphas, self.ms, self.trials = list(self.solver.alphas), [], []
        self.finite, self.first = True, None

    def __call__(self, t, q, v):
        x0 = np.r_[q, v]
        self.problem.x0 = x0
        for i, residual in enumerate(self.references):
            ti = t + (i * self.dt if i < self.N else self.T)
            residual.reference = np.r_[self.target(ti), np.zeros(self.nv)]
        if self.first is None:  # like kido's init: converge from standing (x0 everywhere, quasi-static u)
            xs = [x0] * (self.N + 1)
            ok = self.solver.solve(xs, self.problem.quasiStatic(xs[:-1]), 200, False)
            self.first = dict(converged=bool(ok), iterations=self.solver.iter + 1)
        else:
            xs, us = list(self.solver.xs), list(self.solver.us)
            xs[0] = x0
            start = time.perf_counter()
            self.solver.solve(xs, us, 1, False)
            self.ms.append(1e3 * (time.perf_counter() - start))
            step = self.solver.stepLength  # the line search's trials: the step's place in alphas
            self.trials.append(self.alphas.index(step) + 1 if step in self.alphas else len(self.alphas))
        self.cost = self.solver.cost
        self.finite &= bool(np.isfinite(self.cost) and all(np.isfinite(u).all() for u in self.solver.us))


class TimedMPC:
    """A kido.MPC (problem, control: its own) timing update() with perf_counter. After init it compares the
    twin's converged solution (its first solve has run by then) with kido's."""

    def __init__(self, mpc, twin):
        self.mpc, self.twin, self.ms, self.steps, self.comparison = mpc, twin, [], [], {}

    def __getattr__(self, name):
        return getattr(self.mpc, name)

    def init(self, t, q, v):
        result, model, xs = self.mpc.init(t, q, v), self.problem.robot.model, self.twin.solver.xs
        tau, tau_c = np.asarray(self.mpc.torque)[6:], np.asarray(self.twin.solver.us[0])
        dq = max(np.linalg.norm(pin.difference(model, x[: model.nq], qk)) for x, qk in zip(xs, self.mpc.q))
        dv = max(np.linalg.norm(x[model.nq :] - vk) for x, vk in zip(xs, self.mpc.v))
        moved = max(np.linalg.norm(pin.difference(model, self.mpc.q[0], qk)) for qk in self.mpc.q)
        rel = float(np.linalg.norm(tau - tau_c) / np.linalg.norm(tau))
        self.comparison = dict(torque_rel=rel, q_max_diff=dq, v_max_diff=dv, q_rel=dq / max(moved, 1e-12))
        return result

    def update(self, t, q, v):
        start = time.perf_counter()
        out = self.mpc.update(t, q, v)
        self.ms.append(1e3 * (time.perf_counter() - start))
        self.steps.append(out.step_size)
        return out


def one_run(threads, duration) -> dict:
    mpc, sim, q_rest, feet, schedule = closed_loop.legged_posture_mpc("anymal", TARGETS, threads=threads)
    twin = CrocTwin(mpc, q_rest, feet, schedule, threads)
    timed, load = TimedMPC(mpc, twin), os.getloadavg()[0]
    target = closed_loop.piecewise_constant(schedule)
    gc.collect()
    gc.disable()
    try:
        log = closed_loop.run(timed, sim, duration, feet=feet, target=target, before_update=twin)
    finally:
        gc.enable()
    summary, c = log.summary(), timed.comparison
    checks = [(not twin.finite, "crocoddyl not finite"), (not log.update_ok.all(), "a kido update failed")]
    checks += [(c["torque_rel"] > 0.10, f"crocoddyl's first torque {100 * c['torque_rel']:.1f}% off kido's")]
    # the example's bounds (upright, no slip, within the limits) and the checks above
    failures = example.check(summary, q_rest) + [text for bad, text in checks if bad]
    raw = dict(kido_py=timed.ms, kido_cpp=log.update_ms.tolist(), croc=twin.ms)
    out = {k: stats(ms) for k, ms in raw.items()}
    out.update(croc_threads=twin.threads, load=(load, os.getloadavg()[0]), croc_first_solve=twin.first)
    out.update(croc_cost_final=twin.cost, comparison=c, summary=summary, failures=failures, raw=raw)
    out["croc_line_search_trials"] = {int(k): int(n) for k, n in enumerate(np.bincount(twin.trials)) if n}
    out["kido_steps_below_1"] = int(sum(s < 1 for s in timed.steps))
    return out


def report(threads, runs) -> dict:
    pooled = {k: stats(np.concatenate([r["raw"][k] for r in runs])) for k in TIMINGS}
    spread = {k: [[f(r[k][s] for r in runs) for f in (min, max)] for s in ("median", "p99")] for k in TIMINGS}
    ratio = {k: pooled[k]["median"] / pooled["croc"]["median"] for k in ("kido_py", "kido_cpp")}
    count = pooled["croc"]["count"] // len(runs)
    print(
        f"\n{threads} thread(s) (crocoddyl nthreads {runs[0]['croc_threads']}): {len(runs)} x {count} updates"
    )
    print(f"  ms per update, runs pooled {'median':>8s} {'p99':>7s} {'max':>7s}   run medians    run p99s")
    for k, name in TIMINGS.items():
        (m0, m1), (p0, p1) = spread[k]
        s = pooled[k]
        print(f"  {name:30s} {s['median']:7.3f} {s['p99']:7.3f} {s['max']:7.3f}", end="")
        print(f"   {m0:.3f}..{m1:.3f}   {p0:.3f}..{p1:.3f}")
    goals = dict(
        median=max(pooled[k]["median"] for k in ratio) <= GOALS["median"],
        p99=max(pooled[k]["p99"] for k in ratio) <= GOALS["p99"],
        ratio=ratio["kido_py"] <= GOALS["ratio"],
    )
    say = {True: "met", False: "NOT met"}
    print(f"  kido / crocoddyl, medians: {ratio['kido_py']:.3f} (Python side), {ratio['kido_cpp']:.3f} (C++)")
    print(
        f"  goals (both kido timings): median <= {GOALS['median']} ms {say[goals['median']]}, p99 <= "
        f"{GOALS['p99']} ms {say[goals['p99']]}, <= {GOALS['ratio']}x crocoddyl {say[goals['ratio']]}"
        + ("" if threads == 1 else " (real time: a 1-thread goal)")
    )
    for r in runs:
        c, s, first = r["comparison"], r["summary"], r["croc_first_solve"]
        lines = [
            f"  run: FDDP first solve {first['iterations']} it. (converged {first['converged']}), line-search"
            f" trials {r['croc_line_search_trials']}, final cost {r['croc_cost_final']:.4g}; kido steps < 1: "
            f"{r['kido_steps_below_1']}, updates failed {s['updates_failed']}",
            f"    base z {s['base_height_min']:.3f}..{s['base_height_max']:.3f} m, tilt <= "
            f"{s['base_tilt_max_deg']:.1f} deg, slip <= {1e3 * s['foot_slip_max_m']:.2f} mm; load average "
            f"{r['load'][0]:.2f} -> {r['load'][1]:.2f}",
            f"    twin vs kido at init: |du_0|/|u_0| {100 * c['torque_rel']:.2f}%, max |dq_i| {c['q_max_diff']:.2e}"
            f" ({100 * c['q_rel']:.0f}% of kido's max |q_i - q_0|), max |dv_i| {c['v_max_diff']:.2e}",
        ]
        print("\n".join(lines + [f"    FAILED: {f}" for f in r["failures"]]))
    runs = [{k: v for k, v in r.items() if k != "raw"} for r in runs]
    return dict(threads=threads, pooled=pooled, spread_median_p99=spread, ratio=ratio, goals=goals, runs=runs)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", default="1,2", help="comma-separated thread counts")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    parser.add_argument("--out", default=os.path.join(ROOT, "build", "bench", "bench_mpc.json"))
    parser.add_argument("--quick", action="store_true", help="1 s, 1 repeat, 1 thread: sanity checks only")
    args = parser.parse_args()
    threads = [1] if args.quick else [int(n) for n in args.threads.split(",")]
    repeats, duration = (1, 1.0) if args.quick else (args.repeats, args.duration)
    cpu = [line.split(":")[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")]
    info = dict(cpu=cpu[0] if cpu else "?", cpu_count=os.cpu_count(), load_before=os.getloadavg())
    info.update(kido=subprocess.getoutput(f"git -C '{ROOT}' describe --always --dirty"))
    info.update(crocoddyl=crocoddyl.__version__, pinocchio=pin.__version__, omp=os.getenv("OMP_NUM_THREADS"))
    print(f"machine: {info['cpu']}, os.cpu_count() {info['cpu_count']}, load average {info['load_before']}")
    print(f"kido {info['kido']}, crocoddyl {info['crocoddyl']}, pinocchio {info['pinocchio']}", end=", ")
    print(f"OMP_NUM_THREADS {info['omp'] or 'unset'}\nANYmal posture MPC, N = 20, T = 1 s, 400 Hz: ", end="")
    print(f"{duration:g} s simulated per run, {repeats} run(s) per thread count")
    runs = {n: [] for n in threads}
    for _ in range(repeats):  # the thread counts interleaved, so that a change of the machine's load hits all
        for n in threads:
            runs[n].append(one_run(n, duration))
    results = [report(n, runs[n]) for n in threads]
    failed = any(r["failures"] for n in threads for r in runs[n])
    info["load_after"] = os.getloadavg()
    print(f"\nload average after: {info['load_after']}")
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    doc = dict(machine=info, duration=duration, targets=TARGETS, goals=GOALS, results=results)
    with open(args.out, "w") as f:
        json.dump(doc, f, indent=1)
    print(f"JSON written to {args.out}" + ("\nFAILED: a sanity check (above)" if failed else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
