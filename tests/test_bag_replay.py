"""Record the camera into a real rosbag2 bag, replay it into perception_node alone."""
from __future__ import annotations

import subprocess
import sys
import threading

import pytest

from graph_testing import WORKSPACE, wait_for

pytestmark = pytest.mark.integration
BAG_TOOL = WORKSPACE / 'tools' / 'bag.py'

PERCEPTION_ONLY = '''launch:
  - node:
      pkg: perception_node
      exec: perception_node
      name: perception_node
      param:
        - from: "$(find-pkg-share perception_node)/config/perception_node.yaml"
'''


def _bag(*args, timeout=120):
    return subprocess.run([sys.executable, str(BAG_TOOL), *map(str, args)], capture_output=True,
                          text=True, timeout=timeout)


def test_recorded_bag_replays_through_perception(launch_graph, tmp_path):
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from scene_interfaces.msg import SegmentArray

    bag = tmp_path / 'camera_bag'
    camera = launch_graph('perception.launch.yaml')
    # Seconds, not a message count: the clouds are best effort, the segments reliable, so a
    # loaded recorder could fill a count with segments alone and keep no cloud to replay.
    recorded = _bag('record', bag, '/camera/depth/points', '/segments', '--duration', 6)
    assert recorded.returncode == 0, recorded.stderr + camera.output()[-2000:]
    assert camera.stop() == 0

    info = _bag('info', bag)
    assert info.returncode == 0, info.stderr
    counts = {line.split()[0]: (line.split()[1], int(line.split()[2]))
              for line in info.stdout.splitlines() if line.startswith('  /')}
    assert counts['/camera/depth/points'][0] == 'sensor_msgs/msg/PointCloud2', info.stdout
    assert counts['/segments'][0] == 'scene_interfaces/msg/SegmentArray', info.stdout
    assert counts['/camera/depth/points'][1] >= 1, info.stdout
    assert (bag / 'metadata.yaml').is_file() and list(bag.glob('*.mcap'))

    launch_file = tmp_path / 'perception_only.launch.yaml'
    launch_file.write_text(PERCEPTION_ONLY)
    perception = launch_graph(str(launch_file))
    # Best-effort samples sent before the subscription exists are gone: wait for the node.
    assert wait_for(lambda: '[perception_node] [INFO]' in perception.output(), timeout=120), \
        perception.output()[-3000:]
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('bag_replay_probe', context=context)
    arrays = []
    node.create_subscription(SegmentArray, '/segments', arrays.append, 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    try:
        # Under load discovery can outlast the start delay, and the clouds played before the
        # player and the node have matched are gone: play the bag again (at most 3 times).
        for _ in range(3):
            played = _bag('play', bag, '--topics', '/camera/depth/points', '--start-delay', 4)
            assert played.returncode == 0, played.stderr
            if wait_for(lambda: len(arrays) >= 1, timeout=30):
                break
        assert arrays, perception.output()[-3000:]
        assert all(len(a.segments) > 3 for a in arrays)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    assert perception.stop() == 0


def test_bag_tool_errors_are_clear(tmp_path):
    result = _bag('info', tmp_path / 'missing')
    assert result.returncode == 2 and result.stderr.startswith('bag: ')
    result = _bag('play', tmp_path, '--rate', 0)
    assert result.returncode == 2 and 'bag:' in result.stderr
