#!/usr/bin/env python3
"""Record, play and inspect rosbag2 bags without the ``ros2 bag`` CLI.

Bags are real rosbag2 bags (MCAP storage by default, as Jazzy's
``ros2 bag`` writes them; sqlite3 on request), written and read with the
pure-Python ``rosbags`` library, so ``ros2 bag play`` / ``ros2 bag info``
on a full Jazzy install read them too. Messages travel as serialised CDR:
nothing is decoded on the way.

    bag.py record OUT_DIR TOPIC [TOPIC ...] [--duration S] [--max-messages N]
    bag.py play BAG_DIR [--rate R] [--topics T ...] [--loop] [--start-delay S] [--clock [HZ]]
    bag.py info BAG_DIR

``play --clock`` also publishes the bag's time on ``/clock``, as ``ros2 bag play --clock``
does, for nodes started with ``-p use_sim_time:=true``.

Source ``ros2_ws/env.sh`` first: it puts the workspace's message packages
(scene_interfaces) on the path and keeps discovery on loopback.
"""
from __future__ import annotations

import argparse
import importlib
import math
import os
import sys
import time
from itertools import count
from pathlib import Path
from typing import NamedTuple

from discovery import keep_discovery_local

keep_discovery_local()  # LOCALHOST whatever the shell had, unless env.sh's HH_NETWORK opt-in

from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness,  # noqa: E402
                                QosReliability, QosTime)
from rosbags.rosbag2 import (Reader, ReaderError, StoragePlugin, Writer,  # noqa: E402
                              WriterError)
from rosbags.typesys import Stores, get_types_from_msg, get_typestore  # noqa: E402
from arguments import seconds  # noqa: E402


class BagError(RuntimeError):
    """A bag cannot be written or read as asked."""


def message_class(msgtype: str):
    """The rclpy class of ``pkg/msg/Type``."""
    try:
        pkg, kind, name = msgtype.split('/')
        return getattr(importlib.import_module(f'{pkg}.{kind}'), name)
    except (ValueError, ImportError, AttributeError) as exc:
        raise BagError(f'message type {msgtype!r} is not importable here '
                       '(did you source ros2_ws/env.sh?)') from exc


def typestore_for(msgtypes):
    """A Jazzy typestore that also knows the workspace's own message packages."""
    store = get_typestore(Stores.ROS2_JAZZY)
    missing = {t.split('/')[0] for t in msgtypes if t not in store.types}
    for pkg in sorted(missing):
        for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
            msg_dir = Path(prefix) / 'share' / pkg / 'msg'
            if msg_dir.is_dir():
                types = {}
                for path in sorted(msg_dir.glob('*.msg')):
                    types.update(get_types_from_msg(path.read_text(), f'{pkg}/msg/{path.stem}'))
                store.register(types)
                break
        else:
            raise BagError(f'no message definitions of package {pkg!r} on AMENT_PREFIX_PATH')
    return store


#: Types published best effort when a bag does not say how they were offered.
SENSOR_TYPES = {'sensor_msgs/msg/PointCloud2', 'sensor_msgs/msg/Image', 'sensor_msgs/msg/CameraInfo',
                'sensor_msgs/msg/LaserScan', 'sensor_msgs/msg/Imu'}


def offered_qos(node, topic):
    """The QoS of the first publisher of a topic, as a rosbags Qos."""
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

    infos = node.get_publishers_info_by_topic(topic)
    if not infos:
        return ()
    q = infos[0].qos_profile
    reliable = q.reliability == ReliabilityPolicy.RELIABLE
    latched = q.durability == DurabilityPolicy.TRANSIENT_LOCAL
    zero = QosTime(sec=0, nsec=0)
    return (Qos(history=QosHistory.KEEP_LAST, depth=max(int(q.depth), 1),
                reliability=QosReliability.RELIABLE if reliable else QosReliability.BEST_EFFORT,
                durability=QosDurability.TRANSIENT_LOCAL if latched else QosDurability.VOLATILE,
                deadline=zero, lifespan=zero, liveliness=QosLiveliness.AUTOMATIC,
                liveliness_lease_duration=zero, avoid_ros_namespace_conventions=False),)


def playback_qos(connection):
    """Publish as the recorded publisher offered, else by message type."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    profiles = getattr(connection.ext, 'offered_qos_profiles', None) or []
    if profiles:
        best_effort = profiles[0].reliability == QosReliability.BEST_EFFORT
        latched = profiles[0].durability == QosDurability.TRANSIENT_LOCAL
    else:
        best_effort, latched = connection.msgtype in SENSOR_TYPES, False
    # A reliable writer does not get large (fragmented) samples through to
    # best-effort readers under Fast DDS: sensor streams must stay best effort.
    return QoSProfile(depth=10 if best_effort else 50,
                      reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def record(out: Path, topics, duration=None, max_messages=None, storage='mcap',
           discovery_timeout=10.0) -> dict:
    """Record topics into a new bag; return {topic: message count}.

    Ctrl-C or SIGTERM ends the recording like ``duration`` does: the bag is
    closed and keeps what arrived.
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    topics = list(dict.fromkeys(topics))  # a topic named twice is recorded once
    if out.exists():
        raise BagError(f'{out} exists; rosbag2 writes a new folder')
    rclpy.init()
    node = rclpy.create_node('bag_recorder')
    try:
        types = {}
        deadline = time.monotonic() + discovery_timeout
        while len(types) < len(topics) and time.monotonic() < deadline:
            for name, kinds in node.get_topic_names_and_types():
                if name in topics and kinds:
                    types[name] = kinds[0]
            rclpy.spin_once(node, timeout_sec=0.1)
        missing = [t for t in topics if t not in types]
        if missing:
            raise BagError(f'no publisher of {missing} appeared within {discovery_timeout:g} s '
                           '(topic names are absolute, e.g. /camera/pose)')
        store = typestore_for(types.values())
        plugin = StoragePlugin.MCAP if storage == 'mcap' else StoragePlugin.SQLITE3
        counts = dict.fromkeys(topics, 0)
        with Writer(out, version=8, storage_plugin=plugin) as writer:
            connections = {t: writer.add_connection(t, types[t], typestore=store,
                                                    offered_qos_profiles=offered_qos(node, t))
                           for t in topics}

            def on_message(topic):
                def callback(data: bytes):
                    writer.write(connections[topic], node.get_clock().now().nanoseconds, data)
                    counts[topic] += 1
                return callback

            # Best effort is compatible with reliable and best-effort publishers alike.
            qos = QoSProfile(depth=50, reliability=ReliabilityPolicy.BEST_EFFORT)
            for t in topics:
                node.create_subscription(message_class(types[t]), t, on_message(t), qos, raw=True)
            end = None if duration is None else time.monotonic() + duration
            try:
                while rclpy.ok() and (end is None or time.monotonic() < end):
                    if max_messages is not None and sum(counts.values()) >= max_messages:
                        break
                    rclpy.spin_once(node, timeout_sec=0.1)
            except (KeyboardInterrupt, ExternalShutdownException):
                pass  # an exception out of the with block would abort the bag unwritten
        return counts
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


#: ``bag.py play --clock`` without a value, Hz: ``ros2 bag play --clock``'s (ros2bag's
#: ``verb/play.py``: ``'--clock', type=positive_float, nargs='?', const=40, default=0``).
DEFAULT_CLOCK_HZ = 40.0
#: Fastest /clock accepted, Hz: the player sleeps between ticks in Python, which cannot keep a
#: shorter period than about a millisecond (faster asks would only spin the CPU).
MAX_CLOCK_HZ = 1000.0


class Timeline(NamedTuple):
    """When a replay publishes each message and which bag time ``/clock`` carries.

    Offsets are wall-clock seconds since the player started (the start delay begins at 0).
    As ``ros2 bag play`` (rosbag2_transport ``player.cpp``: a ``TimeControllerClock`` started
    at the bag's ``starting_time``, messages published when it reaches their stamp), the bag's
    time starts at its first message and runs ``rate`` times as fast as the wall clock; a
    message is due when the bag's time reaches its recorded stamp.

    Unlike ``ros2 bag play --delay``, which sleeps before every pass while its clock runs
    on, the start delay comes once and the clock holds the first message's time during it. On
    a ``loop`` jump the time goes back to the first message's, as rosbag2's player does
    (``clock_->jump(starting_time_)`` at the start of each pass); each pass lasts the bag's
    span, so the first message of a pass is due with the last one of the pass before. After
    the last message of a single pass the clock holds its time.

    Parameters
    ----------
    first_ns, last_ns : int, nanoseconds
        Stamps of the bag's first and last messages (``last_ns >= first_ns``).
    rate : float
        Bag seconds per wall second (> 0).
    start_delay_s : float, seconds
        Wall time before the first message (>= 0).
    loop : bool
        Whether the bag is played again from its start after its last message.
    """

    first_ns: int
    last_ns: int
    rate: float = 1.0
    start_delay_s: float = 0.0
    loop: bool = False

    def due_s(self, stamp_ns: int, lap: int = 0) -> float:
        """Wall offset, seconds, at which a message stamped ``stamp_ns`` is due in pass ``lap``."""
        bag_ns = lap * (self.last_ns - self.first_ns) + stamp_ns - self.first_ns
        return self.start_delay_s + bag_ns / 1e9 / self.rate

    def clock_ns(self, offset_s: float) -> int:
        """The bag time, nanoseconds, that ``/clock`` carries at wall offset ``offset_s``."""
        elapsed = max(offset_s - self.start_delay_s, 0.0) * self.rate * 1e9
        span = self.last_ns - self.first_ns
        if self.loop and span > 0:
            elapsed = math.fmod(elapsed, span)
        return self.first_ns + min(int(round(elapsed)), span)


def clock_qos():
    """``/clock``'s QoS: best effort, volatile, keep last 1.

    rosbag2's player (Jazzy, rosbag2_transport ``player.cpp``, ``prepare_publishers``) creates
    its ``/clock`` publisher with ``rclcpp::ClockQoS()``, which rclcpp's ``qos.cpp`` builds from
    ``rmw_qos_profile_sensor_data`` with depth 1; rclpy's ``TimeSource`` subscribes with
    ``QoSProfile(depth=1, reliability=BEST_EFFORT)``.
    """
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                      reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)


class _ClockTicks:
    """``/clock`` messages at ``hz`` on the wall-offset grid k / hz, with a Timeline's time."""

    def __init__(self, node, hz: float, timeline: Timeline):
        from rosgraph_msgs.msg import Clock

        self._message = Clock()
        self._publisher = node.create_publisher(Clock, '/clock', clock_qos())
        self._hz = hz
        self._timeline = timeline
        self.next_s = 0.0
        self.published = 0

    def publish(self, offset_s: float):
        """Publish the bag time of ``offset_s``; the next tick is the grid's next after it."""
        sec, nanosec = divmod(self._timeline.clock_ns(offset_s), 1_000_000_000)
        self._message.clock.sec, self._message.clock.nanosec = sec, nanosec
        self._publisher.publish(self._message)
        self.published += 1
        # a late tick is not made up for: the grid's next one after now, not a burst
        self.next_s = (math.floor(offset_s * self._hz) + 1) / self._hz


def _sleep_until(start: float, offset_s: float, ticks) -> bool:
    """Sleep until ``offset_s`` after ``start`` (time.monotonic), publishing the due /clock ticks.

    Returns False if the context was shut down (SIGTERM) on the way.
    """
    import rclpy

    while rclpy.ok():
        now = time.monotonic() - start
        if ticks is not None and ticks.next_s <= now:
            ticks.publish(now)
            continue
        if now >= offset_s:
            return True
        time.sleep((offset_s if ticks is None else min(offset_s, ticks.next_s)) - now)
    return False


def play(bag: Path, rate=1.0, topics=None, loop=False, start_delay=1.0, clock_hz=None) -> int:
    """Publish a bag's messages with their recorded timing; return the number published.

    Parameters
    ----------
    bag : Path
        The bag folder.
    rate : float
        Speed factor of the recorded timing (> 0; 2: twice as fast).
    topics : list of str or None
        Topics to play (None: all).
    loop : bool
        Play again from the start after the last message, until SIGINT or SIGTERM.
    start_delay : float, seconds
        Wall time before the first message, for subscribers to discover the publishers.
    clock_hz : float or None, Hz
        Also publish the bag's time (see ``Timeline``) on ``/clock`` at this rate, in
        (0, ``MAX_CLOCK_HZ``]; None: no ``/clock``.

    Message timing follows the bag's time from its first message of any topic, as
    ``ros2 bag play`` (so ``topics`` that start later are played after the same wait).
    """
    import rclpy

    if not (rate > 0):  # nan too
        raise BagError(f'rate: expected > 0, got {rate}')
    if not (start_delay >= 0 and math.isfinite(start_delay)):
        raise BagError(f'start_delay: expected finite >= 0 s, got {start_delay}')
    if clock_hz is not None and not (0 < clock_hz <= MAX_CLOCK_HZ):
        raise BagError(f'clock: expected a rate in (0, {MAX_CLOCK_HZ:g}] Hz, got {clock_hz}')
    with Reader(bag) as reader:
        connections = [c for c in reader.connections if topics is None or c.topic in topics]
        if not connections:
            raise BagError(f'{bag} has no topics' if topics is None else
                           f'{bag} has none of the topics {topics}')
        absent = sorted(set(topics or ()) - {c.topic for c in connections})
        if absent:
            print(f'bag: {bag} has no topic {absent}; playing the others', file=sys.stderr)
        if loop and not any(c.msgcount for c in connections):
            raise BagError(f'{bag}: nothing to loop, no messages on {[c.topic for c in connections]}')
        if loop and reader.duration <= 1:  # rosbags: end_time is the last stamp + 1 ns
            raise BagError(f'{bag}: all messages have one stamp, a loop would republish them '
                           'without pause')
        if reader.message_count == 0 and clock_hz is not None:
            print(f'bag: {bag} has no messages, so no time for /clock', file=sys.stderr)
            clock_hz = None
        rclpy.init()
        node = rclpy.create_node('bag_player')
        try:
            return _play(node, reader, connections, Timeline(
                first_ns=reader.start_time, last_ns=reader.end_time - 1, rate=rate,
                start_delay_s=start_delay, loop=loop), clock_hz)
        finally:
            node.destroy_node()
            rclpy.try_shutdown()


def _play(node, reader, connections, timeline: Timeline, clock_hz) -> int:
    publishers = {c.id: node.create_publisher(message_class(c.msgtype), c.topic, playback_qos(c))
                  for c in connections}
    ticks = None if clock_hz is None else _ClockTicks(node, clock_hz, timeline)
    published = 0
    start = time.monotonic()  # the start delay lets subscribers discover the publishers
    for lap in count():
        for connection, stamp, data in reader.messages(connections=connections):
            if not _sleep_until(start, timeline.due_s(stamp, lap), ticks):
                return published  # SIGTERM shuts the context down
            publishers[connection.id].publish(bytes(data))
            published += 1
        if not timeline.loop:
            break
    # let the last messages leave before the node goes (/clock holds the last stamp)
    _sleep_until(start, time.monotonic() - start + 0.5, ticks)
    return published


def info(bag: Path) -> str:
    """A summary of a bag: duration and per-topic type and count."""
    with Reader(bag) as reader:
        lines = [f'bag: {bag}', f'duration: {reader.duration / 1e9:.3f} s',
                 f'messages: {reader.message_count}']
        for c in reader.connections:
            lines.append(f'  {c.topic}  {c.msgtype}  {c.msgcount}')
    return '\n'.join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    sub = parser.add_subparsers(dest='command', required=True)
    rec = sub.add_parser('record', help='record topics into a new bag folder')
    rec.add_argument('out', type=Path)
    rec.add_argument('topics', nargs='+')
    rec.add_argument('--duration', type=seconds, default=None, help='seconds (default: until Ctrl-C)')
    rec.add_argument('--max-messages', type=int, default=None,
                     help='stop after this many messages of all topics together')
    rec.add_argument('--storage', choices=['mcap', 'sqlite3'], default='mcap',
                     help="storage plugin (default mcap, Jazzy's)")
    ply = sub.add_parser('play', help='publish a bag with its recorded timing')
    ply.add_argument('bag', type=Path)
    ply.add_argument('--rate', type=float, default=1.0,
                     help='speed factor of the recorded timing (2: twice as fast)')
    ply.add_argument('--topics', nargs='+', default=None, help='play only these (default: all)')
    ply.add_argument('--loop', action='store_true',
                     help='play again from the start, until Ctrl-C or SIGTERM')
    ply.add_argument('--start-delay', type=float, default=1.0,
                     help='seconds to wait for subscribers before the first message')
    ply.add_argument('--clock', type=float, nargs='?', const=DEFAULT_CLOCK_HZ, default=None,
                     metavar='HZ',
                     help=f'also publish the bag time on /clock at HZ (default '
                          f'{DEFAULT_CLOCK_HZ:g}, at most {MAX_CLOCK_HZ:g}), for nodes run '
                          'with use_sim_time:=true')
    inf = sub.add_parser('info', help='print what a bag holds')
    inf.add_argument('bag', type=Path)
    opts = parser.parse_args(argv)
    if opts.command == 'record' and opts.max_messages is not None and opts.max_messages < 1:
        parser.error(f'--max-messages: expected >= 1, got {opts.max_messages}')
    try:
        if opts.command == 'record':
            counts = record(opts.out, opts.topics, opts.duration, opts.max_messages, opts.storage)
            print(f'recorded {sum(counts.values())} messages into {opts.out}: {counts}')
        elif opts.command == 'play':
            published = play(opts.bag, opts.rate, opts.topics, opts.loop, opts.start_delay,
                             clock_hz=opts.clock)
            print(f'published {published} messages')
        else:
            print(info(opts.bag))
    except (BagError, OSError, ReaderError, WriterError) as exc:
        print(f'bag: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    return 0


if __name__ == '__main__':
    sys.exit(main())
