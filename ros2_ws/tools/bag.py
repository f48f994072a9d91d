#!/usr/bin/env python3
"""Record, play and inspect rosbag2 bags without the ``ros2 bag`` CLI.

Bags are real rosbag2 bags (MCAP storage by default, as Jazzy's
``ros2 bag`` writes them; sqlite3 on request), written and read with the
pure-Python ``rosbags`` library, so ``ros2 bag play`` / ``ros2 bag info``
on a full Jazzy install read them too. Messages travel as serialised CDR:
nothing is decoded on the way.

    bag.py record OUT_DIR TOPIC [TOPIC ...] [--duration S] [--max-messages N]
    bag.py play BAG_DIR [--rate R] [--topics T ...] [--loop] [--start-delay S]
    bag.py info BAG_DIR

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
from pathlib import Path

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'  # whatever the shell had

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


def play(bag: Path, rate=1.0, topics=None, loop=False, start_delay=1.0) -> int:
    """Publish a bag's messages with their recorded timing; return the number published."""
    import rclpy

    if not (rate > 0):  # nan too
        raise BagError(f'rate: expected > 0, got {rate}')
    if not (start_delay >= 0 and math.isfinite(start_delay)):
        raise BagError(f'start_delay: expected finite >= 0 s, got {start_delay}')
    rclpy.init()
    node = rclpy.create_node('bag_player')
    published = 0
    try:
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
            publishers = {c.id: node.create_publisher(message_class(c.msgtype), c.topic,
                                                      playback_qos(c))
                          for c in connections}
            time.sleep(start_delay)  # let subscribers discover the publishers
            while rclpy.ok():  # SIGTERM shuts the context down
                first, wall_start = None, time.monotonic()
                for connection, stamp, data in reader.messages(connections=connections):
                    first = stamp if first is None else first
                    wait = (stamp - first) / 1e9 / rate - (time.monotonic() - wall_start)
                    if wait > 0:
                        time.sleep(wait)
                    if not rclpy.ok():
                        return published
                    publishers[connection.id].publish(bytes(data))
                    published += 1
                if not loop:
                    break
        time.sleep(0.5)  # let the last messages leave before the node goes
        return published
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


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
            print(f'published {play(opts.bag, opts.rate, opts.topics, opts.loop, opts.start_delay)} messages')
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
