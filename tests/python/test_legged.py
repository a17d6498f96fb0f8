"""Floating-base robots with contacts from Python: the posture problem of the paper's Fig. 3 on ANYmal,
Solo-12 and Talos' legs, solution properties, and bad input."""

import numpy as np
import pinocchio as pin
import pytest

import kido
from kido import legged


def random_targets(rng, count):
    for _ in range(count):
        yield dict(
            base_offset=rng.uniform([-0.05, -0.05, -0.06], [0.05, 0.05, 0.02]),
            base_rpy=rng.uniform([-0.1, -0.1, -0.15], [0.1, 0.1, 0.15]),
        )


def check_solution(robot, problem, result):
    assert result.converged, (result.status, result.reason, result.iterations)
    assert result.kkt_error <= 1e-8
    assert np.abs(result.u[:, :6]).max() <= 1e-8, "torques on the free-flyer must vanish"
    assert result.max_violation <= 1e-8, "friction cones and joint limits"
    # RNEA with the returned forces gives the returned torques (world-axes point forces at the feet).
    model = robot.model
    data = model.createData()
    frames = problem.contact_frames
    for i in range(problem.N):
        q, v, a, f = result.q[i], result.v[i], result.a[i], result.f[i]
        pin.framesForwardKinematics(model, data, q)
        fext = [pin.Force.Zero() for _ in range(model.njoints)]
        for k, name in enumerate(frames):
            frame = model.frames[model.getFrameId(name)]
            R = data.oMf[model.getFrameId(name)].rotation
            fext[frame.parentJoint] += frame.placement.act(pin.Force(R.T @ f[3 * k : 3 * k + 3], np.zeros(3)))
        tau = pin.rnea(model, data, q, v, a, fext)
        assert np.allclose(tau, result.u[i], atol=1e-6 * max(1.0, np.abs(result.u[i]).max()))
        normal = f[2::3]
        assert (normal >= -1e-8).all()
    assert_constraint_dynamics_agree(robot, problem, result, "point")


def constraint_models(robot, problem, kind):
    """pinocchio's RigidConstraintModel per active contact, holding its frame at kido's reference with kido's
    Baumgarte gains: 3D in LOCAL_WORLD_ALIGNED for a point, 6D in LOCAL for a surface (kido's frames)."""
    model = robot.model
    kp, kv = problem.baumgarte_gains
    models = []
    for name in problem.contact_frames:
        frame = model.frames[model.getFrameId(name)]
        point = kind == "point"
        cm = pin.RigidConstraintModel(
            pin.ContactType.CONTACT_3D if point else pin.ContactType.CONTACT_6D,
            model,
            frame.parentJoint,
            frame.placement,
            0,
            pin.SE3(problem.contact_reference(name)),
            pin.ReferenceFrame.LOCAL_WORLD_ALIGNED if point else pin.ReferenceFrame.LOCAL,
        )
        cm.setBaumgarteCorrectorParameters(pin.BaumgarteCorrectorParameters(kp, kv))
        models.append(cm)
    return models


def assert_constraint_dynamics_agree(robot, problem, result, kind):
    """pinocchio's own constrained forward dynamics, given kido's (q, v, u) and the same Baumgarte gains,
    returns kido's a and f at every stage (all contacts active)."""
    model = robot.model
    data = model.createData()
    models = pin.StdVec_RigidConstraintModel()
    for cm in constraint_models(robot, problem, kind):
        models.append(cm)
    datas = pin.StdVec_RigidConstraintData()
    for cm in models:
        datas.append(cm.createData())
    pin.initConstraintDynamics(model, data, models, datas)
    settings = pin.ProximalSettings(1e-14, 0.0, 1)
    for i in range(problem.N):
        q, v, u = result.q[i], result.v[i], result.u[i]
        a = pin.constraintDynamics(model, data, q, v, u, models, datas, settings)
        scale = max(1.0, np.abs(result.a[i]).max())
        assert np.abs(a - result.a[i]).max() <= 1e-6 * scale, f"stage {i}: a differs from pinocchio's"
        assert np.allclose(data.lambda_c, result.f[i], atol=1e-6 * max(1.0, np.abs(result.f[i]).max())), i


def test_anymal_random_postures_converge():
    robot = kido.robots.load("anymal")
    contacts = legged.feet("anymal")
    rng = np.random.default_rng(20210530)
    iterations = []
    for target in random_targets(rng, 20):
        problem = legged.posture_problem(robot, contacts, **target)
        result = kido.Solver(problem).solve()
        check_solution(robot, problem, result)
        iterations.append(result.iterations)
    assert max(iterations) < 100


@pytest.mark.parametrize("name", ["solo12", "talos_legs"])
def test_same_script_on_other_legged_robots(name):
    robot = kido.robots.load(name)
    rng = np.random.default_rng(7)
    for target in random_targets(rng, 3):
        problem = legged.posture_problem(robot, legged.feet(name), sole=legged.sole(name), **target)
        result = kido.Solver(problem).solve()
        assert result.converged, (name, result.status, result.reason)
        assert result.kkt_error <= 1e-8
        assert np.abs(result.u[:, :6]).max() <= 1e-8
        assert result.max_violation <= 1e-8
        assert_constraint_dynamics_agree(robot, problem, result, legged.feet(name)[1])


def test_contact_schedule_with_an_inactive_foot():
    robot = kido.robots.load("anymal")
    problem = legged.posture_problem(robot, legged.feet("anymal"), base_offset=(0.0, 0.03, 0.0), limits=False)
    for i in range(5, 10):
        problem.set_contact_active(i, "RF_FOOT", False)
    assert problem.num_forces(4) == 12 and problem.num_forces(5) == 9
    result = kido.Solver(problem).solve()
    assert result.converged, result.reason
    assert [len(f) for f in result.f][4:11] == [12, 9, 9, 9, 9, 9, 12]


def test_bad_contact_input_is_refused():
    robot = kido.robots.load("anymal")
    q = legged.standing_configuration(robot)
    problem = kido.Problem(robot, T=1.0, N=10)
    with pytest.raises(ValueError, match="NO_FOOT"):
        problem.add_contact("NO_FOOT", "point", q=q)
    problem.add_contact("LF_FOOT", "point", q=q)
    with pytest.raises(ValueError, match="declared already"):
        problem.add_contact("LF_FOOT", "point", q=q)
    with pytest.raises(ValueError, match="entries"):
        problem.set_contact_status(0, [True, False])
    for mu in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="friction"):
            problem.set_friction_coefficient("LF_FOOT", mu)
    with pytest.raises(ValueError, match="type"):
        problem.add_contact("RF_FOOT", "sticky", q=q)
    with pytest.raises(ValueError, match="exactly one"):
        problem.add_contact("RF_FOOT", "point")
    q_bad = q.copy()
    q_bad[3:7] *= 1.5
    with pytest.raises(ValueError, match="normalize"):
        problem.set_initial_state(q_bad, np.zeros(robot.nv))
    legs = kido.robots.load("talos_legs")
    p2 = kido.Problem(legs, T=1.0, N=10)
    p2.add_contact("left_sole_link", "surface", q=legged.standing_configuration(legs))
    p2.set_friction_coefficient("left_sole_link", 0.7)
    with pytest.raises(ValueError, match="half lengths"):
        p2.set_center_of_pressure_limits("left_sole_link", -0.1, 0.05)


def base_velocity_cost(robot, result, frame="root_joint"):
    """Σ_i |v_base,i|² (world axes) of a solution, by pinocchio."""
    model = robot.model
    data = model.createData()
    total = 0.0
    for q, v in zip(result.q[:-1], result.v[:-1]):
        pin.forwardKinematics(model, data, q, v)
        pin.updateFramePlacements(model, data)
        frame_id = model.getFrameId(frame)
        total += np.sum(pin.getFrameVelocity(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED).vector ** 2)
    return total


def test_base_velocity_cost_lowers_the_base_velocity():
    """Adding a penalty can only lower that penalty's value at the optimum: c(x1) <= c(x0)."""
    robot = kido.robots.load("anymal")
    target = dict(base_offset=(0.03, -0.02, -0.03), base_rpy=(0.0, 0.05, 0.1))
    plain = legged.posture_problem(robot, legged.feet("anymal"), **target)
    r0 = kido.Solver(plain).solve()
    damped = legged.posture_problem(robot, legged.feet("anymal"), **target)
    damped.add_running_cost(
        kido.FrameVelocityCost(robot, "root_joint", 10.0, np.zeros(6), axes="world_aligned")
    )
    r1 = kido.Solver(damped).solve()
    check_solution(robot, damped, r1)
    assert r0.converged
    assert base_velocity_cost(robot, r1) < base_velocity_cost(robot, r0)
    with pytest.raises(ValueError, match="axes"):
        kido.FrameVelocityCost(robot, "root_joint", 1.0, np.zeros(6), axes="world")
    with pytest.raises(ValueError, match="NO_FRAME"):
        kido.FrameVelocityCost(robot, "NO_FRAME", 1.0, np.zeros(6))
