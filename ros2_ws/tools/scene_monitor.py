#!/usr/bin/env python3
"""Print what the scene-understanding graph publishes, then exit.

Subscribes to ``segments`` (scene_interfaces/SegmentArray) and prints, for
every message, the number of segments and the ones above the floor (the
objects), with their centroid and size. Exits after ``--duration``
seconds or on Ctrl-C; with ``--require N`` it exits non-zero unless at
least N segment arrays arrived.
"""
from __future__ import annotations

import argparse
import sys
import time

import rclpy
from arguments import seconds
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from scene_interfaces.msg import SegmentArray


def describe(msg: SegmentArray, min_height_m: float) -> str:
    """One block of text for one SegmentArray."""
    lines = [f'segments: {len(msg.segments)} ({msg.method}), frame {msg.header.frame_id!r}, '
             f'stamp {msg.header.stamp.sec}.{msg.header.stamp.nanosec:09d}']
    for seg in msg.segments:
        c, s = seg.centroid, seg.bbox_size
        if c.z < min_height_m:
            continue
        lines.append(f'  #{seg.id:<3d} {seg.point_count:6d} pts  centroid '
                     f'({c.x:5.2f}, {c.y:5.2f}, {c.z:5.2f}) m  size '
                     f'{s.x:4.2f} x {s.y:4.2f} x {s.z:4.2f} m')
    return '\n'.join(lines)


class SceneMonitor(Node):
    """Count and print the segment arrays that arrive."""

    def __init__(self, topic: str, min_height_m: float):
        super().__init__('scene_monitor')
        self.received = 0
        self._min_height_m = min_height_m
        self.create_subscription(SegmentArray, topic, self._on_segments, 10)

    def _on_segments(self, msg: SegmentArray):
        self.received += 1
        print(describe(msg, self._min_height_m), flush=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--topic', default='/segments')
    parser.add_argument('--duration', type=seconds, default=30.0, help='seconds to listen')
    parser.add_argument('--require', type=int, default=0,
                        help='fail unless at least this many segment arrays arrive')
    parser.add_argument('--min-height', type=float, default=0.1,
                        help='list only segments whose centroid is above this height, metres')
    opts = parser.parse_args(argv)
    rclpy.init()
    node = SceneMonitor(opts.topic, opts.min_height)
    start = time.monotonic()
    deadline = start + opts.duration
    try:
        while rclpy.ok() and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.2)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        received = node.received
        node.destroy_node()
        rclpy.try_shutdown()
    # the time listened, which Ctrl-C makes shorter than --duration
    print(f'scene_monitor: {received} segment arrays in {time.monotonic() - start:.0f} s', flush=True)
    return 0 if received >= opts.require else 1


if __name__ == '__main__':
    sys.exit(main())
