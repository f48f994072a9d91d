"""An unexpected exception in segment_cloud is answered, one in the cloud callback drops that
cloud, and the node keeps running.

The node runs in this process as its ``main`` runs it and is called over DDS (loopback) by
a client of its own context (``tests/service_testing.py``).
"""
import sys
from pathlib import Path

import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy', reason='ROS 2 is not importable: source ros2_ws/env.sh')
node_module = pytest.importorskip('perception_node.node',
                                  reason='scene_interfaces not importable: source ros2_ws/env.sh')

sys.path.append(str(Path(__file__).resolve().parents[3] / 'tests'))
from service_testing import raise_once, serve  # noqa: E402


def test_an_unexpected_error_is_answered_and_the_next_request_served(monkeypatch):
    from scene_interfaces.srv import SegmentCloud
    from std_msgs.msg import Header

    from perception_node.box_scenes import EYE, FLOOR_BOX, render_boxes
    from perception_node.pointcloud2 import arrays_to_cloud
    points, rgb, _ = render_boxes(FLOOR_BOX, EYE, (2.0, 0.0, 0.2), noise=0.001)
    request = SegmentCloud.Request(cloud=arrays_to_cloud(points.astype(np.float32), rgb,
                                                         Header(frame_id='world')))
    with serve(node_module.PerceptionNode, 'sensor_position:=[0.0, 0.0, 1.5]') as served:
        good = served.call(SegmentCloud, 'segment_cloud', request)
        assert good.success and len(good.segments.segments) >= 2, good.message
        monkeypatch.setattr(node_module, 'cloud_to_arrays', raise_once(node_module.cloud_to_arrays))
        bad = served.call(SegmentCloud, 'segment_cloud', request)
        assert not bad.success and not bad.segments.segments
        assert bad.message.startswith('internal error in segment_cloud: RuntimeError: injected bug')
        again = served.call(SegmentCloud, 'segment_cloud', request)
    assert again.success, again.message
    assert ([s.point_count for s in again.segments.segments]
            == [s.point_count for s in good.segments.segments])


def test_an_unexpected_error_in_the_cloud_callback_drops_that_cloud_only(monkeypatch):
    from rclpy.qos import qos_profile_sensor_data
    from scene_interfaces.msg import SegmentArray
    from sensor_msgs.msg import PointCloud2
    from std_msgs.msg import Header

    from perception_node.box_scenes import EYE, FLOOR_BOX, render_boxes
    from perception_node.pointcloud2 import arrays_to_cloud
    points, rgb, _ = render_boxes(FLOOR_BOX, EYE, (2.0, 0.0, 0.2), noise=0.001)
    cloud = arrays_to_cloud(points.astype(np.float32), rgb, Header(frame_id='world'))
    # on the class, before the node subscribes with it: the first cloud heard raises
    on_cloud = raise_once(node_module.PerceptionNode._on_cloud)
    monkeypatch.setattr(node_module.PerceptionNode, '_on_cloud', on_cloud)
    with serve(node_module.PerceptionNode, 'sensor_position:=[0.0, 0.0, 1.5]') as served:
        publisher = served.caller.create_publisher(PointCloud2, 'camera/depth/points',
                                                   qos_profile_sensor_data)
        segments = served.wait_for_message(SegmentArray, 'segments',
                                           publish=lambda: publisher.publish(cloud), every_s=1.0)
        reference = served.node.segment(cloud)[0]
    assert len(on_cloud.calls) >= 2      # the first cloud raised, a later one was segmented
    assert len(segments.segments) >= 2
    assert [s.point_count for s in segments.segments] == \
        [s.point_count for s in reference.segments]
