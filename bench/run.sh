#!/usr/bin/env bash
# One command for the kido vs crocoddyl benchmarks: builds the kido core (unless KIDO_CMAKE_PREFIX names an
# installed kido) and bench/ against crocoddyl 3.2.1 from the venv, runs build/bench/bench with these arguments
# and bench/plot.py on the JSON it wrote (PNGs, tables on stdout), e.g.
#   bash bench/run.sh                 # the Fig. 1 sweep (~10 min): build/bench/bench_sweep.json, fig1_*.png
#   bash bench/run.sh --robustness    # Fig. 2, 200 trials: bench_robustness.json, robustness_fig2.png
#   bash bench/run.sh --constrained   # the constrained arm (issue 4): bench_constrained.json
#   bash bench/run.sh --legged        # the sweep on ANYmal's posture problem (issue 10): bench_legged.json, legged_*.png
#   bash bench/run.sh --quick         # the five quick modes (correctness checks): exit status 1 if one fails
#   bash bench/run.sh --mpc [--quick] # bench/mpc.py, the MPC of issue 12 (no C++ build; kido importable, e.g.
#                                     # PYTHONPATH=build/pykido): bench_mpc.json; its other arguments follow
#   bash bench/run.sh --robots panda --horizons 50 --threads 1    # a subset; --help for every option
# Environment: KIDO_VENV (default <repo>/.venv), KIDO_CMAKE_PREFIX, KIDO_BENCH_BUILD_DIR (default
# <repo>/build/bench), KIDO_BENCH_JOBS (default 2), KIDO_BENCH_NO_PLOT=1. The sweep's KUKA iiwa needs
# pybullet_data importable in the venv, or --iiwa-urdf PATH; it is skipped with a note otherwise.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${KIDO_VENV:-$ROOT/.venv}"
if [[ " $* " == *" --mpc "* ]]; then  # Python only: before (and without) the C++ build
  args=() && for a in "$@"; do [[ "$a" == --mpc ]] || args+=("$a"); done
  exec "$VENV/bin/python" "$ROOT/bench/mpc.py" "${args[@]}"
fi
BUILD="${KIDO_BENCH_BUILD_DIR:-$ROOT/build/bench}"
CMEEL_PREFIX="$(ls -d "$VENV"/lib/python3*/site-packages/cmeel.prefix 2>/dev/null | head -n 1 || true)"
[[ -d "$CMEEL_PREFIX/lib/cmake/crocoddyl" ]] ||
  { echo "bench/run.sh: no crocoddyl CMake package in the venv ($VENV) with pin 4.0.0, crocoddyl 3.2.1" >&2; exit 2; }
build() {  # build SRC BUILD ARGS...: Ninja (unless BUILD exists with another generator), ccache if there
  local generator=() launcher=()
  [[ ! -f "$2/CMakeCache.txt" ]] && command -v ninja >/dev/null && generator=(-G Ninja)
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake -S "$1" -B "$2" "${generator[@]}" "${launcher[@]}" -DCMAKE_BUILD_TYPE=Release "${@:3}"
  cmake --build "$2" -j "${KIDO_BENCH_JOBS:-2}"
}
{
  if [[ -n "${KIDO_CMAKE_PREFIX:-}" ]]; then
    KIDO_PREFIX="$(cd "$KIDO_CMAKE_PREFIX" && pwd)" KIDO_BENCH_SOURCE="installed package in $KIDO_PREFIX"
  else
    KIDO_PREFIX="$ROOT/build/install-bench"
    build "$ROOT" "$ROOT/build/dev-bench" -DCMAKE_PREFIX_PATH="$CMEEL_PREFIX" -DKIDO_BUILD_PYTHON=OFF
    cmake --install "$ROOT/build/dev-bench" --prefix "$KIDO_PREFIX"
    KIDO_BENCH_SOURCE="$(git -C "$ROOT" describe --always --dirty 2>/dev/null || echo unknown), built in build/dev-bench"
  fi
  # -Ukido_DIR: locate kido anew on every run, so that switching KIDO_CMAKE_PREFIX takes effect.
  build "$ROOT/bench" "$BUILD" -Ukido_DIR -DCMAKE_PREFIX_PATH="$KIDO_PREFIX;$CMEEL_PREFIX"
} >&2
export KIDO_BENCH_SOURCE

run() {  # run ARGS...: one experiment, then plot.py on the JSON its last line names (none: --profile, --help)
  local rc=0 json
  "$BUILD/bench" "$@" | tee "$BUILD/last_run.txt" || rc=${PIPESTATUS[0]}
  json="$(sed -n 's/.*JSON written to //p' "$BUILD/last_run.txt")"
  [[ -z "$json" || "${KIDO_BENCH_NO_PLOT:-0}" == 1 ]] ||
    "$VENV/bin/python" "$ROOT/bench/plot.py" "$json" --table || echo "bench/run.sh: plotting failed" >&2
  return "$rc"
}

status=0 name=sweep
for a in "$@"; do case "$a" in --robustness | --constrained | --legged) name=${a#--} ;; esac; done
IIWA_DIR="$("$VENV/bin/python" -c 'import pybullet_data; print(pybullet_data.getDataPath())' 2>/dev/null || true)"
# The paper's KUKA iiwa, from pybullet's data.
[[ "$name" == sweep && " $* " != *" --iiwa-urdf "* && -f "$IIWA_DIR/kuka_iiwa/model.urdf" ]] &&
  set -- --iiwa-urdf "$IIWA_DIR/kuka_iiwa/model.urdf" "$@"
run "$@" || status=$?
if [[ "$name" == sweep && " $* " == *" --quick "* ]]; then  # and the quick modes of the others
  for other in robustness constrained legged; do run "--$other" --quick || { rc=$?; [[ "$status" != 0 ]] || status=$rc; }; done
  "$VENV/bin/python" "$ROOT/bench/mpc.py" --quick || { rc=$?; [[ "$status" != 0 ]] || status=$rc; }
fi
exit "$status"
