#!/usr/bin/env bash
# The main job: set everything up, start the scene-understanding graph on the
# simulated robot, print the segments that arrive, and stop by itself.
#   bash ros2_ws/demo.sh [SECONDS]      (default 30; Ctrl-C stops earlier)
set -euo pipefail
WS="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
DURATION="${1:-30}"
bash "$WS/setup.sh"
set +u
# shellcheck disable=SC1091
source "$WS/env.sh"
set -u
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
echo "[demo] ROS_DOMAIN_ID=$ROS_DOMAIN_ID, discovery on loopback; running for $DURATION s"
python "$WS/tools/launch_runner.py" "$WS/launch/scene_graph.launch.yaml" &
RUNNER=$!
stop() { kill -TERM "$RUNNER" 2>/dev/null || true; wait "$RUNNER" 2>/dev/null || true; }
trap 'stop; exit 130' INT TERM
STATUS=0
python "$WS/tools/scene_monitor.py" --duration "$DURATION" --require 1 || STATUS=$?
stop
trap - INT TERM
exit "$STATUS"
