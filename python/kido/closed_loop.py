"""Closed-loop MPC in MuJoCo: a kido.MPC controls a kido.mujoco_sim.MujocoSim, reading the simulator's state
(never its own prediction) at every control period and applying the Riccati feedback policy at every
simulator step.

    sim = MujocoSim(robot.model, build_mujoco_model(urdf, floating_base=True, foot_frames=feet))
    log = kido.closed_loop.run(mpc, sim, duration=8.0, control_period=0.0025)
    log.summary()                         # base drift, foot slip, torque use, MPC time per update
    kido.closed_loop.plot(log, "out/run") # pictures: base pose, torques, contact forces, MPC timing

Needs the compiled core (kido.MPC) and mujoco.
"""

import dataclasses
import sys
import time as _time

import mujoco
import numpy as np
import pinocchio as pin


@dataclasses.dataclass
class Push:
    """A force (world axes, N) on a body's origin during [start, start + duration)."""

    force: tuple
    start: float
    duration: float
    body: str = ""  # MuJoCo body name; "" = the root (floating base)


@dataclasses.dataclass
class Log:
    """One row per control period (t, q, v, tau, target, update time and KKT error, contact forces)."""

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau: np.ndarray  # the torque applied at the period's first simulator step (nv)
    tau_limit: np.ndarray  # nv, inf where a joint has no limit
    position_limits: tuple  # (lower, upper), nq each (pinocchio's; ±inf where none)
    velocity_limit: np.ndarray  # nv (inf where none)
    target: np.ndarray  # the configuration target at t (nan without a schedule)
    update_ms: np.ndarray  # MPC.update's own wall time (C++)
    kkt_error: np.ndarray
    step_size: np.ndarray  # the update's primal step (< 1: the fraction to the boundary cut it)
    update_ok: np.ndarray
    contact_force: np.ndarray  # (periods, feet, 3) world-axes force on each foot sphere (empty: no feet)
    foot_position: np.ndarray  # (periods, feet, 3) each foot sphere's centre
    foot_radius: np.ndarray  # (feet,) the spheres' radii
    feet: list
    init_result: object
    push: object = None
    frames: list = dataclasses.field(default_factory=list)  # rendered RGB images (render_every > 0)
    frame_rate: float = 0.0
    render_error: str = ""  # why there are no frames although render_every > 0 (no OpenGL backend)

    def summary(self) -> dict:
        """The figures a closed-loop test asserts: base height and tilt, foot slip, torque use, timing."""
        out = dict(duration=float(self.t[-1] - self.t[0]) if len(self.t) else 0.0, periods=len(self.t))
        if self.q.shape[1] >= 7 and len(self.t):
            out["base_height_min"] = float(self.q[:, 2].min())
            out["base_height_max"] = float(self.q[:, 2].max())
            out["base_tilt_max_deg"] = float(np.degrees(max(_tilt(q[3:7]) for q in self.q)))
        if len(self.feet):
            loaded = self.contact_force[:, :, 2] > 1.0  # a foot that carries load is in contact
            slip = np.linalg.norm(self.foot_position[:, :, :2] - self.foot_position[0, :, :2], axis=2)
            out["foot_slip_max_m"] = float(np.where(loaded, slip, 0.0).max())
            # clearance: the sphere's lowest point above the ground z = 0 (< 0: pressed into the soft contact)
            out["foot_clearance_max_m"] = float((self.foot_position[:, :, 2] - self.foot_radius).max())
            out["feet_in_contact_min"] = int(loaded.sum(axis=1).min())
        finite = np.isfinite(self.tau_limit) & (self.tau_limit > 0)
        use = np.abs(self.tau[:, finite]) / self.tau_limit[finite] if finite.any() else np.zeros((1, 1))
        out["torque_use_max"] = float(use.max())  # 1.0: a limit reached
        lower, upper = self.position_limits
        joints = slice(7, None) if self.q.shape[1] >= 7 and len(self.feet) else slice(None)  # not the base
        past = np.maximum(lower[joints] - self.q[:, joints], self.q[:, joints] - upper[joints])
        out["position_limit_excess_max"] = float(max(0.0, past.max()))  # [rad or m] beyond a joint's range
        limited = np.isfinite(self.velocity_limit) & (self.velocity_limit > 0)
        out["velocity_use_max"] = float((np.abs(self.v[:, limited]) / self.velocity_limit[limited]).max())
        out["update_ms_median"] = float(np.median(self.update_ms))
        out["update_ms_p99"] = float(np.percentile(self.update_ms, 99))
        out["update_ms_max"] = float(self.update_ms.max())
        out["kkt_error_median"] = float(np.median(self.kkt_error))
        out["updates_failed"] = int((~self.update_ok).sum())
        out["updates_short_step"] = int((self.step_size < 1.0).sum())
        out["init_converged"] = bool(self.init_result.converged)
        return out


def _tilt(quat_xyzw) -> float:
    """Angle between the base's z axis and the world's (rad)."""
    R = pin.Quaternion(quat_xyzw[3], *quat_xyzw[:3]).normalized().toRotationMatrix()
    return float(np.arccos(np.clip(R[2, 2], -1.0, 1.0)))


class _Progress:
    """A one-line progress bar on stderr for runs that take more than a few seconds."""

    def __init__(self, total: float, enabled: bool):
        self.total, self.enabled, self.start, self.shown = total, enabled, _time.perf_counter(), -1

    def __call__(self, done: float):
        if not self.enabled:
            return
        percent = int(100 * done / self.total) if self.total > 0 else 100
        if percent == self.shown:
            return
        self.shown = percent
        elapsed = _time.perf_counter() - self.start
        eta = elapsed * (self.total - done) / done if done > 0 else 0.0
        bar = "#" * (percent // 4) + "." * (25 - percent // 4)
        sys.stderr.write(
            f"\r  [{bar}] {percent:3d}%  {done:5.2f}/{self.total:.2f} s simulated, ETA {eta:4.0f} s"
        )
        if percent >= 100:
            sys.stderr.write("\n")
        sys.stderr.flush()


def _foot_geoms(sim, feet):
    ids = []
    for name in feet:
        gid = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_GEOM, f"{name}_sphere")
        if gid < 0:
            raise ValueError(
                f"the MuJoCo model has no foot sphere '{name}_sphere' (build_mujoco_model(foot_frames=...))"
            )
        ids.append(gid)
    return ids


def _contact_forces(sim, foot_geoms) -> np.ndarray:
    """World-axes force of the ground on each foot sphere (sum over its contacts)."""
    forces = np.zeros((len(foot_geoms), 3))
    wrench = np.zeros(6)
    index = {g: k for k, g in enumerate(foot_geoms)}
    for c in range(sim.data.ncon):
        contact = sim.data.contact[c]
        for geom, sign in ((contact.geom1, -1.0), (contact.geom2, 1.0)):
            if geom in index:
                mujoco.mj_contactForce(sim.model, sim.data, c, wrench)
                frame = contact.frame.reshape(3, 3)  # rows: normal, tangents (world axes)
                # the force acts on geom2 along +normal (the frame points from geom1 to geom2)
                forces[index[geom]] += sign * (frame.T @ wrench[:3])
    return forces


def run(
    mpc,
    sim,
    duration: float,
    *,
    control_period: float = 0.0025,
    q0=None,
    v0=None,
    feet=(),
    target=None,
    push: Push = None,
    before_update=None,
    render_every: int = 0,
    render_size=(480, 360),
    progress=None,
) -> Log:
    """Runs the MPC in closed loop for `duration` seconds of simulated time.

    The simulator starts at (q0, v0) (default: the MPC problem's initial state), mpc.init() converges there
    at t = 0; then every control_period the MPC reads the simulator's state and updates, and every
    simulator step applies mpc.control(t, q, v) (the Riccati feedback around the prediction, clipped to
    the actuators' ranges by MuJoCo). control_period must be a whole number of simulator steps.
    feet: foot frame names (their spheres' contact forces and positions are logged). target: a function
    t -> q for the log (e.g. the schedule given to the MPC). push: a Push on the base. before_update:
    called as before_update(t, q, v) with the measured state before init and each update (moving
    references, or another controller shadowing the MPC on the same states). render_every: keep an offscreen
    picture every that many periods (needs an OpenGL backend, see kido.mujoco_render; without one the run
    goes on without pictures and log.render_error says how to get one). progress: a
    progress bar on stderr (default: when duration > 2 s and stderr is a terminal).
    """
    steps = control_period / sim.model.opt.timestep
    substeps = int(round(steps))
    if substeps < 1 or abs(steps - substeps) > 1e-9:
        raise ValueError(
            f"control_period {control_period} s must be a multiple of the simulator step {sim.model.opt.timestep} s"
        )
    problem = mpc.problem
    q = np.array(q0 if q0 is not None else problem.q0, dtype=float)
    v = np.array(v0 if v0 is not None else problem.v0, dtype=float)
    sim.set_state(q, v)
    q, v = sim.state()
    if before_update is not None:
        before_update(0.0, q, v)
    init_result = mpc.init(0.0, q, v)
    if not init_result.converged:
        raise RuntimeError(f"MPC.init did not converge: {init_result.status} ({init_result.reason})")
    foot_geoms = _foot_geoms(sim, feet)
    periods = int(round(duration / control_period))
    nq, nv = len(q), len(v)
    rows = dict(
        t=np.zeros(periods),
        q=np.zeros((periods, nq)),
        v=np.zeros((periods, nv)),
        tau=np.zeros((periods, nv)),
        target=np.full((periods, nq), np.nan),
        update_ms=np.zeros(periods),
        kkt_error=np.zeros(periods),
        step_size=np.zeros(periods),
        update_ok=np.ones(periods, dtype=bool),
        contact_force=np.zeros((periods, len(feet), 3)),
        foot_position=np.zeros((periods, len(feet), 3)),
    )
    push_body = 0
    if push is not None:
        push_body = 1 if not push.body else mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_BODY, push.body)
        if push_body < 0:
            raise ValueError(f"push: no MuJoCo body '{push.body}'")
    frames, render_error = [], ""
    bar = _Progress(duration, progress if progress is not None else duration > 2.0 and sys.stderr.isatty())
    dt_sim = sim.model.opt.timestep
    for k in range(periods):
        t = k * control_period
        q, v = sim.state()
        if before_update is not None:
            before_update(t, q, v)
        stats = mpc.update(t, q, v)
        rows["t"][k], rows["q"][k], rows["v"][k] = t, q, v
        rows["update_ms"][k], rows["kkt_error"][k] = stats.time_ms, stats.kkt_error
        rows["update_ok"][k], rows["step_size"][k] = stats.ok, stats.step_size
        if target is not None:
            rows["target"][k] = target(t)
        for j in range(substeps):
            ts = t + j * dt_sim
            if j > 0:
                q, v = sim.state()
            tau = mpc.control(ts, q, v)
            if j == 0:
                rows["tau"][k] = tau
            if push is not None:
                active = push.start <= ts < push.start + push.duration
                sim.data.xfrc_applied[push_body, :3] = push.force if active else 0.0
            sim.step(tau)
        rows["contact_force"][k] = _contact_forces(sim, foot_geoms)
        rows["foot_position"][k] = sim.data.geom_xpos[foot_geoms] if foot_geoms else np.zeros((0, 3))
        if render_every and k % render_every == 0:
            from . import mujoco_render

            try:
                frames.append(mujoco_render.render_image(sim.model, sim.data, *render_size))
            except RuntimeError as error:  # no OpenGL backend: the run goes on without pictures
                render_error, render_every = str(error), 0
        bar((k + 1) * control_period)
    robot = problem.robot
    tau_limit = np.where(robot.upper_effort_limit > 0, robot.upper_effort_limit, np.inf)
    v_limit = np.where(robot.upper_velocity_limit > 0, robot.upper_velocity_limit, np.inf)
    if robot.has_floating_base:
        tau_limit[:6] = v_limit[:6] = np.inf
    return Log(
        **rows,
        tau_limit=tau_limit,
        position_limits=(robot.lower_position_limit, robot.upper_position_limit),
        velocity_limit=v_limit,
        feet=list(feet),
        foot_radius=sim.model.geom_size[foot_geoms, 0] if foot_geoms else np.zeros(0),
        init_result=init_result,
        push=push,
        frames=frames,
        frame_rate=1.0 / (render_every * control_period) if render_every else 0.0,
        render_error=render_error,
    )


def piecewise_constant(schedule):
    """t -> q of a schedule [(time, q), ...] as MPC.set_configuration_schedule reads it (each target from its
    time on; the first before it)."""
    times = np.array([t for t, _ in schedule], dtype=float)
    return lambda t: schedule[max(0, int(np.searchsorted(times, t, side="right")) - 1)][1]


def legged_posture_mpc(
    name: str = "anymal",
    targets=((0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),),
    *,
    threads: int = 1,
    sim_dt: float = 5e-4,
    foot_radius: float = 0.005,
    base_weight: float = 1000.0,
    joint_weight: float = 0.1,
    options=None,
    **problem_options,
):
    """The paper's Fig. 3 set-up for a legged robot of example-robot-data with point feet (kido.legged.feet):
    its posture MPC (kido.legged.posture_problem, T = 1 s, N = 20 unless given) and a MuJoCo simulator of it
    (foot spheres of foot_radius on a ground plane, torque motors with the URDF limits, step sim_dt).

    targets: [(time, base offset (x, y, z) [m], base roll/pitch/yaw [rad]), ...] relative to where the
    robot rests on the simulator's ground; the MPC follows them as a configuration schedule. Returns
    (mpc, sim, q_rest, feet, schedule) with schedule [(time, q)] (piecewise_constant(schedule) for logs).
    The feet's frames are their ground contact points (as example-robot-data's standing poses put them):
    small spheres keep MuJoCo's contact point there (a 2 cm sphere moves it 2 cm below the frame, where the
    horizontal forces act with a lever the model does not have)."""
    import kido

    from . import legged
    from . import mujoco_sim as ms

    frames, contact_type = legged.feet(name)
    if contact_type != "point":
        raise ValueError(f"'{name}' has {contact_type} feet: the MuJoCo set-up here models point feet only")
    robot = kido.robots.load(name)
    mj_model = ms.build_mujoco_model(
        kido.robots.urdf_path(name),
        floating_base=True,
        foot_frames=frames,
        foot_radius=foot_radius,
        timestep=sim_dt,
    )
    sim = ms.MujocoSim(robot.model, mj_model)
    # Start, and hold the contacts, where the robot rests in the simulator's soft contacts.
    q_rest = ms.rest_on_ground(sim, legged.standing_configuration(robot), frames, foot_radius=foot_radius)
    problem = legged.posture_problem(
        robot,
        (frames, contact_type),
        q_stand=q_rest,
        base_weight=base_weight,
        joint_weight=joint_weight,
        **problem_options,
    )
    if options is None:
        options = kido.MPCOptions()
        options.threads = threads
    mpc = kido.MPC(problem, options)
    schedule = [(float(t), legged.base_target(q_rest, offset, rpy)) for t, offset, rpy in targets]
    mpc.set_configuration_schedule(schedule)
    return mpc, sim, q_rest, list(frames), schedule
