"""`python -m kido --cmake-prefix-path` prints the CMAKE_PREFIX_PATH for find_package(kido)."""

import sys

from ._paths import cmake_prefix_path

if __name__ == "__main__":
    if "--cmake-prefix-path" in sys.argv[1:]:
        print(cmake_prefix_path())
    else:
        print("usage: python -m kido --cmake-prefix-path")
        sys.exit(2)
