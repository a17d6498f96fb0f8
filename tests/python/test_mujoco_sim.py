"""The pinocchio <-> MuJoCo bridge (python/kido/mujoco_sim.py, mujoco_render.py) on ANYmal and Panda.

The modules are loaded from their files, not through `import kido`: they need only numpy, pinocchio and
mujoco, and must work where kido's compiled core is not installed.
"""

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

mujoco = pytest.importorskip("mujoco")
example_robot_data = pytest.importorskip("example_robot_data")

KIDO_DIR = Path(__file__).resolve().parents[2] / "python" / "kido"
FEET = ("LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT")
TOL = 1e-12  # measured: 3e-15 for placements and velocities, 2e-15 relative for gravity


def _load(name):
    spec = importlib.util.spec_from_file_location(f"kido_{name}", KIDO_DIR / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


ms = _load("mujoco_sim")
mr = _load("mujoco_render")


def _urdf(relative):
    return str(Path(example_robot_data.getModelPath(relative)) / relative)


@pytest.fixture(scope="module")
def anymal():
    model = example_robot_data.load("anymal").model
    mj_model = ms.build_mujoco_model(
        _urdf("anymal_b_simple_description/robots/anymal.urdf"), floating_base=True, foot_frames=FEET
    )
    return ms.MujocoSim(model, mj_model)


@pytest.fixture(scope="module")
def panda():
    model = example_robot_data.load("panda").model  # with its two finger joints
    mj_model = ms.build_mujoco_model(_urdf("panda_description/urdf/panda.urdf"), floating_base=False)
    return ms.MujocoSim(model, mj_model)


@pytest.fixture(params=["anymal", "panda"])
def sim(request):
    return request.getfixturevalue(request.param)


def random_state(model, rng):
    """A configuration away from the neutral one (base anywhere, any orientation) and a velocity."""
    q = pin.integrate(model, pin.neutral(model), rng.uniform(-1.5, 1.5, model.nv))
    return q, rng.uniform(-2.0, 2.0, model.nv)


def common_bodies(sim):
    """(pinocchio frame id, MuJoCo body id) of every URDF link: the feet, the end-effector, all others."""
    frames = enumerate(sim.map.pin_model.frames)
    pairs = [(f, sim.model.body(frame.name).id) for f, frame in frames if frame.type == pin.FrameType.BODY]
    assert len(pairs) == sim.model.nbody - 1
    return pairs


def test_joints_are_matched_by_name_not_order(anymal):
    pin_order = list(anymal.map.pin_model.names[1:])
    mj_order = [anymal.model.joint(j).name for j in range(anymal.model.njnt)]
    assert sorted(pin_order) == sorted(mj_order) and pin_order != mj_order  # LH/RF legs swapped


def test_free_joint_conventions_of_each_library(anymal):
    """The conventions of the module docstring, checked on each library alone (not through StateMap)."""
    m, d, model = anymal.model, mujoco.MjData(anymal.model), anymal.map.pin_model
    root = m.body("base").id
    rng = np.random.default_rng(0)
    w, x, y, z = pin.Quaternion(pin.rpy.rpyToMatrix(*rng.uniform(-1, 1, 3))).coeffs()[[3, 0, 1, 2]]
    rotation, dt = pin.Quaternion(w, x, y, z).toRotationMatrix(), 1e-3
    d.qpos[:7] = [0.1, 0.2, 0.3, w, x, y, z]  # MuJoCo: (w, x, y, z)
    mujoco.mj_kinematics(m, d)
    assert np.allclose(d.xmat[root].reshape(3, 3), rotation, atol=1e-14)
    q = pin.neutral(model)
    q[:7] = [0.1, 0.2, 0.3, x, y, z, w]  # pinocchio: (x, y, z, w)
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    assert np.allclose(data.oMi[1].rotation, rotation, atol=1e-14)
    lin, ang = np.array([0.3, -0.5, 0.7]), np.array([0.4, 0.9, -0.2])
    # MuJoCo qvel: linear velocity in world axes, angular velocity in body axes
    qpos = d.qpos.copy()
    qvel = np.zeros(m.nv)
    qvel[:6] = np.r_[lin, ang]
    mujoco.mj_integratePos(m, qpos, qvel, dt)
    assert np.allclose(qpos[:3] - d.qpos[:3], dt * lin, atol=1e-15)
    assert not np.allclose(qpos[:3] - d.qpos[:3], dt * rotation @ lin, atol=1e-6)  # not body axes
    after = pin.Quaternion(*qpos[3:7]).toRotationMatrix()
    assert np.allclose(after, rotation @ pin.exp3(dt * ang), atol=1e-14)
    assert not np.allclose(after, pin.exp3(dt * ang) @ rotation, atol=1e-6)  # not world axes
    # pinocchio v: both in base axes (pure translation, then pure rotation)
    moved = pin.integrate(model, q, np.r_[lin, np.zeros(model.nv - 3)] * dt)
    assert np.allclose(moved[:3] - q[:3], rotation @ lin * dt, atol=1e-15)
    assert not np.allclose(moved[:3] - q[:3], lin * dt, atol=1e-6)  # not world axes
    turned = pin.integrate(model, q, np.r_[np.zeros(3), ang, np.zeros(model.nv - 6)] * dt)
    pin.forwardKinematics(model, data, turned)
    assert np.allclose(turned[:3], q[:3], atol=1e-15)
    assert np.allclose(data.oMi[1].rotation, rotation @ pin.exp3(dt * ang), atol=1e-14)
    assert not np.allclose(data.oMi[1].rotation, pin.exp3(dt * ang) @ rotation, atol=1e-6)  # not world axes


def test_round_trips_are_the_identity(sim):
    rng = np.random.default_rng(1)
    for _ in range(10):
        q, v = random_state(sim.map.pin_model, rng)
        qpos, qvel = sim.map.q_pin_to_mj(q), sim.map.v_pin_to_mj(q, v)
        assert np.allclose(sim.map.q_mj_to_pin(qpos), q, rtol=0, atol=1e-15)
        assert np.allclose(sim.map.v_mj_to_pin(qpos, qvel), v, rtol=0, atol=1e-14)
        assert np.allclose(sim.map.q_pin_to_mj(sim.map.q_mj_to_pin(qpos)), qpos, rtol=0, atol=1e-15)
        assert np.allclose(sim.map.v_pin_to_mj(q, sim.map.v_mj_to_pin(qpos, qvel)), qvel, rtol=0, atol=1e-14)


def test_same_state_same_frame_placements_and_velocities(sim):
    """Every link: world position and orientation, linear and angular velocity (world axes, at the link)."""
    model = sim.map.pin_model
    data, pairs, rng = model.createData(), common_bodies(sim), np.random.default_rng(2)
    velocity = np.zeros(6)
    for _ in range(10):
        q, v = random_state(model, rng)
        sim.set_state(q, v)
        pin.forwardKinematics(model, data, q, v)
        pin.updateFramePlacements(model, data)
        for frame, body in pairs:
            placement = data.oMf[frame]
            assert np.abs(sim.data.xpos[body] - placement.translation).max() < TOL
            assert np.abs(sim.data.xmat[body].reshape(3, 3) - placement.rotation).max() < TOL
            twist = pin.getFrameVelocity(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
            mujoco.mj_objectVelocity(sim.model, sim.data, mujoco.mjtObj.mjOBJ_XBODY, body, velocity, 0)
            assert np.abs(velocity[3:] - twist.linear).max() < TOL  # MuJoCo: (angular, linear)
            assert np.abs(velocity[:3] - twist.angular).max() < TOL


def test_same_state_same_gravity_torques(sim):
    """MuJoCo's bias force at zero velocity is the gravity force of pinocchio, base included. Gravity depends
    only on masses and centres of mass, which MuJoCo's balanceinertia/boundinertia leave as they are."""
    model = sim.map.pin_model
    data, rng = model.createData(), np.random.default_rng(3)
    for _ in range(10):
        q, _ = random_state(model, rng)
        sim.set_state(q)
        gravity = pin.computeGeneralizedGravity(model, data, q)
        bias = sim.map.f_mj_to_pin(sim.data.qpos, sim.data.qfrc_bias)
        assert np.abs(bias - gravity).max() < TOL * max(1.0, np.abs(gravity).max())


def test_mass_matrices_differ_by_the_inertia_bound_only(sim):
    """MuJoCo's compiler raises principal inertias below boundinertia = 1e-5 kg m^2 (ANYmal: the degenerate
    1e-6 tensor of its base link, its feet's 4.9e-7; Panda: the massless link8 and hand_tcp, the fingers'
    7.5e-7 to 2.4e-6): the joint-space inertias differ by that order (measured 5e-5), which is why the
    dynamics are compared through gravity (masses and centres of mass are unchanged), not accelerations."""
    model = sim.map.pin_model
    data, rng = model.createData(), np.random.default_rng(4)
    mj_inertia = np.zeros((sim.model.nv, sim.model.nv))
    for _ in range(5):
        q, _ = random_state(model, rng)
        sim.set_state(q)
        inertia = pin.crba(model, data, q)
        inertia = np.triu(inertia) + np.triu(inertia, 1).T
        mujoco.mj_fullM(sim.model, sim.data, mj_inertia)
        to_mj = np.column_stack([sim.map.v_pin_to_mj(q, e) for e in np.eye(model.nv)])  # qvel = to_mj @ v
        assert np.abs(to_mj.T @ mj_inertia @ to_mj - inertia).max() < 1e-4


def test_torques_go_to_the_actuator_of_the_same_joint(sim):
    model = sim.map.pin_model
    tau = np.arange(1.0, model.nv + 1)
    ctrl = sim.map.tau_pin_to_mj_ctrl(tau)
    for a in range(sim.model.nu):
        joint = model.getJointId(sim.model.actuator(a).name)
        assert ctrl[a] == tau[model.joints[joint].idx_v]
    if model.joints[1].shortname() == "JointModelFreeFlyer":
        assert np.array_equal(sim.map.tau_pin_to_mj_ctrl(tau[6:]), ctrl)
    with pytest.raises(ValueError):
        sim.map.tau_pin_to_mj_ctrl(tau[1:])


def test_motors_are_limited_by_the_urdf_efforts(anymal, panda):
    assert np.array_equal(anymal.model.actuator_ctrlrange, np.tile([-80.0, 80.0], (12, 1)))
    efforts = {"panda_joint1": 87.0, "panda_joint5": 12.0, "panda_finger_joint1": 100.0}
    for name, effort in efforts.items():
        assert np.array_equal(panda.model.actuator(name).ctrlrange, [-effort, effort])


def test_joints_in_one_model_only_are_explicit(panda):
    """The fingers locked in pinocchio but present in MuJoCo: an error, unless their MuJoCo value is given."""
    full = panda.map.pin_model
    fingers = [full.getJointId(n) for n in ("panda_finger_joint1", "panda_finger_joint2")]
    q_full = pin.neutral(full)
    q_full[[full.joints[j].idx_q for j in fingers]] = 0.02
    arm = pin.buildReducedModel(full, fingers, q_full)
    with pytest.raises(ValueError, match="panda_finger_joint"):
        ms.StateMap(arm, panda.model)
    state_map = ms.StateMap(
        arm, panda.model, mj_only={"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02}
    )
    q_arm = pin.randomConfiguration(arm)
    qpos = state_map.q_pin_to_mj(q_arm)
    assert np.array_equal(qpos, panda.map.q_pin_to_mj(np.r_[q_arm, 0.02, 0.02]))
    assert np.array_equal(state_map.q_mj_to_pin(qpos), q_arm)
    assert np.all(state_map.tau_pin_to_mj_ctrl(np.ones(arm.nv))[-2:] == 0)
    with pytest.raises(ValueError, match="root_joint"):
        ms.StateMap(example_robot_data.load("anymal").model, panda.model)


PENDULUM_URDF = """<robot name="pendulum">
  <link name="base"><inertial><mass value="1"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0.3 0 0.1"/><mass value="2"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial>
    <collision><geometry><box size="0.6 0.05 0.05"/></geometry></collision></link>
  <link name="tip"><inertial><origin xyz="0.1 0.05 0"/><mass value="0.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="spin" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 1 1"/>
    <origin xyz="0 0 1" rpy="0.3 0 0"/><limit effort="5" velocity="10"/></joint>
  <joint name="slide" type="prismatic"><parent link="arm"/><child link="tip"/><axis xyz="1 0 0"/>
    <origin xyz="0.6 0 0"/><limit effort="7" lower="-0.5" upper="0.5" velocity="1"/></joint>
</robot>"""


def test_unbounded_revolute_and_prismatic_joints(tmp_path):
    """pinocchio's continuous joint (q = cos, sin) against a MuJoCo hinge angle, and an unaligned axis."""
    urdf = tmp_path / "pendulum.urdf"
    urdf.write_text(PENDULUM_URDF)
    model = pin.buildModelFromUrdf(str(urdf))
    assert model.joints[1].nq == 2
    sim = ms.MujocoSim(model, ms.build_mujoco_model(urdf, floating_base=False, ground=False))
    data, rng = model.createData(), np.random.default_rng(5)
    for _ in range(5):
        q, v = random_state(model, rng)
        sim.set_state(q, v)
        assert np.allclose(sim.map.q_mj_to_pin(sim.data.qpos), q, rtol=0, atol=1e-15)
        pin.forwardKinematics(model, data, q, v)
        pin.updateFramePlacements(model, data)
        tip = data.oMf[model.getFrameId("tip")]
        assert np.abs(sim.data.xpos[sim.model.body("tip").id] - tip.translation).max() < TOL
        assert np.abs(sim.data.xmat[sim.model.body("tip").id].reshape(3, 3) - tip.rotation).max() < TOL
        sim.set_state(q)
        gravity = pin.computeGeneralizedGravity(model, data, q)
        assert np.abs(sim.map.f_mj_to_pin(sim.data.qpos, sim.data.qfrc_bias) - gravity).max() < TOL * 10
    assert np.array_equal(sim.model.actuator_ctrlrange, [[-5.0, 5.0], [-7.0, 7.0]])


def hold_static_torques(sim, q, tau, seconds=0.5):
    """Simulates with tau held constant from q at rest: (base displacement, tilt, largest horizontal foot
    slip), printed."""
    sim.set_state(q)
    base = sim.model.body("base").id
    feet, rotation = np.array([sim.data.xpos[sim.model.body(f).id] for f in FEET]), sim.data.xmat[base].copy()
    sim.step(tau, n=round(seconds / sim.model.opt.timestep))
    q_end, v_end = sim.state()
    shift = np.linalg.norm(q_end[:3] - q[:3])
    tilt = np.linalg.norm(pin.log3(rotation.reshape(3, 3).T @ sim.data.xmat[base].reshape(3, 3)))
    slip = np.linalg.norm([sim.data.xpos[sim.model.body(f).id][:2] for f in FEET] - feet[:, :2], axis=1).max()
    print(
        f"\n{seconds} s of static torques: base moved {shift * 1e3:.4f} mm, tilted {np.degrees(tilt):.5f}"
        f" deg, feet slipped {slip * 1e3:.4f} mm, max |v| {np.abs(v_end).max():.1e}"
    )
    return shift, tilt, slip


def test_anymal_stands_still_under_static_torques(anymal):
    """The precondition of closed-loop MPC: ANYmal at "standing" with the static torques of four point
    contacts held constant (no feedback) stays where it is for 0.5 s, when it starts resting in its soft
    contacts.
    Measured: the base moves 0.04 mm and tilts 0.09 deg (a rocking mode growing ~1.5x per 50 ms: constant
    torques are unstable on their own), the feet slip 0.02 mm."""
    model = anymal.map.pin_model
    q = ms.touching_ground(model, model.referenceConfigurations["standing"], FEET)
    tau, forces = ms.static_standing_torques(model, q, FEET)
    assert np.isclose(forces[:, 2].sum(), pin.computeTotalMass(model) * 9.81)
    depth = ms.soft_contact_depth(anymal, q, tau)
    print(f"\nsoft-contact depth at rest: {depth * 1e3:.3f} mm")
    assert 1e-3 < depth < 1e-2  # MuJoCo's default solref/solimp: a few millimetres
    q[2] -= depth
    shift, tilt, slip = hold_static_torques(anymal, q, tau)
    assert shift < 1e-3 and tilt < np.radians(0.5) and slip < 1e-4


DROPPED = "measured: the feet sink ~6 mm into the soft contacts, which sets off the open-loop instability of "
DROPPED += "constant torques: the base moves ~50 mm in 0.5 s"


@pytest.mark.xfail(strict=True, reason=DROPPED)
def test_anymal_stands_still_when_dropped_from_touching(anymal):
    """The same started with the spheres exactly touching the ground (no contact force yet)."""
    model = anymal.map.pin_model
    q = ms.touching_ground(model, model.referenceConfigurations["standing"], FEET)
    shift, _, slip = hold_static_torques(anymal, q, ms.static_standing_torques(model, q, FEET)[0])
    assert shift < 3e-3


def test_render_anymal_standing(anymal, tmp_path):
    model = anymal.map.pin_model
    path = tmp_path / "anymal.png"
    try:
        image = mr.render(anymal, model.referenceConfigurations["standing"], path, width=320, height=240)
    except RuntimeError as error:
        pytest.skip(f"no OpenGL backend: {error}")
    import matplotlib.image

    written = matplotlib.image.imread(path)
    assert image.shape == (240, 320, 3) and written.shape[:2] == (240, 320)
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 10  # not all one colour


def test_missing_gl_backend_is_a_clear_error():
    """MUJOCO_GL names a backend whose library is missing: a RuntimeError that says how to get one."""
    script = f"""
import importlib.util
spec = importlib.util.spec_from_file_location("r", {str(KIDO_DIR / "mujoco_render.py")!r})
r = importlib.util.module_from_spec(spec)
spec.loader.exec_module(r)
try:
    r.gl_context(8, 8)
    print("works")
except RuntimeError as error:
    print("RuntimeError", error)
"""
    env = dict(os.environ, MUJOCO_GL="osmesa")
    env.pop("PYOPENGL_PLATFORM", None)
    out = subprocess.run(
        [sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=120
    ).stdout
    if out.startswith("works"):
        pytest.skip("OSMesa is installed here: no missing backend to test")
    assert out.startswith("RuntimeError") and "apt-get install" in out and "MUJOCO_GL" in out
