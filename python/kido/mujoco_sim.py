"""A bridge between pinocchio models and MuJoCo: model building and the state map (pictures: mujoco_render).

Self-contained (numpy, pinocchio, mujoco): it does not need kido's compiled core.

    model = pin_robot.model                     # e.g. example_robot_data.load("anymal").model
    mj_model = build_mujoco_model(urdf, floating_base=True, foot_frames=("LF_FOOT", "RF_FOOT", ...))
    sim = MujocoSim(model, mj_model)
    sim.set_state(q, v)                         # pinocchio q, v
    sim.step(tau)                               # pinocchio torques (nv, or nv - 6 with a floating base)
    kido.mujoco_render.render(sim, q, "standing.png")   # offscreen picture (mujoco_render.py)

Conventions (checked by tests/python/test_mujoco_sim.py):
- pinocchio free-flyer: q = (position, quaternion x, y, z, w), v = (linear, angular) velocity of the base
  frame, both in BASE axes; generalized forces (force, torque) in base axes.
- MuJoCo free joint: qpos = (position, quaternion w, x, y, z), qvel = (linear velocity in WORLD axes, angular
  velocity in BODY axes); qfrc = (force in world axes, torque in body axes).
- Other joints (revolute, prismatic: one coordinate each) are matched by name and agree in sign; pinocchio's
  unbounded revolute joint (q = cos, sin) maps to a MuJoCo hinge angle.
"""

import os
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

_MUJOCO_MESHES = (".stl", ".obj", ".msh")  # mesh formats MuJoCo reads (not .dae)
_FREE = int(mujoco.mjtJoint.mjJNT_FREE)
_SCALAR = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))  # one coordinate
_LIMITED, _UNLIMITED = mujoco.mjtLimited.mjLIMITED_TRUE, mujoco.mjtLimited.mjLIMITED_FALSE
_SHAPE, _CONTACT = 2, 1  # contype bits: URDF shapes never touch anything; foot spheres touch the ground


def _resolve_uri(uri: str, urdf_dir: Path, package_dirs) -> Path:
    """Absolute path of a URDF mesh filename: package://pkg/rest, file://path or relative to the URDF."""
    if uri.startswith("file://"):
        uri = uri[len("file://") :]
    if not uri.startswith("package://"):
        return (urdf_dir / uri).resolve()
    package, _, rest = uri[len("package://") :].partition("/")
    roots = [Path(d) for d in package_dirs or ()]
    roots += [Path(d) for d in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if d]
    roots += urdf_dir.resolve().parents  # e.g. .../share/example-robot-data/robots/x/robots/x.urdf
    for root in roots:  # a directory holding the package, or the package's own directory
        for candidate in [root / package / rest] + ([root / rest] if root.name == package else []):
            if candidate.is_file():
                return candidate.resolve()
    raise FileNotFoundError(f"cannot resolve '{uri}' (package_dirs={package_dirs}, URDF in {urdf_dir})")


def _mujoco_urdf(urdf_path, package_dirs, shapes: bool) -> str:
    """The URDF text MuJoCo can load: visuals removed (discardvisual drops them anyway, and MuJoCo cannot read
    .dae), collision meshes MuJoCo cannot read removed, the others with absolute paths, a <mujoco> element."""
    urdf_path = Path(urdf_path)
    root = ET.parse(urdf_path).getroot()
    for link in root.iter("link"):
        for visual in link.findall("visual"):
            link.remove(visual)
        for collision in link.findall("collision"):
            mesh = collision.find("geometry/mesh")
            if not shapes or (
                mesh is not None and Path(mesh.get("filename", "")).suffix.lower() not in _MUJOCO_MESHES
            ):
                link.remove(collision)
            elif mesh is not None:
                mesh.set("filename", str(_resolve_uri(mesh.get("filename"), urdf_path.parent, package_dirs)))
    compiler = dict(fusestatic="false", balanceinertia="true", boundinertia="1e-5", discardvisual="true")
    compiler.update(strippath="false", inertiafromgeom="false")  # masses from the URDF <inertial> only
    ET.SubElement(ET.SubElement(root, "mujoco"), "compiler", compiler)
    return ET.tostring(root, encoding="unicode")


def build_mujoco_spec(
    urdf_path,
    *,
    floating_base: bool,
    package_dirs=None,
    foot_frames=(),
    foot_radius: float = 0.02,
    ground: bool = True,
    friction: float = 1.0,
    torque_limits: bool = True,
    timestep: float = 1e-3,
    shapes: bool = True,
) -> mujoco.MjSpec:
    """The mujoco.MjSpec of a URDF robot (e.g. from example-robot-data), for simulation and pictures.

    URDF bodies keep their names (fusestatic="false"), masses and centres of mass come from the URDF;
    MuJoCo's compiler may change rotational inertias (balanceinertia, boundinertia=1e-5). floating_base adds a
    free joint "root_joint" to the root body. Contacts: only a sphere (radius foot_radius) centred on each of
    foot_frames (URDF link names) against a ground plane z = 0 (if ground), both with the given friction; the
    URDF's collision shapes are kept for pictures (shapes=True) but never collide. One motor (torque) actuator
    per hinge/slide joint, named as the joint, ctrlrange = the URDF effort limit if torque_limits. A URDF
    <mimic> becomes a MuJoCo equality constraint, URDF <dynamics> damping/friction MuJoCo passive forces
    (pinocchio's dynamics ignore both). Solver options: elliptic friction cone, impratio 100, 5 noslip
    iterations, timestep (1e-3 s). package_dirs: directories holding the packages of package:// mesh URIs
    (as in pinocchio), or these packages' own directories; ROS_PACKAGE_PATH and the URDF's ancestor
    directories are searched after them. Edit the spec (obstacles, cameras...) before
    compile(), or use build_mujoco_model.
    """
    spec = mujoco.MjSpec.from_string(_mujoco_urdf(urdf_path, package_dirs, shapes))
    spec.option.timestep = timestep
    # without these three a standing quadruped's loaded feet creep by centimetres (design/toolchain.md)
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 100
    spec.option.noslip_iterations = 5
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 1920, 1080
    spec.visual.headlight.ambient, spec.visual.headlight.diffuse = [0.3] * 3, [0.5] * 3
    sun = spec.worldbody.add_light(type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, pos=[0, 0, 5])
    sun.dir, sun.castshadow = [-0.3, 0.2, -1.0], False
    for geom in spec.geoms:  # the URDF's collision shapes: for pictures only, they collide with nothing
        geom.contype, geom.conaffinity, geom.rgba = _SHAPE, 0, [0.55, 0.6, 0.7, 1.0]
    roots = list(spec.worldbody.bodies)
    if floating_base:
        if len(roots) != 1:
            raise ValueError(f"a floating base needs one root body, found {[b.name for b in roots]}")
        roots[0].add_freejoint(name="root_joint")  # pinocchio's default name for the free-flyer
    contact = dict(contype=_CONTACT, conaffinity=_CONTACT, condim=3, friction=[friction, 0.005, 0.0001])
    for name in foot_frames:
        body = spec.body(name)
        if body is None:
            raise ValueError(f"foot frame '{name}' is not a link of {urdf_path}")
        sphere = body.add_geom(name=f"{name}_sphere", type=mujoco.mjtGeom.mjGEOM_SPHERE, **contact)
        sphere.size, sphere.rgba = [foot_radius, 0, 0], [0.9, 0.3, 0.2, 1.0]
    if ground:
        plane = spec.worldbody.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, **contact)
        plane.size, plane.rgba = [0, 0, 0.05], [0.8, 0.8, 0.75, 1.0]
    for joint in spec.joints:
        if joint.type in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
            low, high = joint.actfrcrange  # the URDF effort limit
            limited = torque_limits and high > low
            motor = spec.add_actuator(name=joint.name, target=joint.name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
            motor.ctrllimited = _LIMITED if limited else _UNLIMITED
            motor.ctrlrange = [low, high] if limited else [0, 0]
            if not torque_limits:
                joint.actfrclimited = _UNLIMITED
    return spec


def build_mujoco_model(urdf_path, *, floating_base: bool, **options) -> mujoco.MjModel:
    """build_mujoco_spec(...).compile(), with the same keyword arguments."""
    return build_mujoco_spec(urdf_path, floating_base=floating_base, **options).compile()


def _rotation(w, x, y, z) -> np.ndarray:
    """The rotation matrix of a quaternion (normalized here)."""
    return pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()


class StateMap:
    """The one place where states, torques and forces are converted between pinocchio and MuJoCo.

    Joints are matched by name (a pinocchio free-flyer also matches the single MuJoCo free joint under
    another name). A pinocchio joint missing in MuJoCo is an error. A MuJoCo joint missing in pinocchio
    (e.g. the fingers of an arm whose pinocchio model has them locked) is an error unless mj_only gives its
    qpos value: q_pin_to_mj writes that value, v_pin_to_mj a zero velocity, tau_pin_to_mj_ctrl a zero
    control, the mj->pin maps drop it. See the module docstring for the free-joint conventions.
    """

    def __init__(self, pin_model: pin.Model, mj_model: mujoco.MjModel, *, mj_only=None):
        self.pin_model, self.mj_model = pin_model, mj_model
        mj_only = dict(mj_only or {})
        types = [int(t) for t in mj_model.jnt_type]
        free_mj = [j for j in range(mj_model.njnt) if types[j] == _FREE]
        by_name = {mj_model.joint(j).name: j for j in range(mj_model.njnt)}
        self._free, self._scalar, self._circle, matched = [], [], [], set()
        for jid in range(1, pin_model.njoints):
            joint, name = pin_model.joints[jid], pin_model.names[jid]
            free = joint.shortname() == "JointModelFreeFlyer"
            if free and name not in by_name and len(free_mj) == 1:
                by_name[name] = free_mj[0]
            if name not in by_name:
                raise ValueError(f"pinocchio joint '{name}' has no MuJoCo joint of that name")
            j = by_name[name]
            matched.add(j)
            row = (joint.idx_q, joint.idx_v, mj_model.jnt_qposadr[j], mj_model.jnt_dofadr[j])
            if free and types[j] == _FREE:
                if not pin_model.jointPlacements[jid].isIdentity():
                    raise ValueError(f"free-flyer '{name}' must be placed at the identity in pinocchio")
                self._free.append(row)
            elif joint.nv == 1 and types[j] in _SCALAR:
                (self._scalar if joint.nq == 1 else self._circle).append(row)
            else:
                mj_type = mujoco.mjtJoint(types[j]).name
                raise ValueError(f"joint '{name}': pinocchio {joint.shortname()} vs MuJoCo {mj_type}")
        self._fixed = {}  # MuJoCo qpos address -> value, for MuJoCo-only joints
        for j in sorted(set(range(mj_model.njnt)) - matched):
            name = mj_model.joint(j).name
            if name not in mj_only:
                raise ValueError(
                    f"MuJoCo joint '{name}' is not in the pinocchio model: pass mj_only={{'{name}': q}}"
                )
            if types[j] not in _SCALAR:
                raise ValueError(f"mj_only: MuJoCo joint '{name}' is not a hinge or slide joint")
            self._fixed[mj_model.jnt_qposadr[j]] = float(mj_only[name])
        s = np.array(self._scalar, dtype=int).reshape(-1, 4).T
        self._pq, self._pv, self._mq, self._mv = s
        # per MuJoCo actuator: the pinocchio velocity index of its joint (-1: MuJoCo-only joint), its gear
        dof_to_pin_v = {r[3]: r[1] for r in self._scalar + self._circle}
        dof_to_pin_v.update({mj_model.jnt_dofadr[j]: -1 for j in range(mj_model.njnt) if j not in matched})
        self.actuated_v = np.zeros(mj_model.nu, dtype=int)
        self._gear = mj_model.actuator_gear[:, 0].copy()
        for a in range(mj_model.nu):
            dof = mj_model.jnt_dofadr[mj_model.actuator_trnid[a, 0]]
            if int(mj_model.actuator_trntype[a]) != int(mujoco.mjtTrn.mjTRN_JOINT) or dof not in dof_to_pin_v:
                raise ValueError(
                    f"actuator '{mj_model.actuator(a).name}' does not drive a hinge or slide joint"
                )
            self.actuated_v[a] = dof_to_pin_v[dof]
        # with a free-flyer first in v, torques may also be given without its 6 (zero) entries
        self._tau_offsets = (0, 6) if self._free and self._free[0][1] == 0 else (0,)

    def q_pin_to_mj(self, q_pin) -> np.ndarray:
        """MuJoCo qpos of a pinocchio configuration."""
        qpos = self.mj_model.qpos0.copy()
        qpos[self._mq] = q_pin[self._pq]
        for pq, _, mq, _ in self._free:
            qpos[mq : mq + 3] = q_pin[pq : pq + 3]
            qpos[mq + 3], qpos[mq + 4 : mq + 7] = q_pin[pq + 6], q_pin[pq + 3 : pq + 6]  # xyzw -> wxyz
        for pq, _, mq, _ in self._circle:
            qpos[mq] = np.arctan2(q_pin[pq + 1], q_pin[pq])
        for mq, value in self._fixed.items():
            qpos[mq] = value
        return qpos

    def q_mj_to_pin(self, qpos) -> np.ndarray:
        """pinocchio configuration of a MuJoCo qpos."""
        q = pin.neutral(self.pin_model)
        q[self._pq] = qpos[self._mq]
        for pq, _, mq, _ in self._free:
            q[pq : pq + 3] = qpos[mq : mq + 3]
            q[pq + 3 : pq + 6], q[pq + 6] = qpos[mq + 4 : mq + 7], qpos[mq + 3]  # wxyz -> xyzw
        for pq, _, mq, _ in self._circle:
            q[pq : pq + 2] = np.cos(qpos[mq]), np.sin(qpos[mq])
        return q

    def v_pin_to_mj(self, q_pin, v_pin) -> np.ndarray:
        """MuJoCo qvel of a pinocchio velocity v at configuration q."""
        qvel = np.zeros(self.mj_model.nv)
        qvel[self._mv] = v_pin[self._pv]
        for pq, pv, _, mv in self._free:
            x, y, z, w = q_pin[pq + 3 : pq + 7]
            rotation = _rotation(w, x, y, z)  # base -> world
            qvel[mv : mv + 3], qvel[mv + 3 : mv + 6] = rotation @ v_pin[pv : pv + 3], v_pin[pv + 3 : pv + 6]
        for _, pv, _, mv in self._circle:
            qvel[mv] = v_pin[pv]
        return qvel

    def v_mj_to_pin(self, qpos, qvel) -> np.ndarray:
        """pinocchio velocity of a MuJoCo qvel at qpos."""
        v = np.zeros(self.pin_model.nv)
        v[self._pv] = qvel[self._mv]
        for _, pv, mq, mv in self._free:
            rotation = _rotation(*qpos[mq + 3 : mq + 7])
            v[pv : pv + 3], v[pv + 3 : pv + 6] = rotation.T @ qvel[mv : mv + 3], qvel[mv + 3 : mv + 6]
        for _, pv, _, mv in self._circle:
            v[pv] = qvel[mv]
        return v

    def f_mj_to_pin(self, qpos, qfrc) -> np.ndarray:
        """pinocchio generalized force of a MuJoCo one (e.g. qfrc_bias): the dual of v_pin_to_mj."""
        return self.v_mj_to_pin(qpos, qfrc)  # the free joint's map is a rotation of the linear part only

    def tau_pin_to_mj_ctrl(self, tau) -> np.ndarray:
        """MuJoCo ctrl of pinocchio joint torques: tau of size nv or, with a free-flyer first, nv - 6 (the
        actuated part, v[6:]). ctrl = tau / gear; entries of unactuated joints are ignored; actuators of
        MuJoCo-only joints get 0."""
        tau = np.asarray(tau, dtype=float)
        offset = self.pin_model.nv - tau.size
        if offset not in self._tau_offsets:
            raise ValueError(f"tau has size {tau.size}, expected {self.pin_model.nv} or the actuated part")
        known = self.actuated_v >= 0
        ctrl = np.zeros(self.mj_model.nu)
        ctrl[known] = tau[self.actuated_v[known] - offset] / self._gear[known]
        return ctrl


class MujocoSim:
    """A MuJoCo model and data driven with pinocchio states and torques through a StateMap."""

    def __init__(self, pin_model: pin.Model, mj_model: mujoco.MjModel, *, mj_only=None):
        self.model, self.data = mj_model, mujoco.MjData(mj_model)
        self.map = StateMap(pin_model, mj_model, mj_only=mj_only)

    def set_state(self, q_pin, v_pin=None) -> None:
        """Sets qpos, qvel (zero if v_pin is None) and runs mj_forward."""
        self.data.qpos[:] = self.map.q_pin_to_mj(q_pin)
        self.data.qvel[:] = 0.0 if v_pin is None else self.map.v_pin_to_mj(q_pin, v_pin)
        mujoco.mj_forward(self.model, self.data)

    def state(self):
        """(q, v) in pinocchio's conventions."""
        return self.map.q_mj_to_pin(self.data.qpos), self.map.v_mj_to_pin(self.data.qpos, self.data.qvel)

    def step(self, tau_pin, n: int = 1) -> None:
        """n MuJoCo steps with the pinocchio torques tau_pin held constant."""
        self.data.ctrl[:] = self.map.tau_pin_to_mj_ctrl(tau_pin)
        mujoco.mj_step(self.model, self.data, nstep=n)


def static_standing_torques(model: pin.Model, q, feet):
    """(joint torques, contact forces) holding a floating-base robot still on point feet at q:
    g(q) = S^T tau + sum_i J_i^T f_i with the minimum-norm forces f (world axes, one row per foot) that
    balance the base part of g."""
    data = model.createData()
    gravity = pin.computeGeneralizedGravity(model, data, q)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    frames = [model.getFrameId(f) for f in feet]
    jacobian = np.vstack([pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)[:3] for f in frames])
    forces = np.linalg.lstsq(jacobian[:, :6].T, gravity[:6], rcond=None)[0]
    return gravity[6:] - jacobian[:, 6:].T @ forces, forces.reshape(-1, 3)


def touching_ground(model: pin.Model, q, feet, foot_radius: float = 0.02):
    """q with the base moved vertically so that the lowest foot sphere (radius foot_radius, centred on its
    frame) just touches z = 0."""
    q = np.array(q, dtype=float)
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    q[2] += foot_radius - min(data.oMf[model.getFrameId(f)].translation[2] for f in feet)
    return q


def soft_contact_depth(sim: "MujocoSim", q, tau) -> float:
    """How far the base must be lowered from q for MuJoCo's soft contacts to carry the robot at rest under
    the joint torques tau (zero vertical base acceleration): bisection on [0, 2 cm]."""
    low, high = 0.0, 0.02
    for _ in range(40):
        depth = (low + high) / 2
        lowered = np.array(q, dtype=float)
        lowered[2] -= depth
        sim.set_state(lowered)
        sim.data.ctrl[:] = sim.map.tau_pin_to_mj_ctrl(tau)
        mujoco.mj_forward(sim.model, sim.data)
        low, high = (depth, high) if sim.data.qacc[2] < 0 else (low, depth)
    return depth


def rest_on_ground(sim: "MujocoSim", q, feet, foot_radius: float = 0.02):
    """The configuration a legged robot rests in on the simulator's ground near q: the feet touching z = 0,
    then sunk into the soft contacts as deep as its weight presses them. Start a closed loop here (and build
    its contact references from it): the MPC's model and the simulator then agree on the feet."""
    model = sim.map.pin_model
    q = touching_ground(model, q, feet, foot_radius)
    q[2] -= soft_contact_depth(sim, q, static_standing_torques(model, q, feet)[0])
    return q
