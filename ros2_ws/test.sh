#!/usr/bin/env bash
# Set everything up and run every test: the packages' unit tests (src/*/test)
# and the whole-graph tests (tests/). Extra arguments go to pytest.
set -euo pipefail
WS="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
bash "$WS/setup.sh"
set +u
# shellcheck disable=SC1091
source "$WS/env.sh"
set -u
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
# A domain of this run's own (50-99), so that parallel runs do not hear each other.
export ROS_DOMAIN_ID="${HH_TEST_DOMAIN_ID:-$(( 50 + RANDOM % 50 ))}"
echo "[test] ROS_DOMAIN_ID=$ROS_DOMAIN_ID, discovery on loopback"
cd "$(dirname "$WS")"
exec python -m pytest "$@"
