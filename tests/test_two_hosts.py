"""Nodes on two machines: ``HH_NETWORK=subnet source ros2_ws/env.sh`` and the default.

Network namespaces made by the test stand for a robot (A) and a workstation (B): a veth pair
between them with private addresses (10.213.<pid % 250>.1 and .2, /24), or a router R
between them (``Hosts``), their own loopback, and nothing else; the machine's own interfaces
are never touched, and the namespaces go whatever happens. Each host also has a /dev/shm of
its own (a directory of the test's, bound on /dev/shm in the mount namespace of each
``ip netns exec``), as two machines have, so that nothing passes between them through shared
memory (the processes of one host share theirs: Fast DDS sends their data through it, not
over UDP, and a /dev/shm per process left a client beside the node without a message). Fast
DDS needs no multicast route in a namespace: it sends discovery out of each interface
(checked: discovery worked without one).

- With the opt-in on both sides, a client in B receives sim_bridge's ``camera/pose`` and a
  full cloud (4.9 MB) over UDP and gets an answer from its ``set_camera_pose``.
- With the default ``env.sh`` (even with ``ROS_STATIC_PEERS`` naming the other side), the
  same client in B sees no node, topic or service of A's sim_bridge, while the same client in
  A, beside it, gets all of them; and not one RTPS packet crosses the link.
- Behind a router, multicast discovery does not reach A; ``ROS_STATIC_PEERS`` on B does.

The client is this file run as a script (``python test_two_hosts.py --help``); it prints one
JSON report.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
WORKSPACE = REPO / 'ros2_ws'
ENV_SH = WORKSPACE / 'env.sh'
SIM_BRIDGE = WORKSPACE / 'install' / 'sim_bridge' / 'lib' / 'sim_bridge' / 'sim_bridge'
#: A camera pose of the tabletop demo room that sim_bridge accepts, metres (eye, target).
CAMERA_EYE = (0.35, -0.3, 1.6)
CAMERA_TARGET = (2.0, 0.0, 0.74)
#: The first cloud as the client reports it: 640 x 480 points of 16 bytes (x, y, z, rgb).
FULL_CLOUD = {'width': 640, 'height': 480, 'bytes': 640 * 480 * 16}
#: The client's report when nothing of sim_bridge reached it.
NOTHING_SEEN = {'nodes': [], 'camera_pose_publishers': 0, 'poses': 0, 'cloud': None,
                'service_ready': False, 'answer': None}
#: Variables that decide where DDS goes: only env.sh (and the test) sets them in a namespace.
DDS_VARIABLES = ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_STATIC_PEERS',
                 'FASTRTPS_DEFAULT_PROFILES_FILE', 'HH_NETWORK')
#: Runs a command in a namespace: the host's own /dev/shm, env.sh, then the command ("$@").
#: $1: HH_NETWORK ('' for the default), $2: ROS_STATIC_PEERS ('' for none), exported before
#: env.sh as a user's shell has it.
IN_NAMESPACE = ('mount --bind "$HH_TWO_HOSTS_SHM" /dev/shm || exit 3; '
                'if [ -n "$2" ]; then export ROS_STATIC_PEERS="$2"; fi; '
                'HH_NETWORK="$1" source "$HH_TWO_HOSTS_ENV_SH" || exit 4; '
                'shift 2; exec "$@"')


#: The namespaces of a run are ``hh_two_hosts_<host>_<pid of the run>``.
NAMESPACE_PREFIX = 'hh_two_hosts_'
#: Signals that end a run from outside (``timeout``, a CI job cancelled, a closed terminal):
#: while namespaces exist they raise KeyboardInterrupt, so that they are still deleted.
ENDING_SIGNALS = (signal.SIGTERM, signal.SIGHUP)


def _interrupt(signum, frame):
    raise KeyboardInterrupt(f'signal {signal.Signals(signum).name}: deleting the namespaces')


def _ip(*args, check=True):
    result = subprocess.run(['ip', *args], capture_output=True, text=True, timeout=30)
    if check and result.returncode != 0:
        raise RuntimeError(f'ip {" ".join(args)}: {result.stderr.strip()}')
    return result


class Hosts:
    """Two namespaces, A and B, joined by a veth pair, or (``routed``) through a router R.

    Direct: A 10.213.<pid % 250>.1/24 and B .2/24 on one link. Routed: A .1/26 and R .2/26
    on one link, R .65/26 and B .66/26 on another, R forwarding (in its own namespace) and
    A and B routed through it: multicast does not cross R, unicast does.
    ``start(host, network, *argv)`` runs ``argv`` in ``host``'s namespace after env.sh
    (``network``: HH_NETWORK, '' for the default); ``close()`` ends what was started and
    deletes the namespaces (with the veth pairs in them). Until then SIGTERM and SIGHUP raise
    KeyboardInterrupt (in the main thread), so that a ``finally`` calling ``close()`` runs
    (they ended the run at once, leaving the namespaces and sim_bridge running in them);
    close several in the reverse order of their making.
    """

    def __init__(self, log_dir: Path, routed: bool = False):
        tag = os.getpid()
        subnet = f'10.213.{tag % 250}'
        self.names = {host: f'{NAMESPACE_PREFIX}{host.lower()}_{tag}'
                      for host in ('ARB' if routed else 'AB')}
        self.addresses = ({'A': f'{subnet}.1', 'B': f'{subnet}.66'} if routed else
                          {'A': f'{subnet}.1', 'B': f'{subnet}.2'})
        self.log_dir = log_dir
        self.shm = {host: log_dir / f'shm_{host}' for host in 'AB'}
        for path in self.shm.values():
            path.mkdir(parents=True)
        self.processes = []
        self.interfaces = {host: [] for host in self.names}
        self._created = []
        self._handlers = {}
        if threading.current_thread() is threading.main_thread():
            self._handlers = {sig: signal.signal(sig, _interrupt) for sig in ENDING_SIGNALS}
        try:
            for ns in self.names.values():
                _ip('netns', 'add', ns)
                self._created.append(ns)
                _ip('-n', ns, 'link', 'set', 'lo', 'up')
            if routed:
                self._link(('A', '.1/26'), ('R', '.2/26'), subnet, tag)
                self._link(('B', '.66/26'), ('R', '.65/26'), subnet, tag)
                _ip('-n', self.names['A'], 'route', 'add', 'default', 'via', f'{subnet}.2')
                _ip('-n', self.names['B'], 'route', 'add', 'default', 'via', f'{subnet}.65')
                # the namespace's own setting (net.ipv4 is per network namespace)
                _ip('netns', 'exec', self.names['R'], 'sh', '-c',
                    'echo 1 > /proc/sys/net/ipv4/ip_forward')
            else:
                self._link(('A', '.1/24'), ('B', '.2/24'), subnet, tag)
        except BaseException:
            self.close()
            raise

    def _link(self, end, other, subnet, tag):
        """A veth pair made in ``end``'s namespace with its peer in ``other``'s, addressed.

        Neither end is ever in the machine's own namespace.
        """
        (host, _), (peer, _) = end, other
        names = [f'hh{tag % 100000}{host}{peer}'.lower(), f'hh{tag % 100000}{peer}{host}'.lower()]
        _ip('-n', self.names[host], 'link', 'add', names[0], 'type', 'veth',
            'peer', 'name', names[1], 'netns', self.names[peer])
        for (side, address), name in zip((end, other), names):
            self.interfaces[side].append(name)
            _ip('-n', self.names[side], 'addr', 'add', subnet + address, 'dev', name)
            _ip('-n', self.names[side], 'link', 'set', name, 'up')

    def start(self, host: str, network: str, *argv: str, static_peers: str = '',
              name: str) -> subprocess.Popen:
        env = {k: v for k, v in os.environ.items() if k not in DDS_VARIABLES}
        env['HH_TWO_HOSTS_ENV_SH'] = str(ENV_SH)
        env['HH_TWO_HOSTS_SHM'] = str(self.shm[host])
        log = open(self.log_dir / f'{name}.log', 'wb')
        process = subprocess.Popen(
            ['ip', 'netns', 'exec', self.names[host], 'bash', '-c', IN_NAMESPACE, 'bash',
             network, static_peers, *argv],
            env=env, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            start_new_session=True)
        log.close()
        process.log_path = self.log_dir / f'{name}.log'
        self.processes.append(process)
        return process

    def close(self):
        # a second signal must not cut the deletion short: ignored until the end
        for sig in self._handlers:
            signal.signal(sig, signal.SIG_IGN)
        try:
            self._close()
        finally:
            for sig, handler in self._handlers.items():
                signal.signal(sig, handler)
            self._handlers = {}

    def _close(self):
        for process in self.processes:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGINT)
        for process in self.processes:
            try:
                process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait(timeout=15)
        for ns in reversed(self._created):
            _delete_namespace(ns)
        self._created.clear()


def _namespaces():
    """The names of the network namespaces there are now."""
    return {line.split()[0] for line in _ip('netns', 'list').stdout.splitlines() if line.split()}


def _delete_namespace(ns):
    """Kill what runs in ``ns`` (only a run of this test can have started it) and delete it."""
    for pid in _ip('netns', 'pids', ns, check=False).stdout.split():
        try:
            os.kill(int(pid), signal.SIGKILL)
        except ProcessLookupError:
            pass
    _ip('netns', 'del', ns, check=False)


def _delete_stale_namespaces():
    """Delete the namespaces of runs that are gone (a run killed with SIGKILL leaves them)."""
    for line in _ip('netns', 'list', check=False).stdout.splitlines():
        ns = line.split()[0] if line.split() else ''
        run = ns.rsplit('_', 1)[-1]
        if not ns.startswith(NAMESPACE_PREFIX) or not run.isdigit():
            continue
        try:
            os.kill(int(run), 0)
        except ProcessLookupError:
            _delete_namespace(ns)


@pytest.fixture
def make_hosts(installed_workspace, tmp_path):
    """``make_hosts(routed=False)``: namespaces for the test; skip if they cannot be made."""
    if os.geteuid() != 0:
        pytest.skip('network namespaces need root (ip netns add)')
    if shutil.which('ip') is None:
        pytest.skip('no ip command (iproute2): cannot make network namespaces')
    if not SIM_BRIDGE.is_file():
        pytest.skip(f'{SIM_BRIDGE} is missing: run bash ros2_ws/setup.sh')
    _delete_stale_namespaces()
    made = []

    def make(routed=False):
        try:
            made.append(Hosts(tmp_path / f'hosts_{len(made)}', routed=routed))
        except (RuntimeError, OSError) as exc:
            pytest.skip(f'cannot make network namespaces here: {exc}')
        return made[-1]

    try:
        yield make
    finally:
        for hosts in reversed(made):
            hosts.close()
    left = _namespaces()
    assert not any(name in left for hosts in made for name in hosts.names.values()), left


def _sim_bridge(hosts, network, static_peers=''):
    node = hosts.start('A', network, str(SIM_BRIDGE), '--ros-args', '-p', 'rate_hz:=2.0',
                       '-p', 'publish_images:=false', '-p', 'textures:=false',
                       static_peers=static_peers, name=f'sim_bridge_{network or "default"}')
    deadline = time.monotonic() + 60
    while 'publishing camera/depth/points' not in node.log_path.read_text(errors='replace'):
        assert node.poll() is None and time.monotonic() < deadline, \
            node.log_path.read_text(errors='replace')
        time.sleep(0.2)
    return node


def _start_client(hosts, host, network, mode, seconds, static_peers='', name=None):
    """Start the client (this file) in ``host``: ``mode`` 'contact' or 'watch'."""
    return hosts.start(host, network, sys.executable, str(Path(__file__).resolve()), mode,
                       '--seconds', str(seconds), static_peers=static_peers,
                       name=name or f'client_{host}_{network or "default"}')


def _report(client, seconds):
    """The JSON report of a client started with ``--seconds seconds``, once it has ended."""
    client.wait(timeout=seconds + 60)
    output = client.log_path.read_text(errors='replace')
    assert client.returncode == 0, output
    return json.loads(output.strip().splitlines()[-1])


def _client(hosts, host, network, mode, seconds, static_peers='', name=None):
    """Run the client in ``host`` to its end and return its report (a dict)."""
    return _report(_start_client(hosts, host, network, mode, seconds, static_peers, name),
                   seconds)


@pytest.mark.integration
def test_the_opt_in_reaches_the_other_host(make_hosts):
    hosts = make_hosts()
    node = _sim_bridge(hosts, 'subnet')
    report = _client(hosts, 'B', 'subnet', 'contact', seconds=30)
    assert 'sim_bridge' in report['nodes'], report
    assert report['poses'] >= 1, report
    assert report['cloud'] == FULL_CLOUD, report
    assert report['answer'] == {
        'success': True, 'message': 'camera at (0.35, -0.30, 1.60) m'}, report
    assert node.poll() is None, node.log_path.read_text(errors='replace')


@pytest.mark.integration
def test_a_graph_of_the_launch_runner_under_the_opt_in_reaches_the_other_host(make_hosts):
    # the runner set ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST whatever the shell said, the
    # opt-in included: the client in B saw nothing of it for 20 s
    hosts = make_hosts()
    runner = hosts.start('A', 'subnet', sys.executable,
                         str(WORKSPACE / 'tools' / 'launch_runner.py'),
                         str(WORKSPACE / 'launch' / 'perception.launch.yaml'), name='runner')
    deadline = time.monotonic() + 90
    while 'publishing camera/depth/points' not in runner.log_path.read_text(errors='replace'):
        assert runner.poll() is None and time.monotonic() < deadline, \
            runner.log_path.read_text(errors='replace')
        time.sleep(0.2)
    report = _client(hosts, 'B', 'subnet', 'contact', seconds=30)
    assert {'sim_bridge', 'perception_node'} <= set(report['nodes']), report
    assert report['cloud'] == FULL_CLOUD and report['answer']['success'], report


@pytest.mark.integration
def test_the_default_stays_on_its_host(make_hosts):
    hosts = make_hosts()
    # each side even names the other as a static peer before env.sh: the rmw sends unicast
    # discovery to the peers whatever the range (256 RTPS packets in 6 s reached B), so
    # env.sh unsets them without the opt-in
    capture = hosts.start('B', '', sys.executable, str(Path(__file__).resolve()), 'capture',
                          '--seconds', '40', '--interface', hosts.interfaces['B'][0],
                          name='capture_B')
    deadline = time.monotonic() + 60
    while 'capturing on' not in capture.log_path.read_text(errors='replace'):
        assert capture.poll() is None and time.monotonic() < deadline, \
            capture.log_path.read_text(errors='replace')
        time.sleep(0.2)
    node = _sim_bridge(hosts, '', static_peers=hosts.addresses['B'])
    beside = _start_client(hosts, 'A', '', 'contact', seconds=30)
    remote = _client(hosts, 'B', '', 'watch', seconds=8, static_peers=hosts.addresses['A'])
    local = _report(beside, seconds=30)
    # not one RTPS packet on the link, either way
    assert _report(capture, seconds=40) == {'rtps_packets': 0}, capture.log_path.read_text()
    # the node was there to be seen: the client beside it, in A, saw all of it ...
    assert 'sim_bridge' in local['nodes'] and local['poses'] >= 1, local
    assert local['cloud'] is not None and local['answer']['success'], local
    # ... and the one in B nothing of it
    assert remote == NOTHING_SEEN, remote
    assert node.poll() is None, node.log_path.read_text(errors='replace')


@pytest.mark.integration
def test_static_peers_reach_a_host_behind_a_router(make_hosts):
    # multicast discovery does not cross a router; ROS_STATIC_PEERS on B (the rmw reads it,
    # env.sh leaves it) names A, and discovery goes to it by unicast
    hosts = make_hosts(routed=True)
    node = _sim_bridge(hosts, 'subnet')
    alone = _client(hosts, 'B', 'subnet', 'watch', seconds=6, name='client_B_no_peers')
    assert alone == NOTHING_SEEN, alone
    report = _client(hosts, 'B', 'subnet', 'contact', seconds=30,
                     static_peers=hosts.addresses['A'], name='client_B_peers')
    assert 'sim_bridge' in report['nodes'] and report['poses'] >= 1, report
    assert report['cloud'] == FULL_CLOUD, report
    assert report['answer']['success'], report
    assert node.poll() is None, node.log_path.read_text(errors='replace')


#: Makes Hosts in a process of its own, prints their names, waits in them (argv[1]: a folder).
HOLD_NAMESPACES = f'''
import sys, time
from pathlib import Path
sys.path.insert(0, {str(Path(__file__).resolve().parent)!r})
from test_two_hosts import Hosts
hosts = Hosts(Path(sys.argv[1]))
try:
    hosts.start('A', '', 'sleep', '120', name='sleep')
    print(' '.join(hosts.names.values()), flush=True)
    time.sleep(120)
finally:
    hosts.close()
'''


@pytest.mark.parametrize('signum', ENDING_SIGNALS)
def test_a_run_ended_by_a_signal_deletes_its_namespaces(tmp_path, signum):
    # SIGTERM (timeout, a cancelled CI job) ended pytest at once: both namespaces stayed, and
    # sim_bridge kept running in one of them
    if os.geteuid() != 0 or shutil.which('ip') is None:
        pytest.skip('network namespaces need root and ip (iproute2)')
    held = subprocess.Popen([sys.executable, '-c', HOLD_NAMESPACES, str(tmp_path)],
                            stdout=subprocess.PIPE, text=True)
    names = held.stdout.readline().split()
    try:
        assert len(names) == 2, names
        assert set(names) <= _namespaces()
        held.send_signal(signum)
        held.wait(timeout=60)
        assert not set(names) & _namespaces()
    finally:
        if held.poll() is None:
            held.kill()
            held.wait(timeout=30)
        for ns in names:
            _delete_namespace(ns)


def test_namespaces_of_a_run_that_is_gone_are_deleted():
    if os.geteuid() != 0 or shutil.which('ip') is None:
        pytest.skip('network namespaces need root and ip (iproute2)')
    gone = subprocess.Popen(['true'])
    gone.wait()
    stale, live = f'{NAMESPACE_PREFIX}a_{gone.pid}', f'{NAMESPACE_PREFIX}a_{os.getpid()}'
    try:
        _ip('netns', 'add', stale)
        _ip('netns', 'add', live)
        _delete_stale_namespaces()
        left = _namespaces()
        assert stale not in left and live in left, left
    finally:
        _delete_namespace(stale)
        _delete_namespace(live)


def _shell(script, **env):
    base = {'HOME': os.environ.get('HOME', '/root'), 'PATH': '/usr/bin:/bin'}
    return subprocess.run(['bash', '-c', script], env={**base, **env}, capture_output=True,
                          text=True, timeout=60)


def _dds_variables(stdout):
    return dict(line.split('=', 1) for line in stdout.splitlines()
                if line.split('=', 1)[0] in DDS_VARIABLES)


@pytest.mark.skipif(not (WORKSPACE / '.venv' / 'bin' / 'python').is_file(),
                    reason='no ros2_ws/.venv: run bash ros2_ws/setup.sh')
def test_env_sh_opt_in_and_back():
    config = WORKSPACE / 'config'
    result = _shell(f'HH_NETWORK=subnet source {ENV_SH}; env; echo ---; '
                    f'source {ENV_SH}; env')
    assert result.returncode == 0, result.stderr
    subnet, default = (_dds_variables(part) for part in result.stdout.split('---'))
    assert subnet == {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET',
                      'FASTRTPS_DEFAULT_PROFILES_FILE': str(config / 'fastdds_network.xml')}
    assert 'HH_NETWORK=subnet: DDS discovery on every interface' in result.stderr
    # sourced again without it, in the same shell: loopback again, profile included
    assert default == {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
                       'FASTRTPS_DEFAULT_PROFILES_FILE': str(config / 'fastdds_loopback.xml')}
    # after a default source the opt-in still gets its profile (the loopback one kept UDP on
    # 127.0.0.1); a profile of the user's own is kept
    again = _shell(f'source {ENV_SH}; HH_NETWORK=SUBNET source {ENV_SH}; env')
    assert _dds_variables(again.stdout)['FASTRTPS_DEFAULT_PROFILES_FILE'] == \
        str(config / 'fastdds_network.xml'), again.stderr
    own = _shell(f'HH_NETWORK=subnet source {ENV_SH}; env', FASTRTPS_DEFAULT_PROFILES_FILE='/x.xml')
    assert _dds_variables(own.stdout)['FASTRTPS_DEFAULT_PROFILES_FILE'] == '/x.xml', own.stderr


@pytest.mark.skipif(not (WORKSPACE / '.venv' / 'bin' / 'python').is_file(),
                    reason='no ros2_ws/.venv: run bash ros2_ws/setup.sh')
def test_env_sh_keeps_static_peers_only_under_the_opt_in():
    peers = '10.0.0.9;10.0.0.8'
    default = _shell(f'source {ENV_SH}; env', ROS_STATIC_PEERS=peers)
    assert default.returncode == 0, default.stderr
    assert 'ROS_STATIC_PEERS' not in _dds_variables(default.stdout), default.stdout
    assert f"ROS_STATIC_PEERS='{peers}' unset: DDS stays on loopback" in default.stderr
    subnet = _shell(f'HH_NETWORK=subnet source {ENV_SH}; env', ROS_STATIC_PEERS=peers)
    assert _dds_variables(subnet.stdout)['ROS_STATIC_PEERS'] == peers, subnet.stderr


@pytest.mark.skipif(not (WORKSPACE / '.venv' / 'bin' / 'python').is_file(),
                    reason='no ros2_ws/.venv: run bash ros2_ws/setup.sh')
@pytest.mark.parametrize('value', ['wan', 'localhost', 'subnet '])
def test_env_sh_refuses_an_unknown_opt_in_and_keeps_loopback(value):
    result = _shell(f'HH_NETWORK="{value}" source {ENV_SH}; echo "status $?"; env')
    assert f"HH_NETWORK='{value}' is not known" in result.stderr
    assert 'DDS stays on loopback' in result.stderr
    assert 'status 1' in result.stdout
    assert _dds_variables(result.stdout) == {
        'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
        'FASTRTPS_DEFAULT_PROFILES_FILE': str(WORKSPACE / 'config' / 'fastdds_loopback.xml')}


# ---------------------------------------------------------------------- the client (a script)

def client_main(argv=None):
    """Watch sim_bridge from this host and print one JSON report.

    ``contact`` returns as soon as a ``camera/pose``, a cloud and an answer of
    ``set_camera_pose`` have arrived and the node ``sim_bridge`` is seen (or after
    ``--seconds``); ``watch`` watches for
    ``--seconds`` whatever arrives. The report: ``nodes`` (names of the other nodes seen),
    ``camera_pose_publishers``, ``poses`` (count), ``cloud`` (width, height and bytes of the
    first, or null), ``service_ready``, ``answer`` (success and message, or null).
    """
    parser = argparse.ArgumentParser(description=client_main.__doc__.splitlines()[0])
    parser.add_argument('mode', choices=['contact', 'watch'])
    parser.add_argument('--seconds', type=float, default=20.0)
    opts = parser.parse_args(argv)

    import rclpy
    from geometry_msgs.msg import Point, PoseStamped
    from rclpy.qos import qos_profile_sensor_data
    from scene_interfaces.srv import SetCameraPose
    from sensor_msgs.msg import PointCloud2

    rclpy.init()
    node = rclpy.create_node('two_hosts_client')
    poses, clouds = [], []
    node.create_subscription(PoseStamped, '/camera/pose', poses.append, 10)
    node.create_subscription(PointCloud2, '/camera/depth/points', clouds.append,
                             qos_profile_sensor_data)
    client = node.create_client(SetCameraPose, '/set_camera_pose')
    request = SetCameraPose.Request(eye=Point(x=CAMERA_EYE[0], y=CAMERA_EYE[1], z=CAMERA_EYE[2]),
                                    target=Point(x=CAMERA_TARGET[0], y=CAMERA_TARGET[1],
                                                 z=CAMERA_TARGET[2]))
    future, sent_at, ready = None, 0.0, False
    deadline = time.monotonic() + opts.seconds
    try:
        while time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
            ready = ready or client.service_is_ready()
            # sent again after 5 s: the first reply can be lost to the discovery race
            if ready and (future is None or (not future.done()
                                             and time.monotonic() - sent_at > 5.0)):
                future, sent_at = client.call_async(request), time.monotonic()
            answered = future is not None and future.done()
            # node names come later than the endpoints (on ros_discovery_info)
            if (opts.mode == 'contact' and poses and clouds and answered
                    and 'sim_bridge' in node.get_node_names()):
                break
        answer = future.result() if future is not None and future.done() else None
        cloud = clouds[0] if clouds else None
        report = {
            'nodes': sorted(n for n in node.get_node_names() if n != 'two_hosts_client'),
            'camera_pose_publishers': node.count_publishers('/camera/pose'),
            'poses': len(poses),
            'cloud': (None if cloud is None else
                      {'width': cloud.width, 'height': cloud.height, 'bytes': len(cloud.data)}),
            'service_ready': ready,
            'answer': (None if answer is None else
                       {'success': answer.success, 'message': answer.message})}
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    print(json.dumps(report), flush=True)


def capture_main(argv=None):
    """Count the RTPS packets (UDP) on an interface, either way, and print one JSON report."""
    import socket
    import struct
    parser = argparse.ArgumentParser(description=capture_main.__doc__)
    parser.add_argument('mode', choices=['capture'])
    parser.add_argument('--seconds', type=float, required=True)
    parser.add_argument('--interface', required=True)
    opts = parser.parse_args(argv)
    eth_p_all = 0x0003
    sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(eth_p_all))
    sock.bind((opts.interface, 0))
    sock.settimeout(0.2)
    print(f'capturing on {opts.interface}', flush=True)
    rtps, deadline = 0, time.monotonic() + opts.seconds
    while time.monotonic() < deadline:
        try:
            frame = sock.recv(65535)
        except socket.timeout:
            continue
        # Ethernet, IPv4 (0x0800), UDP (17), then an RTPS header ('RTPS')
        if len(frame) > 34 and struct.unpack('!H', frame[12:14])[0] == 0x0800 \
                and frame[23] == 17:
            udp = 14 + (frame[14] & 0x0F) * 4
            rtps += frame[udp + 8:udp + 12] == b'RTPS'
    print(json.dumps({'rtps_packets': rtps}), flush=True)


if __name__ == '__main__':
    if sys.argv[1:2] == ['capture']:
        capture_main()
    else:
        client_main()
