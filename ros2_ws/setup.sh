#!/usr/bin/env bash
# Set up the workspace: system packages, the project's virtual environment,
# the fixes the ROS 2 wheels need for custom interfaces, and colcon build.
# Idempotent: each step is skipped when its inputs have not changed.
set -euo pipefail
WS="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
STAMPS="$WS/.setup-stamps"
mkdir -p "$STAMPS"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
log() { printf '[setup] %s\n' "$*"; }

# 1. System packages (open3d imports libusb-1.0.so.0).
if ! dpkg -s libusb-1.0-0 >/dev/null 2>&1; then
  log "installing libusb-1.0-0"
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
  $SUDO apt-get update -qq && $SUDO apt-get install -y -qq libusb-1.0-0 >/dev/null
fi

# 2. Virtual environment with the pinned requirements.
PY="${PYTHON:-python3}"
if [ ! -x "$WS/.venv/bin/python" ]; then
  log "creating $WS/.venv"
  "$PY" -m venv "$WS/.venv"
fi
REQ_HASH=$(sha256sum "$WS/requirements.txt" | cut -d' ' -f1)
if [ "$(cat "$STAMPS/requirements" 2>/dev/null)" != "$REQ_HASH" ]; then
  log "installing requirements (about a minute on a fresh machine)"
  "$WS/.venv/bin/python" -m pip install -q --disable-pip-version-check -r "$WS/requirements.txt"
  echo "$REQ_HASH" > "$STAMPS/requirements"
fi
# shellcheck disable=SC1091
. "$WS/.venv/bin/activate"

# 3. The wheels' CMake exports name include paths of the machine that built them.
PYINC=$(python -c 'import sysconfig; print(sysconfig.get_paths()["include"])')
NPINC=$(python -c 'import numpy; print(numpy.get_include())')
if [ "$(readlink /opt/python/cp311-cp311/include/python3.11 2>/dev/null)" != "$PYINC" ] ||
   [ "$(readlink /opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include 2>/dev/null)" != "$NPINC" ]; then
  log "linking the include paths the ROS wheels expect"
  mkdir -p /opt/python/cp311-cp311/include /opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core
  ln -sfn "$PYINC" /opt/python/cp311-cp311/include/python3.11
  ln -sfn "$NPINC" /opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include
fi

# 4. colcon build, skipped when no source file is newer than the last build.
cd "$WS"
SRC="$(dirname "$WS")/src"
if [ -f "$STAMPS/colcon" ] && [ -f "$WS/install/setup.bash" ] &&
   [ -z "$(find "$SRC" -type f -newer "$STAMPS/colcon" -not -path '*/__pycache__/*' -print -quit)" ] &&
   [ -z "$(find "$SRC" -mindepth 1 -maxdepth 1 -type d -newer "$STAMPS/colcon" -print -quit)" ]; then
  log "build is up to date"
else
  log "colcon build"
  touch "$STAMPS/colcon.new"
  AMENT_PREFIX_PATH="$VIRTUAL_ENV" colcon --log-base "$WS/log" build \
    --base-paths "$SRC" --build-base "$WS/build" --install-base "$WS/install" \
    --symlink-install --event-handlers console_cohesion- summary+ \
    --cmake-args -DBUILD_TESTING=OFF -Wno-dev
  mv "$STAMPS/colcon.new" "$STAMPS/colcon"
fi
log "ready: source ros2_ws/env.sh"
