#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer run of the C++ tests: builds the kido core instrumented
# (-O1 -g, assertions on), installs it into build/sanitize/install, builds tests/cpp against that install
# with the same flags and runs ctest. Exits non-zero on any test failure or sanitizer report.
# Needs the environment of scripts/setup.sh (pinocchio, Eigen from the cmeel wheels): the venv is
# $KIDO_VENV, by default .venv in the checkout. pinocchio's compiled library is not instrumented; the
# header templates kido uses (most of the dynamics) are.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
venv=${KIDO_VENV:-$root/.venv}
[ -x "$venv/bin/python" ] || { echo "sanitize: no Python at $venv/bin/python: run scripts/setup.sh or set KIDO_VENV" >&2; exit 1; }
cmeel=$("$venv/bin/python" -c "import sysconfig; print(sysconfig.get_paths()['purelib'])")/cmeel.prefix
[ -d "$cmeel" ] || { echo "sanitize: no cmeel prefix at $cmeel: run scripts/setup.sh" >&2; exit 1; }

out=$root/build/sanitize
san="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
# RelWithDebInfo with -O1 and without -DNDEBUG: Eigen's (and pinocchio's header) assertions are checked too.
common=(-G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g"
        -DCMAKE_CXX_FLAGS="$san" -DCMAKE_EXE_LINKER_FLAGS="$san" -DCMAKE_SHARED_LINKER_FLAGS="$san")
if command -v ccache >/dev/null; then common+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi

# abort_on_error: a report kills the test (non-zero exit). Leak detection works in this container (LSan
# needs ptrace-like thread suspension; it is on). halt_on_error + -fno-sanitize-recover: the first UB report
# ends the test.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

t0=$(date +%s)
cmake -S . -B "$out/core" "${common[@]}" -DKIDO_BUILD_PYTHON=OFF -DCMAKE_PREFIX_PATH="$cmeel" \
      -DCMAKE_INSTALL_PREFIX="$out/install"
cmake --build "$out/core" -j2
cmake --install "$out/core" >/dev/null
# -Ukido_DIR: always the kido just installed (and never the pip-installed one of the venv).
cmake -S tests/cpp -B "$out/tests-cpp" "${common[@]}" -Ukido_DIR -Dkido_DIR="$out/install/lib/cmake/kido" \
      -DCMAKE_PREFIX_PATH="$out/install;$cmeel"
cmake --build "$out/tests-cpp" -j2
t1=$(date +%s)

# test_allocation counts through ASan's malloc hook here (it cannot replace malloc/new under ASan).
(cd "$out/tests-cpp" && ctest --output-on-failure -j2)
t2=$(date +%s)
echo "sanitize: ASan + UBSan clean (build $((t1 - t0)) s, tests $((t2 - t1)) s)"
