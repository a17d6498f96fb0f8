"""Floating-base robots in Python: free-flyer models, from_urdf(floating_base=True), reference configurations,
kido.robots.load over example-robot-data's robots, and the contact algorithms against pinocchio."""

import numpy as np
import pinocchio as pin
import pytest

import kido


@pytest.fixture(scope="module")
def anymal_urdf():
    return kido.robots.urdf_path("anymal")


@pytest.fixture(scope="module")
def anymal(anymal_urdf):
    return kido.Robot.from_urdf(anymal_urdf, floating_base=True)


def random_state(robot, rng):
    q = robot.integrate(robot.neutral_configuration(), rng.uniform(-1, 1, robot.nv))
    return q, rng.uniform(-2, 2, robot.nv), rng.uniform(-3, 3, robot.nv)


def test_free_flyer_model_from_python(anymal_urdf):
    model = pin.buildModelFromUrdf(anymal_urdf, pin.JointModelFreeFlyer())
    robot = kido.Robot(model)
    assert (robot.nq, robot.nv) == (19, 18)
    assert robot.has_floating_base and robot.num_passive_joints == 6 and robot.num_actuated_joints == 12
    assert robot.actuated_velocity_indices == list(range(6, 18))
    data = model.createData()
    rng = np.random.default_rng(1)
    for _ in range(3):
        q, v, a = random_state(robot, rng)
        np.testing.assert_allclose(robot.rnea(q, v, a), pin.rnea(model, data, q, v, a), atol=1e-10)
        np.testing.assert_allclose(robot.difference(q, q), np.zeros(18), atol=1e-14)
        dq = rng.uniform(-1, 1, 18)
        np.testing.assert_allclose(robot.integrate(q, dq), pin.integrate(model, q, dq), atol=1e-12)
    # The fixed-base robot from the same URDF.
    fixed = kido.Robot(pin.buildModelFromUrdf(anymal_urdf))
    assert not fixed.has_floating_base and fixed.num_passive_joints == 0


def test_from_urdf_and_string_with_floating_base(anymal, anymal_urdf):
    with open(anymal_urdf) as f:
        from_string = kido.Robot.from_urdf_string(f.read(), floating_base=True)
    assert from_string.has_floating_base and not kido.Robot.from_urdf(anymal_urdf).has_floating_base
    q, v, a = random_state(anymal, np.random.default_rng(2))
    np.testing.assert_allclose(from_string.rnea(q, v, a), anymal.rnea(q, v, a), atol=1e-12)


def test_base_limits_are_infinite(anymal):
    assert np.all(anymal.lower_position_limit[:7] == -np.inf) and np.all(
        anymal.upper_position_limit[:7] == np.inf
    )
    for limit in (anymal.upper_velocity_limit, anymal.upper_effort_limit):
        assert np.all(limit[:6] == np.inf) and np.all(np.isfinite(limit[6:]))
    assert np.all(anymal.lower_effort_limit[:6] == -np.inf)


def test_quaternion_must_be_unit(anymal):
    q = anymal.neutral_configuration()
    q[3:7] = [0.1, 0.2, 0.3, 1.2]
    with pytest.raises(ValueError, match=r"quaternion of joint 'root_joint'.*has norm 1\.2.*normalize\(q\)"):
        anymal.rnea(q, np.zeros(18), np.zeros(18))
    anymal.check_configuration(anymal.normalize(q))


def test_reference_configurations_from_robots_load(anymal_urdf):
    robot = kido.robots.load("anymal")
    assert robot.has_floating_base
    assert robot.reference_configuration_names == ["standing"]
    assert kido.robots.reference_posture("anymal") == "standing"
    # example-robot-data's loader reads them with pinocchio's SRDF parser (its meshes take a minute to load).
    model = pin.buildModelFromUrdf(anymal_urdf, pin.JointModelFreeFlyer())
    pin.loadReferenceConfigurations(model, kido.robots.srdf_path("anymal"), False)
    expected = model.referenceConfigurations["standing"]
    np.testing.assert_allclose(
        robot.reference_configuration("standing"), pin.normalize(robot.model, expected)
    )
    with pytest.raises(ValueError, match="no reference configuration 'crouching'; known: standing"):
        robot.reference_configuration("crouching")
    # The model handed back to Python keeps them.
    assert [e.key() for e in robot.model.referenceConfigurations] == ["standing"]


def test_load_reference_configurations_from_srdf(anymal):
    robot = kido.Robot.from_urdf(kido.robots.urdf_path("anymal"), floating_base=True)
    assert robot.reference_configuration_names == []
    robot.load_reference_configurations(kido.robots.srdf_path("anymal"))
    assert robot.reference_configuration_names == ["standing"]
    assert anymal.reference_configuration_names == []


# Robots of example-robot-data that kido cannot represent, with the reason.
NOT_LOADING = {"cassie": "SDF models require"}  # example-robot-data's own loader fails the same way


@pytest.mark.parametrize("name", kido.robots.available())
def test_every_example_robot_data_robot_loads(name):
    if name in NOT_LOADING:
        with pytest.raises(ValueError, match=NOT_LOADING[name]):
            kido.robots.load(name)
        return
    robot = kido.robots.load(name)
    assert robot.has_floating_base == kido.robots.has_floating_base(name)
    if robot.has_floating_base:
        assert robot.model.joints[1].shortname() == "JointModelFreeFlyer" and robot.num_passive_joints == 6
    posture = kido.robots.reference_posture(name)
    if posture is not None:
        assert posture in robot.reference_configuration_names
        q = robot.reference_configuration(posture)
    else:
        q = robot.neutral_configuration()
    robot.check_configuration(q)
    tau = robot.rnea(q, np.zeros(robot.nv), np.zeros(robot.nv))
    assert np.all(np.isfinite(tau))


def test_contact_inverse_dynamics_against_pinocchio(anymal):
    model = anymal.model
    data = model.createData()
    feet = [("LF_FOOT", kido.ContactType.Point3D), ("RH_FOOT", kido.ContactType.Surface6D)]
    contacts = kido.ContactSet(anymal, feet)
    assert (contacts.size, contacts.dimension, contacts.offsets) == (2, 9, [0, 3])
    rng = np.random.default_rng(3)
    q, v, a = random_state(anymal, rng)
    f = rng.uniform(-50, 50, 9)
    pin.computeJointJacobians(model, data, q)
    J_point = pin.getFrameJacobian(model, data, model.getFrameId("LF_FOOT"), pin.LOCAL_WORLD_ALIGNED)[:3]
    J_surface = pin.getFrameJacobian(model, data, model.getFrameId("RH_FOOT"), pin.LOCAL)
    Jc = np.vstack([J_point, J_surface])
    expected = pin.rnea(model, data, q, v, a) - Jc.T @ f
    np.testing.assert_allclose(
        kido.contact_inverse_dynamics(anymal, contacts, q, v, a, f), expected, atol=1e-9
    )
    np.testing.assert_allclose(kido.contact_jacobian(anymal, contacts, q), Jc, atol=1e-12)
    tau, dID = kido.contact_inverse_dynamics_derivatives(anymal, contacts, q, v, a, f)
    np.testing.assert_allclose(tau, expected, atol=1e-9)
    np.testing.assert_allclose(dID[:, 54:], -Jc.T, atol=1e-12)
    # ID_q on the manifold, by central differences.
    eps = 1e-6
    fd = np.stack(
        [
            (
                kido.contact_inverse_dynamics(anymal, contacts, anymal.integrate(q, eps * e), v, a, f)
                - kido.contact_inverse_dynamics(anymal, contacts, anymal.integrate(q, -eps * e), v, a, f)
            )
            / (2 * eps)
            for e in np.eye(18)
        ],
        axis=1,
    )
    np.testing.assert_allclose(dID[:, :18], fd, atol=1e-5 * max(1.0, np.abs(fd).max()))


def test_contact_residual_vanishes_at_rest_on_its_references(anymal):
    contacts = kido.ContactSet(anymal, [(name, kido.ContactType.Point3D) for name in ("LF_FOOT", "RF_FOOT")])
    q = kido.robots.load("anymal").reference_configuration("standing")
    contacts.set_references_from_configuration(anymal, q)
    zero = np.zeros(18)
    np.testing.assert_allclose(
        kido.contact_residual(anymal, contacts, q, zero, zero, 100.0, 20.0), 0, atol=1e-12
    )
    contacts.set_reference_position(0, np.zeros(3))
    r, dr = kido.contact_residual_derivatives(anymal, contacts, q, zero, zero, 100.0, 20.0)
    assert np.linalg.norm(r[:3]) > 1 and dr.shape == (6, 54)


def test_unknown_contact_frame_suggests_close_names(anymal):
    with pytest.raises(ValueError, match="unknown frame 'LF_FOTO'.*did you mean 'LF_FOOT'"):
        kido.ContactSet(anymal, [("LF_FOTO", kido.ContactType.Point3D)])


def test_center_of_mass_matches_pinocchio(anymal):
    model = anymal.model
    data = model.createData()
    q, _, _ = random_state(anymal, np.random.default_rng(4))
    np.testing.assert_allclose(anymal.center_of_mass(q), pin.centerOfMass(model, data, q), atol=1e-12)
    np.testing.assert_allclose(
        anymal.center_of_mass_jacobian(q), pin.jacobianCenterOfMass(model, data, q), atol=1e-12
    )
