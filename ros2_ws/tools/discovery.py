"""Where the workspace's tools let DDS discovery go: this machine, unless the shell opted in.

The tools (``launch_runner.py``, ``bag.py``) run nodes or DDS participants of their own.  A
``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET`` left in a shell by another ROS setup must not send
them out of the machine, so they set ``LOCALHOST`` whatever the shell says -- except after
``HH_NETWORK=subnet source ros2_ws/env.sh``, the workspace's explicit opt-in for nodes on
several machines.  That opt-in leaves two marks that a stray variable does not: the range
``SUBNET`` *and* ``FASTRTPS_DEFAULT_PROFILES_FILE`` naming this workspace's
``config/fastdds_network.xml`` (``HH_NETWORK`` itself does not survive ``source``: bash
drops a prefix assignment of a builtin).
"""
import os
from pathlib import Path

#: The Fast DDS profile of ``HH_NETWORK=subnet`` (UDP on every interface).
NETWORK_PROFILE = Path(__file__).resolve().parents[1] / 'config' / 'fastdds_network.xml'


def opted_in_to_network(environ=os.environ) -> bool:
    """Whether ``environ`` is that of ``HH_NETWORK=subnet source ros2_ws/env.sh``."""
    profile = environ.get('FASTRTPS_DEFAULT_PROFILES_FILE', '')
    return (environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE') == 'SUBNET' and bool(profile)
            and Path(profile).resolve() == NETWORK_PROFILE)


def keep_discovery_local(environ=os.environ) -> str:
    """Set ``ROS_AUTOMATIC_DISCOVERY_RANGE`` in ``environ`` to ``LOCALHOST`` and remove
    ``ROS_STATIC_PEERS`` unless the shell opted in to the network; the range kept.

    The peers go too: the rmw sends unicast discovery to them whatever the range and the
    profile (measured between network namespaces: ``LOCALHOST``, the loopback profile and
    one peer sent 256 RTPS packets out of the interface in 6 s).
    """
    if not opted_in_to_network(environ):
        environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        environ.pop('ROS_STATIC_PEERS', None)
    return environ['ROS_AUTOMATIC_DISCOVERY_RANGE']
