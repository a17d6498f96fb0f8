"""Where the installed C++ package lives, for `find_package(kido)` from CMake."""

from pathlib import Path


def cmake_prefix_path() -> str:
    """CMAKE_PREFIX_PATH entries (';'-separated) for a C++ project using kido::kido: kido's own prefix and
    the cmeel prefix holding pinocchio, Eigen and Boost."""
    import cmeel  # noqa: F401  (installed with pin)

    kido_prefix = Path(__file__).resolve().parent
    site = kido_prefix.parent
    return f"{kido_prefix};{site / 'cmeel.prefix'}"
