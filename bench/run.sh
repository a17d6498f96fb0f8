#!/usr/bin/env bash
# One command for the kido vs crocoddyl benchmark sweep (the paper's Fig. 1): builds the kido core (unless
# KIDO_CMAKE_PREFIX names an installed kido), builds bench/ against it and crocoddyl 3.2.1 from the venv,
# runs bench_sweep with the arguments given here and plots its JSON (bench/plot_sweep.py), e.g.
#   bash bench/run.sh                 # full run (~10 min), build/bench/bench_sweep.json + fig1_*.png
#   bash bench/run.sh --quick         # under a minute; exits non-zero if a correctness check fails
#   bash bench/run.sh --robots panda --horizons 50 --threads 1    # a subset
#   KIDO_CMAKE_PREFIX=.venv/lib/python3.11/site-packages/kido bash bench/run.sh --quick
# Environment: KIDO_VENV (default <repo>/.venv), KIDO_CMAKE_PREFIX (installed kido prefix, skips the core
# build), KIDO_BENCH_BUILD_DIR (default <repo>/build/bench; the default JSON path is inside it),
# KIDO_BENCH_JOBS (build parallelism, default 2), KIDO_BENCH_NO_PLOT=1 (skip the PNGs). The KUKA iiwa row
# needs pybullet_data (kuka_iiwa/model.urdf) importable in the venv, or --iiwa-urdf PATH; it is skipped with
# a note otherwise. Build output goes to stderr, the table to stdout.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${KIDO_VENV:-$ROOT/.venv}"
JOBS="${KIDO_BENCH_JOBS:-2}"
BUILD="${KIDO_BENCH_BUILD_DIR:-$ROOT/build/bench}"

if [[ -x "$VENV/bin/cmeel" ]]; then
  CMEEL_PREFIX="$("$VENV/bin/cmeel" cmake 2>/dev/null | tail -n 1)"
else
  CMEEL_PREFIX="$(ls -d "$VENV"/lib/python3*/site-packages/cmeel.prefix 2>/dev/null | head -n 1 || true)"
fi
if [[ -z "$CMEEL_PREFIX" || ! -d "$CMEEL_PREFIX/lib/cmake/crocoddyl" ]]; then
  echo "bench/run.sh: no crocoddyl CMake package under the venv's cmeel prefix ('$CMEEL_PREFIX');" \
       "expected the venv at $VENV with pin 4.0.0 and crocoddyl 3.2.1 (requirements.txt)" >&2
  exit 2
fi

GENERATOR=()
if command -v ninja >/dev/null 2>&1; then GENERATOR=(-G Ninja); fi
LAUNCHER=()
if command -v ccache >/dev/null 2>&1; then LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi

{
  if [[ -n "${KIDO_CMAKE_PREFIX:-}" ]]; then
    KIDO_PREFIX="$(cd "$KIDO_CMAKE_PREFIX" && pwd)"
    echo "bench/run.sh: using the installed kido in $KIDO_PREFIX"
    KIDO_BENCH_SOURCE="installed package in $KIDO_PREFIX"
  else
    KIDO_PREFIX="$ROOT/build/install-bench"
    # A fresh generator choice needs a fresh build dir: keep whatever the existing cache uses.
    CORE_GEN=("${GENERATOR[@]}")
    if [[ -f "$ROOT/build/dev-bench/CMakeCache.txt" ]]; then CORE_GEN=(); fi
    cmake -S "$ROOT" -B "$ROOT/build/dev-bench" "${CORE_GEN[@]}" "${LAUNCHER[@]}" \
      -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$CMEEL_PREFIX" -DKIDO_BUILD_PYTHON=OFF
    cmake --build "$ROOT/build/dev-bench" -j "$JOBS"
    cmake --install "$ROOT/build/dev-bench" --prefix "$KIDO_PREFIX"
    KIDO_BENCH_SOURCE="$(git -C "$ROOT" describe --always --dirty 2>/dev/null || echo unknown), built in build/dev-bench"
  fi

  BENCH_GEN=("${GENERATOR[@]}")
  if [[ -f "$BUILD/CMakeCache.txt" ]]; then BENCH_GEN=(); fi
  # -Ukido_DIR: re-locate kido on every run, so switching KIDO_CMAKE_PREFIX takes effect.
  cmake -S "$ROOT/bench" -B "$BUILD" "${BENCH_GEN[@]}" "${LAUNCHER[@]}" -Ukido_DIR \
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$KIDO_PREFIX;$CMEEL_PREFIX"
  cmake --build "$BUILD" -j "$JOBS"
} >&2

export KIDO_BENCH_SOURCE

# The Fig. 2 robustness experiment instead of the sweep: bash bench/run.sh --robustness [bench_robustness args]
if [[ "${1:-}" == "--robustness" ]]; then shift; exec "$BUILD/bench_robustness" "$@"; fi
# The constrained arm (issue 4) instead of the sweep: bash bench/run.sh --constrained [bench_constrained args]
if [[ "${1:-}" == "--constrained" ]]; then shift; exec "$BUILD/bench_constrained" "$@"; fi

# The paper's KUKA iiwa, if pybullet's data package is there (a later --iiwa-urdf overrides this).
EXTRA=()
IIWA_DIR="$("$VENV/bin/python" -c 'import pybullet_data; print(pybullet_data.getDataPath())' 2>/dev/null || true)"
if [[ -n "$IIWA_DIR" && -f "$IIWA_DIR/kuka_iiwa/model.urdf" ]]; then EXTRA=(--iiwa-urdf "$IIWA_DIR/kuka_iiwa/model.urdf"); fi

# Where the JSON goes (the same rule as bench_sweep's), for the plot.
JSON="$BUILD/bench_sweep.json"
PLOT=1
prev=""
for a in "$@"; do
  case "$a" in
    --quick) [[ "$JSON" == "$BUILD/bench_sweep.json" ]] && JSON="$BUILD/bench_sweep_quick.json" ;;
    --profile|-h|--help) PLOT=0 ;;
  esac
  if [[ "$prev" == "--json" ]]; then JSON="$a"; fi
  prev="$a"
done
[[ "${KIDO_BENCH_NO_PLOT:-0}" == 1 ]] && PLOT=0

status=0
"$BUILD/bench_sweep" "${EXTRA[@]}" "$@" || status=$?
if [[ "$PLOT" == 1 && -f "$JSON" && ( "$status" == 0 || "$status" == 1 ) ]]; then
  "$VENV/bin/python" "$ROOT/bench/plot_sweep.py" "$JSON" || echo "bench/run.sh: plotting failed" >&2
fi
# --quick also runs the quick modes of the robustness experiment (5 trials) and the constrained arm (checks only).
if [[ " $* " == *" --quick "* ]]; then
  "$BUILD/bench_robustness" --quick --json "$BUILD/bench_robustness_quick.json" || { rc=$?; [[ "$status" != 0 ]] || status=$rc; }
  "$BUILD/bench_constrained" --quick --json "$BUILD/bench_constrained_quick.json" || { rc=$?; [[ "$status" != 0 ]] || status=$rc; }
fi
exit "$status"
