"""Robot construction (URDF path, URDF string, pinocchio.Model) and its algorithms against pinocchio."""

import numpy as np
import pinocchio as pin
import pytest

import kido

FINGERS = ["panda_finger_joint1", "panda_finger_joint2"]


def arm_model(urdf_path):
    full = pin.buildModelFromUrdf(urdf_path)
    ids = [full.getJointId(j) for j in FINGERS]
    return pin.buildReducedModel(full, ids, pin.neutral(full))


def test_three_constructors_agree(urdf_path):
    from_path = kido.Robot.from_urdf(urdf_path, locked_joints=FINGERS)
    with open(urdf_path) as f:
        from_string = kido.Robot.from_urdf_string(f.read(), locked_joints=FINGERS)
    from_model = kido.Robot(arm_model(urdf_path))
    from_full_model = kido.Robot(pin.buildModelFromUrdf(urdf_path), locked_joints=FINGERS)
    rng = np.random.default_rng(1)
    q, v, a = rng.uniform(-1, 1, 7), rng.uniform(-2, 2, 7), rng.uniform(-3, 3, 7)
    expected = from_path.rnea(q, v, a)
    for robot in (from_string, from_model, from_full_model):
        assert (robot.nq, robot.nv) == (7, 7)
        np.testing.assert_allclose(robot.rnea(q, v, a), expected, rtol=0, atol=1e-12)


def test_model_round_trip_and_copy_semantics(urdf_path):
    model = arm_model(urdf_path)
    robot = kido.Robot(model)
    back = robot.model
    assert isinstance(back, pin.Model) and back.nv == 7
    # kido copies the model: later changes on the Python side do not reach the robot.
    q, v, a = np.zeros(7), np.zeros(7), np.zeros(7)
    before = robot.rnea(q, v, a)
    model.gravity.linear = np.array([0.0, 0.0, 0.0])
    np.testing.assert_allclose(robot.rnea(q, v, a), before)


def test_rnea_and_aba_match_pinocchio(robot, urdf_path):
    model = arm_model(urdf_path)
    data = model.createData()
    rng = np.random.default_rng(2)
    for _ in range(5):
        q, v, a, tau = (rng.uniform(-1, 1, 7) for _ in range(4))
        np.testing.assert_allclose(robot.rnea(q, v, a), pin.rnea(model, data, q, v, a), atol=1e-12)
        np.testing.assert_allclose(
            robot.forward_dynamics(q, v, tau), pin.aba(model, data, q, v, tau), atol=1e-9
        )
        np.testing.assert_allclose(
            robot.gravity_torque(q), pin.computeGeneralizedGravity(model, data, q), atol=1e-12
        )


def central_difference(f, x, eps=1e-6):
    columns = []
    for j in range(x.size):
        e = np.zeros_like(x)
        e[j] = eps
        columns.append((f(x + e) - f(x - e)) / (2 * eps))
    return np.stack(columns, axis=1)


def test_rnea_derivatives_against_finite_differences(robot):
    rng = np.random.default_rng(3)
    q, v, a = rng.uniform(-1, 1, 7), rng.uniform(-3, 3, 7), rng.uniform(-5, 5, 7)
    tau, dq, dv, da = robot.rnea_derivatives(q, v, a)
    np.testing.assert_allclose(tau, robot.rnea(q, v, a), atol=1e-12)
    np.testing.assert_allclose(dq, central_difference(lambda x: robot.rnea(x, v, a), q), atol=1e-6)
    np.testing.assert_allclose(dv, central_difference(lambda x: robot.rnea(q, x, a), v), atol=1e-6)
    np.testing.assert_allclose(da, central_difference(lambda x: robot.rnea(q, v, x), a), atol=1e-6)
    np.testing.assert_allclose(da, da.T, atol=1e-14)


def test_manifold_operations_and_jacobians(robot):
    rng = np.random.default_rng(4)
    q0, q1, dv = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)
    np.testing.assert_allclose(robot.integrate(q0, robot.difference(q0, q1)), q1, atol=1e-12)
    d0, d1 = robot.difference_jacobians(q0, q1)
    np.testing.assert_allclose(d0, central_difference(lambda x: robot.difference(x, q1), q0), atol=1e-7)
    np.testing.assert_allclose(d1, central_difference(lambda x: robot.difference(q0, x), q1), atol=1e-7)
    jq, jv = robot.integrate_jacobians(q0, dv)
    np.testing.assert_allclose(jq, central_difference(lambda x: robot.integrate(x, dv), q0), atol=1e-7)
    np.testing.assert_allclose(jv, central_difference(lambda x: robot.integrate(q0, x), dv), atol=1e-7)


def test_frame_placement_matches_pinocchio(robot, urdf_path):
    model = arm_model(urdf_path)
    data = model.createData()
    q = np.random.default_rng(5).uniform(-1, 1, 7)
    pin.framesForwardKinematics(model, data, q)
    fid = model.getFrameId("panda_hand")
    np.testing.assert_allclose(robot.frame_placement(q, "panda_hand"), data.oMf[fid].homogeneous, atol=1e-12)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda r: kido.Robot.from_urdf("/nonexistent/robot.urdf"), "cannot open URDF file"),
        (lambda r: kido.Robot.from_urdf_string("<robot name='x'><link name="), "cannot parse URDF"),
        (lambda r: r.with_locked_joints(["no_such_joint"]), "no joint of that name"),
        (lambda r: r.rnea(np.zeros(3), np.zeros(7), np.zeros(7)), "nq = 7, got size 3"),
        (lambda r: r.rnea(np.zeros(7), np.full(7, np.nan), np.zeros(7)), "NaN"),
        (lambda r: r.frame_placement(np.zeros(7), "no_such_frame"), "unknown frame 'no_such_frame'"),
        (lambda r: r.gravity_torque(np.full(7, np.inf)), "NaN or infinite"),
    ],
)
def test_bad_input_raises_value_error(robot, call, message):
    with pytest.raises(ValueError, match=message):
        call(robot)


def test_not_a_model_raises_type_error():
    with pytest.raises(TypeError, match="expected a pinocchio.Model"):
        kido.Robot(object())
    with pytest.raises(TypeError, match="expected a pinocchio.Model"):
        kido.Robot(pin.Data())
