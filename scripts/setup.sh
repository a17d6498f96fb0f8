#!/usr/bin/env bash
# Creates .venv in the checkout, installs the pinned dependencies and builds/installs kido into it.
set -euo pipefail
cd "$(dirname "$0")/.."

for tool in python3 cmake g++; do
  command -v "$tool" >/dev/null || { echo "setup: '$tool' is required (e.g. apt-get install python3-venv cmake g++)" >&2; exit 1; }
done
if ! command -v ccache >/dev/null && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
  # Optional: speeds up rebuilds a lot (pinocchio-heavy translation units).
  (apt-get install -y -q ccache >/dev/null 2>&1 || (apt-get update -q >/dev/null 2>&1 && apt-get install -y -q ccache >/dev/null 2>&1)) || true
fi

[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q -r requirements.txt
# --no-build-isolation: kido compiles against the pinocchio/Eigen of this environment (pinned above).
.venv/bin/python -m pip install -q --no-build-isolation .
.venv/bin/python -c "import kido; print('kido', kido.__version__, 'installed in .venv')"
