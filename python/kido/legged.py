"""Posture problems for legged robots: the paper's Fig. 3 set-up (whole-body posture targets with rigid
contacts, joint limits and friction cones), for any floating-base robot given its feet.

    robot = kido.robots.load("anymal")
    problem = kido.legged.posture_problem(robot, kido.legged.feet("anymal"), base_offset=(0.05, 0, 0))
    result = kido.Solver(problem).solve()
"""

import numpy as np
import pinocchio as pin

# Contact frames and types of example-robot-data's legged robots (frame names as in their URDFs).
_FEET = {
    "anymal": (["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"], "point"),
    "anymal_c": (["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"], "point"),
    "solo12": (["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"], "point"),
    "hyq": (["lf_foot", "rf_foot", "lh_foot", "rh_foot"], "point"),
    "talos_legs": (["left_sole_link", "right_sole_link"], "surface"),
    "talos": (["left_sole_link", "right_sole_link"], "surface"),
}

# Half lengths (x, y) of a sole's centre-of-pressure rectangle, for surface contacts.
_SOLE = {"talos_legs": (0.1, 0.05), "talos": (0.1, 0.05)}


def feet(name: str):
    """(frame names, 'point' or 'surface') of a legged robot of example-robot-data known here."""
    if name not in _FEET:
        raise ValueError(f"no foot frames known for '{name}'; known: {', '.join(sorted(_FEET))}")
    return _FEET[name]


def standing_configuration(robot):
    """The robot's 'standing' or 'half_sitting' reference configuration (example-robot-data's SRDF)."""
    names = list(robot.reference_configuration_names)
    for name in ("standing", "half_sitting"):
        if name in names:
            return robot.reference_configuration(name)
    raise ValueError(f"the robot has no standing reference configuration (it has: {names})")


def base_target(q_stand, base_offset=(0.0, 0.0, 0.0), base_rpy=(0.0, 0.0, 0.0)):
    """q_stand with the base moved by base_offset (world) and turned by base_rpy (roll, pitch, yaw, world axes)."""
    q = np.array(q_stand, dtype=float)
    q[:3] += np.asarray(base_offset, dtype=float)
    R = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
    quat = pin.Quaternion(pin.rpy.rpyToMatrix(*np.asarray(base_rpy, dtype=float)) @ R)
    q[3:7] = [quat.x, quat.y, quat.z, quat.w]
    return q


def posture_problem(
    robot,
    contacts,
    *,
    base_offset=(0.0, 0.0, 0.0),
    base_rpy=(0.0, 0.0, 0.0),
    T=1.0,
    N=20,
    friction=0.5,
    sole=None,
    limits=True,
    q_stand=None,
    joint_weight=1.0,
    base_weight=100.0,
):
    """The posture problem: start at rest in q_stand, contacts held where they are there, the base driven to
    the target pose (configuration cost on the manifold, base and joints weighted apart), velocities, torques
    and contact forces regularised, friction cones (μ = friction) and, with limits, the joints' position,
    velocity (from stage 1 on) and torque limits. contacts: (frames, 'point' | 'surface') as feet() returns; sole: the CoP
    rectangle's half lengths of surface contacts. joint_weight, base_weight: the configuration weights of the joints
    and of the base; a smaller ratio let the base reach its target faster and closer (the joints then follow)."""
    import kido

    frames, contact_type = contacts
    q_stand = standing_configuration(robot) if q_stand is None else np.asarray(q_stand, dtype=float)
    nv = robot.nv
    problem = kido.Problem(robot, T=T, N=N)
    problem.set_initial_state(q_stand, np.zeros(nv))
    for frame in frames:
        problem.add_contact(frame, contact_type, q=q_stand)
    q_ref = base_target(q_stand, base_offset, base_rpy)
    w_q = np.full(nv, float(joint_weight))
    w_q[:6] = base_weight
    for i in range(N):  # one cost per stage: an MPC schedule moves each stage's target on its own
        problem.add_running_cost(kido.ConfigurationCost(robot, w_q, q_ref), i)
    problem.add_terminal_cost(kido.ConfigurationCost(robot, 10 * w_q, q_ref))
    problem.add_running_cost(kido.VelocityCost(robot, 0.1))
    problem.add_terminal_cost(kido.VelocityCost(robot, 10.0))
    problem.add_running_cost(kido.AccelerationCost(robot, 1e-2))
    w_u = np.full(nv, 1e-3)
    w_u[:6] = 0.0  # the base's torques are zero by the equality (5)
    problem.add_running_cost(kido.TorqueCost(robot, w_u))
    weight = 9.81 * pin.computeTotalMass(robot.model) / len(frames)
    dim = 3 if contact_type == "point" else 6
    f_ref = np.zeros(dim)
    f_ref[2] = weight
    for frame in frames:
        problem.add_running_cost(kido.ContactForceCost(problem, frame, 1e-5, f_ref))
        if friction:
            problem.set_friction_coefficient(frame, friction)
            if contact_type == "surface" and sole is not None:
                problem.set_center_of_pressure_limits(frame, *sole)
    if limits:
        # (3) fixes q_0, v_0 to the (measured) initial state: their limits apply from stage 1 on, so that a
        # state just past a limit (a simulator overshoots) leaves the problem feasible.
        position, velocity = kido.PositionLimits(robot), kido.VelocityLimits(robot)
        for i in range(1, N):
            problem.add_running_constraint(position, i)
            problem.add_running_constraint(velocity, i)
        problem.add_running_constraint(kido.TorqueLimits(robot))
    return problem


def sole(name: str):
    """The CoP rectangle (half lengths) used for a known biped's soles, or None."""
    return _SOLE.get(name)
