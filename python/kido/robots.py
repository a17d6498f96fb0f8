"""Robots from example-robot-data by name, ready for kido: arms, hands, quadrupeds, bipeds and humanoids.

load(name) builds the pinocchio model as example-robot-data's own loader (``example_robot_data.load``) does:
the same URDF, a free-flyer root joint for the robots its loader declares floating (legged robots, drones,
mobile manipulators), and from the SRDF the reference configurations ("standing", "half_sitting", ...) and
rotor inertias. It skips the visual and collision meshes kido does not use (seconds to a minute per robot),
except for the few loaders that edit the model in Python (e.g. ``talos_legs``), which run as they are.
"""

from pathlib import Path

from ._kido import Robot

# Joints kido locks by default (fixed at the neutral configuration): the Panda's fingers, as kido's
# examples and the paper's 7-DOF arm use it.
_LOCKED = {
    "panda": ["panda_finger_joint1", "panda_finger_joint2"],
    "panda_collision": ["panda_finger_joint1", "panda_finger_joint2"],
}

# Loaders whose __init__ changes only geometry (collision capsules): their model is the standard one.
_GEOMETRY_ONLY_LOADERS = {"panda_collision"}


def _loaders() -> dict:
    from example_robot_data.robots_loader import ROBOTS

    return ROBOTS


def _loader(name: str):
    loaders = _loaders()
    if name not in loaders:
        raise ValueError(f"unknown robot '{name}'; available: {', '.join(available())}")
    return loaders[name]


def example_robot_data_dir() -> Path:
    """The robots/ folder of the installed example-robot-data wheel."""
    import example_robot_data

    return Path(example_robot_data.getModelPath("panda_description/urdf/panda.urdf")).resolve()


def available() -> list:
    """Every robot name of example-robot-data's loader list (see load() for the ones that do not load)."""
    return sorted(_loaders())


def urdf_path(name: str) -> str:
    """Absolute path of the robot's URDF (ValueError for the SDF-described ones)."""
    cls = _loader(name)
    if not cls.urdf_filename:
        raise ValueError(f"robot '{name}' is described by an SDF file, not a URDF")
    return str(example_robot_data_dir() / cls.path / cls.urdf_subpath / cls.urdf_filename)


def srdf_path(name: str):
    """Absolute path of the robot's SRDF, or None."""
    cls = _loader(name)
    if not cls.srdf_filename:
        return None
    return str(example_robot_data_dir() / cls.path / cls.srdf_subpath / cls.srdf_filename)


def reference_posture(name: str):
    """The reference configuration example-robot-data's loader starts from (its q0), e.g. "standing", or
    None when it uses the neutral configuration. robot.reference_configuration(reference_posture(name))."""
    cls = _loader(name)
    return cls.ref_posture if cls.srdf_filename else None


def has_floating_base(name: str) -> bool:
    """Whether example-robot-data builds the robot with a free-flyer root joint."""
    return bool(_loader(name).free_flyer)


def pinocchio_model(name: str):
    """The pinocchio.Model of the robot, as example-robot-data's loader builds it (without geometry)."""
    import pinocchio as pin
    from example_robot_data.utils import RobotLoader, readParamsFromSrdf

    cls = _loader(name)
    custom = cls.__init__ is not RobotLoader.__init__ and name not in _GEOMETRY_ONLY_LOADERS
    if custom or not cls.urdf_filename:
        # The loader's own Python (model surgery, SDF parsing, scaling), meshes included.
        try:
            return cls().robot.model
        except ImportError as e:  # e.g. cassie: an SDF, which needs pinocchio built with sdformat
            raise ValueError(f"example-robot-data cannot build robot '{name}' here: {e}") from e
    path = urdf_path(name)
    model = (
        pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
        if cls.free_flyer
        else pin.buildModelFromUrdf(path)
    )
    srdf = srdf_path(name)
    if srdf is not None:
        # Reference configurations and rotor inertias (armature) as the loader reads them.
        readParamsFromSrdf(model, srdf, False, cls.has_rotor_parameters, None)
    return model


def load(name: str, locked_joints=None) -> Robot:
    """A kido.Robot by name (see available()), e.g. load("panda") (7-DOF, fingers locked), load("anymal")
    (free-flyer + 12 joints, reference configuration "standing"), load("talos") (free-flyer + 32 joints,
    "half_sitting"). locked_joints overrides the default locked joints (the Panda's fingers).

    Raises ValueError for robots kido cannot represent: robots whose root joint is unactuated but not a
    free-flyer (e.g. a planar mobile base), or with nothing to actuate."""
    locked = _LOCKED.get(name, []) if locked_joints is None else list(locked_joints)
    return Robot(pinocchio_model(name), locked_joints=locked)


__all__ = [
    "available",
    "example_robot_data_dir",
    "has_floating_base",
    "load",
    "pinocchio_model",
    "reference_posture",
    "srdf_path",
    "urdf_path",
]
