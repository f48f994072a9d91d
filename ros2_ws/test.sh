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
# the rmw sends unicast discovery to static peers whatever the range (even if env.sh kept
# them under HH_NETWORK=subnet): the tests name none
unset ROS_STATIC_PEERS
# A domain of this run's own (50-99), so that parallel runs do not hear each other.
export ROS_DOMAIN_ID="${HH_TEST_DOMAIN_ID:-$(( 50 + RANDOM % 50 ))}"
# One BLAS thread per process: the tests start several processes on 2 cores, and
# OpenBLAS's own threads oversubscribe them (small-matrix code ran ~50x slower).
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"
echo "[test] ROS_DOMAIN_ID=$ROS_DOMAIN_ID, discovery on loopback"
cd "$(dirname "$WS")"
exec python -m pytest "$@"
