"""kido.MPC from Python: errors, schedules, the policy, and short closed loops of ANYmal in MuJoCo
(kido.closed_loop) that must stay upright, keep their feet, respect the torque limits and track."""

import numpy as np
import pinocchio as pin
import pytest

import kido
from kido import closed_loop, legged

mujoco = pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def anymal():
    return kido.robots.load("anymal")


def posture_mpc(anymal, **options):
    problem = legged.posture_problem(anymal, legged.feet("anymal"), N=10, T=0.5)
    mpc_options = kido.MPCOptions()
    for key, value in options.items():
        setattr(mpc_options, key, value)
    return kido.MPC(problem, mpc_options), problem


def test_bad_input_is_a_value_error_and_the_mpc_stays_usable(anymal):
    mpc, problem = posture_mpc(anymal)
    q0, v0 = problem.q0, problem.v0
    with pytest.raises(ValueError, match="init"):
        mpc.update(0.0, q0, v0)
    assert mpc.init(0.0, q0, v0).converged
    bad = [
        (0.01, q0[:5], v0, "size"),
        (0.01, q0, np.full(anymal.nv, np.nan), "NaN|finite"),
        (0.01, np.where(np.arange(anymal.nq) == 8, np.inf, q0), v0, "NaN|finite"),
        (float("nan"), q0, v0, "backwards|finite"),
    ]
    for t, q, v, message in bad:
        with pytest.raises(ValueError, match=message):
            mpc.update(t, q, v)
    assert mpc.update(0.01, q0, v0).ok
    with pytest.raises(ValueError, match="backwards"):
        mpc.update(0.005, q0, v0)
    with pytest.raises(ValueError, match="increase"):
        mpc.set_configuration_schedule([(0.0, q0), (0.5, q0), (0.2, q0)])
    with pytest.raises(ValueError, match="size"):
        mpc.set_configuration_schedule([(0.0, q0[:3])])
    with pytest.raises(TypeError):
        mpc.set_configuration_schedule("soon")
    with pytest.raises(ValueError):
        kido.MPCOptions().warm_start = "sideways"
    with pytest.raises(ValueError, match="iterations"):
        kido.MPC(problem, _options(iterations=0))
    stats = mpc.update(0.02, q0, v0)  # still usable, and finite
    assert stats.ok and np.isfinite(stats.kkt_error) and stats.time_ms > 0
    assert np.isfinite(mpc.control(0.02, q0, v0)).all()


def _options(**values):
    options = kido.MPCOptions()
    for key, value in values.items():
        setattr(options, key, value)
    return options


def test_schedules_set_every_stages_reference(anymal):
    mpc, problem = posture_mpc(anymal)
    q0 = problem.q0
    low = legged.base_target(q0, (0.0, 0.0, -0.04))
    mpc.set_configuration_schedule([(0.0, q0), (0.25, low)])
    result = mpc.init(0.0, q0, problem.v0)
    assert result.converged
    assert result.q[-1][2] < q0[2] - 0.01 < result.q[1][2]  # goes down late in the horizon only
    calls = []

    def target(t):
        calls.append(t)
        return legged.base_target(q0, (0.0, 0.0, -0.02 * t))

    mpc.set_configuration_schedule(target)
    assert mpc.update(0.1, result.q[0], result.v[0]).ok
    assert np.allclose(sorted(set(np.round(calls, 12))), 0.1 + problem.dt * np.arange(problem.N + 1))
    mpc.set_configuration_schedule(lambda t: q0[:4])  # the function's output is checked too
    with pytest.raises(ValueError, match="entries"):
        mpc.update(0.2, result.q[0], result.v[0])


def test_control_is_the_first_torque_plus_the_riccati_feedback(anymal):
    mpc, problem = posture_mpc(anymal)
    q0, v0 = problem.q0, problem.v0
    mpc.init(0.0, q0, v0)
    mpc.update(0.0025, q0, v0)
    rng = np.random.default_rng(1)
    dx = 1e-3 * rng.uniform(-1, 1, 2 * anymal.nv)
    q = pin.integrate(anymal.model, mpc.q[0], dx[: anymal.nv])
    u = mpc.control(mpc.time, q, mpc.v[0] + dx[anymal.nv :])
    assert u.shape == (anymal.nv,)
    assert np.allclose(u, mpc.torque + mpc.feedback_gain @ dx, atol=1e-9)
    assert np.abs(u[:6]).max() < 1e-6  # no torque on the floating base


def test_warm_start_options(anymal):
    for warm_start in ("none", "whole_stages", "interpolate"):
        mpc, problem = posture_mpc(anymal, warm_start=warm_start)
        assert mpc.options.warm_start == warm_start
        assert mpc.init(0.0, problem.q0, problem.v0).converged
        for k in range(1, 30):  # past a whole stage (Δτ = 50 ms)
            assert mpc.update(0.0025 * k, mpc.q[0], mpc.v[0]).ok


def check_bounds(summary, q_rest, slip=0.002):
    assert summary["init_converged"] and summary["updates_failed"] == 0
    assert q_rest[2] - summary["base_height_min"] < 0.02
    assert summary["base_tilt_max_deg"] < 8.0
    assert summary["foot_slip_max_m"] < slip
    assert (
        summary["foot_clearance_max_m"] < 0.0 and summary["feet_in_contact_min"] == 4
    )  # never off the ground
    assert summary["torque_use_max"] <= 1.0
    assert summary["position_limit_excess_max"] == 0.0 and summary["velocity_use_max"] < 1.0


def test_anymal_tracks_a_posture_target_in_mujoco():
    """1.5 s in closed loop (the MPC reads MuJoCo's state every 2.5 ms): standing, then a target 4 cm
    forward from t = 0.5 s. Measured: 39 mm forward at t = 1.5 s, tilt < 0.1 deg, slip < 0.2 mm."""
    targets = [(0.0, (0.0, 0.0, 0.0), (0, 0, 0)), (0.5, (0.04, 0.0, 0.0), (0, 0, 0))]
    mpc, sim, q_rest, feet, schedule = closed_loop.legged_posture_mpc("anymal", targets)
    log = closed_loop.run(mpc, sim, 1.5, feet=feet, target=closed_loop.piecewise_constant(schedule))
    summary = log.summary()
    check_bounds(summary, q_rest)
    assert log.q[-1, 0] - q_rest[0] > 0.03  # tracks the target
    assert abs(log.q[-1, 1] - q_rest[1]) < 0.005
    # the simulator carries the weight on four feet
    weight = 9.81 * pin.computeTotalMass(sim.map.pin_model)
    assert abs(log.contact_force[-1, :, 2].sum() - weight) < 0.05 * weight


def test_anymal_recovers_from_a_push_in_mujoco():
    """80 N sideways on the base for 0.2 s (27 % of the robot's weight): back within 1.5 cm of its pose
    1.8 s later, feet in place. Measured: 7 cm off at most, 4 deg of roll."""
    mpc, sim, q_rest, feet, schedule = closed_loop.legged_posture_mpc("anymal")
    push = closed_loop.Push(force=(0.0, 80.0, 0.0), start=0.2, duration=0.2)
    log = closed_loop.run(mpc, sim, 2.2, feet=feet, push=push)
    summary = log.summary()
    check_bounds(summary, q_rest)
    assert log.q[:, 1].max() - q_rest[1] > 0.02  # the push did move it
    assert np.linalg.norm(log.q[-1, :3] - q_rest[:3]) < 0.015


def test_surface_feet_are_refused_with_a_clear_error():
    with pytest.raises(ValueError, match="point feet"):
        closed_loop.legged_posture_mpc("talos_legs")


RENDER_SCRIPT = """
import kido, sys
from kido import closed_loop, mpc_plots
mpc, sim, q_rest, feet, schedule = closed_loop.legged_posture_mpc("anymal")
log = closed_loop.run(mpc, sim, 0.05, feet=feet, render_every=5, render_size=(160, 120))
print("frames", len(log.frames), "error", log.render_error)
if log.frames:
    print("wrote", mpc_plots.save_animation(log.frames, sys.argv[1], log.frame_rate))
"""


@pytest.mark.parametrize("backend", ["", "glfw"])
def test_a_run_with_video_completes_with_or_without_an_opengl_backend(tmp_path, backend):
    """With the default backend search (EGL, then OSMesa) the frames become an animation; with one that
    cannot work here (GLFW needs a display) the run completes without frames and says how to get one."""
    import os
    import subprocess
    import sys

    env = (
        dict(os.environ, MUJOCO_GL=backend)
        if backend
        else {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    )
    env.pop("DISPLAY", None)
    proc = subprocess.run(
        [sys.executable, "-c", RENDER_SCRIPT, str(tmp_path / "clip")], capture_output=True, text=True, env=env
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    if "frames 0" in proc.stdout:
        assert "apt-get install" in proc.stdout  # the error names the packages to install
    else:
        written = proc.stdout.split("wrote ")[1].strip()
        assert os.path.getsize(written) > 1000


@pytest.mark.parametrize("name", ["solo12", "hyq", "anymal_c"])
def test_other_quadrupeds_stand_and_follow_a_target_in_mujoco(name):
    """The same set-up for every point-footed robot kido.legged knows, nothing tuned per robot. Measured
    (1.5 s, a 2 cm step forward at 0.5 s): 17-19 mm forward, tilt < 0.2 deg, slip < 0.5 mm."""
    targets = [(0.0, (0.0, 0.0, 0.0), (0, 0, 0)), (0.5, (0.02, 0.0, 0.0), (0, 0, 0))]
    mpc, sim, q_rest, feet, schedule = closed_loop.legged_posture_mpc(name, targets)
    log = closed_loop.run(mpc, sim, 1.5, feet=feet)
    summary = log.summary()
    assert summary["init_converged"] and summary["updates_failed"] == 0
    assert summary["base_tilt_max_deg"] < 2.0 and summary["foot_slip_max_m"] < 0.002
    assert summary["feet_in_contact_min"] == 4 and summary["foot_clearance_max_m"] < 0.0
    assert summary["torque_use_max"] <= 1.0 and summary["position_limit_excess_max"] == 0.0
    assert log.q[-1, 0] - q_rest[0] > 0.012


def test_solver_shift_in_time_and_residuals(anymal):
    """The Solver's receding-horizon shift from Python: by 0 it keeps the converged iterate (residuals
    unchanged); a negative or non-finite elapsed time is a ValueError."""
    problem = legged.posture_problem(anymal, legged.feet("anymal"), N=10, T=0.5)
    solver = kido.Solver(problem)
    assert solver.solve().converged
    before = solver.residuals()
    assert max(before) < 1e-8
    solver.shift_in_time(0.0)
    assert solver.residuals() == before
    solver.shift_in_time(0.5 * problem.dt)  # a half stage: a warm start off the solution, still finite
    assert all(np.isfinite(solver.residuals()))
    for bad in (-1e-3, float("nan")):
        with pytest.raises(ValueError, match="elapsed"):
            solver.shift_in_time(bad)
