#!/usr/bin/env bash
# The main job: set everything up, start the scene-understanding graph on the
# simulated robot, print the segments that arrive, then ask where new objects
# belong in a generated office, how to place a perceived plate in a dish rack,
# and what a watched person does next; stop by itself.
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
unset ROS_STATIC_PEERS  # unicast discovery to them whatever the range
echo "[demo] ROS_DOMAIN_ID=$ROS_DOMAIN_ID, discovery on loopback; running for $DURATION s"
python "$WS/tools/launch_runner.py" "$WS/launch/scene_graph.launch.yaml" &
RUNNER=$!
stop() { kill -TERM "$RUNNER" 2>/dev/null || true; wait "$RUNNER" 2>/dev/null || true; }
trap 'stop; exit 130' INT TERM
STATUS=0
# 1. What the robot sees: the simulated Kinect's cloud, segmented, as it arrives.
python "$WS/tools/scene_monitor.py" --duration "$DURATION" --require 1 || STATUS=$?
# 2. Where new objects belong: a generated office, arranged with hallucinated humans.
if [ "$STATUS" -eq 0 ]; then
  echo "[demo] arranging objects in a generated office (sim_bridge generate_scene -> ilcrf_node arrange_objects)"
  python "$WS/tools/arrangement_demo.py" --room-type office --seed 0 || STATUS=$?
fi
# 3. How to place an object it has only seen: a martini glass in a dish rack, ranked and checked
#    (a task the shipped model does well; docs/results/placing.md has every task, failures included).
if [ "$STATUS" -eq 0 ]; then
  echo "[demo] placing a perceived martini glass in a dish rack (placing_node plan_placements, check_stability)"
  python "$WS/tools/placing_demo.py" --object martini_glass --area rack3 --top-k 3 || STATUS=$?
fi
# 4. What a watched person does next: real UTKinect skeletons (skipped without the shared data).
if [ "$STATUS" -eq 0 ]; then
  echo "[demo] anticipating a person's next 3 s (anticipation_node anticipate, real UTKinect skeletons)"
  python "$WS/tools/anticipation_demo.py" --sequence s01_e01 --action pickUp || STATUS=$?
fi
stop
trap - INT TERM
exit "$STATUS"
