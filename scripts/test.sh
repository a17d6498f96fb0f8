#!/usr/bin/env bash
# Sets up kido and runs every test: C++ (GoogleTest through ctest, against the installed CMake package),
# the benchmark's quick mode, and Python (pytest).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh

if [ ! -f /usr/include/gtest/gtest.h ] && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
  apt-get update -q >/dev/null && apt-get install -y -q libgtest-dev >/dev/null
fi

prefix=$(.venv/bin/python -m kido --cmake-prefix-path)
# -Ukido_DIR: always test the kido just installed, not one a previous configure cached.
cmake -S tests/cpp -B build/tests-cpp -G Ninja -Ukido_DIR -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix"
cmake --build build/tests-cpp -j2
(cd build/tests-cpp && ctest --output-on-failure)

# The benchmark in quick mode: checks that kido and crocoddyl solve the same problem correctly (not speed).
kido_prefix=$(.venv/bin/python -c "import kido, os; print(os.path.dirname(kido.__file__))")
KIDO_CMAKE_PREFIX="$kido_prefix" bash bench/run.sh --quick

.venv/bin/python -m pytest tests/python -q
