# Source this file to use the workspace:  source ros2_ws/env.sh
# It activates the project's virtual environment and the colcon install
# space, and keeps DDS discovery on loopback.
#
# Nodes on several machines (the graph on the robot, RViz or a client on a
# workstation) opt in, on every machine of the graph, with
#   HH_NETWORK=subnet source ros2_ws/env.sh
# which exports ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET and points
# FASTRTPS_DEFAULT_PROFILES_FILE at config/fastdds_network.xml (UDP on every
# interface, the same shared memory). ROS_STATIC_PEERS, if set, is left to the
# rmw (addresses separated by ';': machines that multicast does not reach);
# without the opt-in it is unset (the rmw sends discovery to the peers whatever
# the range).
# Give the machines one ROS_DOMAIN_ID of their own. HH_NETWORK unset, empty or
# 'loopback' keeps the default; any other value is refused (loopback kept,
# status 1). Exporting ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET after sourcing is
# not enough: the loopback profile still binds UDP to 127.0.0.1.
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
_hh_network="${HH_NETWORK:-loopback}"
case "${_hh_network,,}" in
  loopback) _hh_network= ;;
  subnet) _hh_network=subnet ;;
  *)
    echo "ros2_ws/env.sh: HH_NETWORK='$_hh_network' is not known (subnet: nodes on" \
         "several machines; unset or loopback: this machine only); DDS stays on loopback" >&2
    _hh_network=refused ;;
esac
if [ "$_hh_network" = subnet ]; then
  export ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET
else
  # Discovery never leaves this machine (Fast DDS multicasts on every interface otherwise).
  export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
  # The rmw sends unicast discovery to ROS_STATIC_PEERS whatever the range and the profile
  # (measured between network namespaces: LOCALHOST with the loopback profile and one peer
  # sent 256 RTPS packets out of the interface in 6 s); they belong to HH_NETWORK=subnet.
  if [ -n "${ROS_STATIC_PEERS+set}" ]; then
    echo "ros2_ws/env.sh: ROS_STATIC_PEERS='$ROS_STATIC_PEERS' unset: DDS stays on loopback" \
         "(peers are for HH_NETWORK=subnet)" >&2
    unset ROS_STATIC_PEERS
  fi
fi
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-40}"
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
# Large shared-memory segments (4.9 MB clouds) and UDP on loopback only (with HH_NETWORK=subnet:
# on every interface); see the files. A profile of this workspace left by an earlier source in
# this shell gives way to the one asked for now (the loopback one would still bind UDP to
# 127.0.0.1, the network one would let it out); a profile of the user's own is kept.
if [ "$_hh_network" = subnet ]; then
  _hh_profile="$_hh_ws/config/fastdds_network.xml"
else
  _hh_profile="$_hh_ws/config/fastdds_loopback.xml"
fi
case "${FASTRTPS_DEFAULT_PROFILES_FILE:-}" in
  ''|"$_hh_ws/config/fastdds_loopback.xml"|"$_hh_ws/config/fastdds_network.xml")
    FASTRTPS_DEFAULT_PROFILES_FILE="$_hh_profile" ;;
esac
export FASTRTPS_DEFAULT_PROFILES_FILE
if [ "$_hh_network" = subnet ]; then
  echo "ros2_ws/env.sh: HH_NETWORK=subnet: DDS discovery on every interface," \
       "ROS_DOMAIN_ID=$ROS_DOMAIN_ID, profile $FASTRTPS_DEFAULT_PROFILES_FILE" >&2
fi
# One BLAS thread per process unless asked otherwise: every node already runs its callbacks
# on executor threads, and the graph is five processes; OpenBLAS's default of one thread per
# core oversubscribed the cores (anticipation_node fell from 116-130 to 50-110 anticipations
# in one bag replay).  The benchmarks in docs/results are measured so.
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"
export HH_WORKSPACE="$_hh_ws"
export HH_REPO_ROOT="$(dirname "$_hh_ws")"
export SHARED_DATA_DIR="${SHARED_DATA_DIR:-$HH_REPO_ROOT/../shared/data}"
if [ "$_hh_network" = refused ]; then
  unset _hh_ws _hh_nounset _hh_network _hh_profile
  return 1 2>/dev/null || exit 1
fi
unset _hh_ws _hh_nounset _hh_network _hh_profile
