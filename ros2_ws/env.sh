# Source this file to use the workspace:  source ros2_ws/env.sh
# It activates the project's virtual environment and the colcon install
# space, and keeps DDS discovery on loopback.
if [ -z "${BASH_VERSION:-}" ]; then
  echo "ros2_ws/env.sh: source it from bash (colcon's setup.bash is bash-only)" >&2
  return 1 2>/dev/null || exit 1
fi
# CDPATH= : a CDPATH entry holding a ros2_ws/ would send cd elsewhere (and make it print)
_hh_ws="$(CDPATH='' cd -- "$(dirname -- "${BASH_SOURCE[0]}")" && pwd)"
if [ ! -x "$_hh_ws/.venv/bin/python" ]; then
  echo "ros2_ws/env.sh: no virtual environment yet; run: bash ros2_ws/setup.sh" >&2
  return 1 2>/dev/null || exit 1
fi
# shellcheck disable=SC1091
. "$_hh_ws/.venv/bin/activate"
export AMENT_PREFIX_PATH="${AMENT_PREFIX_PATH:-$VIRTUAL_ENV}"
if [ -f "$_hh_ws/install/setup.bash" ]; then
  # colcon's setup scripts read unset variables; relax nounset around them.
  _hh_nounset=$(set +o | grep nounset); set +u
  # shellcheck disable=SC1091
  . "$_hh_ws/install/setup.bash"
  eval "$_hh_nounset"
fi
# Discovery never leaves this machine (Fast DDS multicasts on every interface otherwise).
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-40}"
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
# Large shared-memory segments (4.9 MB clouds) and UDP on loopback only; see the file.
export FASTRTPS_DEFAULT_PROFILES_FILE="${FASTRTPS_DEFAULT_PROFILES_FILE:-$_hh_ws/config/fastdds_loopback.xml}"
# One BLAS thread per process unless asked otherwise: every node already runs its callbacks
# on executor threads, and the graph is five processes; OpenBLAS's default of one thread per
# core oversubscribed the cores (anticipation_node fell from 116-130 to 50-110 anticipations
# in one bag replay).  The benchmarks in docs/results are measured so.
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"
export HH_WORKSPACE="$_hh_ws"
export HH_REPO_ROOT="$(dirname "$_hh_ws")"
export SHARED_DATA_DIR="${SHARED_DATA_DIR:-$HH_REPO_ROOT/../shared/data}"
unset _hh_ws _hh_nounset
