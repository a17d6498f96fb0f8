#!/usr/bin/env bash
# Sets up kido and runs the main demo (the paper's Fig. 2 reaching problem on a 7-DOF arm).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
.venv/bin/python examples/arm_reaching.py "$@"
