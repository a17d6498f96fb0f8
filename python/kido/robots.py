"""Robots from example-robot-data by name, ready for kido (fixed base, grippers locked)."""

from pathlib import Path

from ._kido import Robot

# name -> (URDF path inside example-robot-data's robots/ folder, joints to lock)
_ROBOTS = {
    "panda": ("panda_description/urdf/panda.urdf", ["panda_finger_joint1", "panda_finger_joint2"]),
}


def example_robot_data_dir() -> Path:
    """The robots/ folder of the installed example-robot-data wheel."""
    import example_robot_data

    return Path(example_robot_data.getModelPath("panda_description/urdf/panda.urdf")).resolve()


def available() -> list:
    """Names accepted by load()."""
    return sorted(_ROBOTS)


def urdf_path(name: str) -> str:
    """Absolute path of the URDF of a robot known to load()."""
    if name not in _ROBOTS:
        raise ValueError(f"unknown robot '{name}'; available: {', '.join(available())}")
    return str(example_robot_data_dir() / _ROBOTS[name][0])


def load(name: str) -> Robot:
    """A kido.Robot by name (see available()), e.g. load("panda"): the 7-DOF Panda arm with its fingers locked."""
    path = urdf_path(name)
    return Robot.from_urdf(path, locked_joints=_ROBOTS[name][1])
