"""perception_node as a separate process, over DDS: segments, markers, the service, bad input."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.integration

PKG = Path(__file__).resolve().parents[1]
CONFIG = PKG / 'config' / 'perception_node.yaml'


def _ros_or_skip():
    try:
        import rclpy  # noqa: F401
        from scene_interfaces.msg import SegmentArray  # noqa: F401
    except ImportError as exc:
        pytest.skip(f'ROS 2 or scene_interfaces not importable ({exc}): source ros2_ws/env.sh')


def _wait(predicate, executor, timeout):
    deadline = time.monotonic() + timeout
    while not predicate() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.1)
    return predicate()


@pytest.fixture
def node_process(tmp_path):
    _ros_or_skip()
    env = dict(os.environ)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.setdefault('ROS_DOMAIN_ID', str(50 + os.getpid() % 50))
    env['PYTHONPATH'] = str(PKG) + os.pathsep + env.get('PYTHONPATH', '')
    log = open(tmp_path / 'node.log', 'wb')
    proc = subprocess.Popen(
        [sys.executable, '-c', 'from perception_node.node import main; main()',
         '--ros-args', '--params-file', str(CONFIG), '-p', 'sensor_position:=[0.0, 0.0, 1.5]'],
        env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    yield proc, tmp_path / 'node.log'
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
    log.close()


def _cloud(points, rgb, frame='world'):
    from perception_node.pointcloud2 import arrays_to_cloud
    from std_msgs.msg import Header
    return arrays_to_cloud(points.astype(np.float32), rgb, Header(frame_id=frame))


def test_node_segments_publishes_markers_and_answers_bad_input(node_process):
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import qos_profile_sensor_data
    from scene_interfaces.msg import SegmentArray
    from scene_interfaces.srv import SegmentCloud
    from sensor_msgs.msg import PointCloud2, PointField
    from visualization_msgs.msg import Marker, MarkerArray

    from perception_node.box_scenes import EYE, FLOOR_BOX, render_boxes
    from perception_node.edge_features import EDGE_FEATURE_NAMES
    from perception_node.features import NODE_FEATURE_NAMES

    proc, log = node_process
    pts, rgb, _ = render_boxes(FLOOR_BOX, EYE, (2.0, 0.0, 0.2), width=320, height=240, fx=290.0,
                               noise=0.001)
    rclpy.init()
    try:
        node = rclpy.create_node('perception_test_client')
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        arrays, markers = [], []
        node.create_subscription(SegmentArray, 'segments', arrays.append, 10)
        node.create_subscription(MarkerArray, 'segment_markers', markers.append, 10)
        pub = node.create_publisher(PointCloud2, 'camera/depth/points', qos_profile_sensor_data)
        good = _cloud(pts, rgb)

        def publish_until(cond, timeout):
            deadline = time.monotonic() + timeout
            while not cond() and time.monotonic() < deadline and proc.poll() is None:
                pub.publish(good)
                _wait(cond, executor, 1.0)
            return cond()

        assert publish_until(lambda: arrays and markers, 90), log.read_text()[-3000:]
        msg = arrays[-1]
        assert msg.method == 'smoothness_region_growing'
        assert tuple(msg.feature_names) == NODE_FEATURE_NAMES
        assert tuple(msg.edge_feature_names) == EDGE_FEATURE_NAMES
        assert (msg.cloud_height, msg.cloud_width) == (240, 320)
        assert len(msg.segments) >= 3
        assert all(len(s.features) == 52 for s in msg.segments)
        assert len(msg.edges) >= 2 and all(len(e.features) == 11 for e in msg.edges)
        ids = {s.id for s in msg.segments}
        assert all(e.source in ids and e.target in ids for e in msg.edges)
        marker = markers[-1]
        assert marker.markers[0].action == Marker.DELETEALL
        assert len(marker.markers) == len(msg.segments) + 1
        assert all(m.type == Marker.POINTS and m.points for m in marker.markers[1:])
        colours = {(m.color.r, m.color.g, m.color.b) for m in marker.markers[1:]}
        assert len(colours) == len(marker.markers) - 1

        # A burst of frames: the busy node drops stale ones instead of queueing them.
        arrays.clear()
        for _ in range(30):
            pub.publish(good)
        _wait(lambda: False, executor, 8.0)
        assert 1 <= len(arrays) < 30

        client = node.create_client(SegmentCloud, 'segment_cloud')
        assert client.wait_for_service(timeout_sec=30)

        def call(cloud):
            future = client.call_async(SegmentCloud.Request(cloud=cloud))
            assert _wait(future.done, executor, 60), 'segment_cloud did not answer'
            return future.result()

        xyz = [PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1)
               for i, n in enumerate('xyz')]
        nan = PointCloud2(height=1, width=4, point_step=12, row_step=48, fields=xyz)
        nan.data = np.full(12, np.nan, dtype='<f4').tobytes()
        no_z = PointCloud2(height=1, width=4, point_step=12, row_step=48, fields=xyz[:2])
        no_z.data = bytes(48)
        bad_step = PointCloud2(height=1, width=4, point_step=8, row_step=32, fields=xyz)
        bad_step.data = bytes(32)
        huge = PointCloud2(height=1, width=10_000_000, point_step=12, row_step=120_000_000,
                           fields=xyz)

        def fields(*specs, step=12, width=4):
            cloud = PointCloud2(height=1, width=width, point_step=step, row_step=width * step,
                                fields=[PointField(name=n, offset=o, datatype=t, count=c)
                                        for n, o, t, c in specs])
            cloud.data = bytes(width * step)
            return cloud
        f32, i8, u8 = PointField.FLOAT32, PointField.INT8, PointField.UINT8
        short = fields(('x', 0, f32, 1), ('y', 4, f32, 1), ('z', 8, f32, 1))
        short.data = bytes(47)
        far = _cloud(pts * np.float32(1e30), rgb)
        cases = [(PointCloud2(), 'no field'), (nan, 'no finite point'), (no_z, 'no field'),
                 (bad_step, 'does not fit'), (huge, 'more than max_points'),
                 (fields(('x', 0, f32, 1), ('y', 0, f32, 1), ('z', 4, f32, 1)), 'overlap'),
                 (fields(('x', 0, i8, 1), ('y', 1, i8, 1), ('z', 2, i8, 1), step=3),
                  "'x': datatype 1 (int8) is not read"),
                 (fields(('x', 0, f32, 1), ('y', 4, f32, 1), ('z', 8, f32, 1), ('rgb', 12, u8, 1),
                         step=13), "'rgb': datatype 2 (uint8) is not read"),
                 (fields(('x', 0, f32, 1), ('y', 4, f32, 1), ('z', 8, f32, 1), ('x', 0, f32, 1)),
                  'appear more than once'),
                 (fields(('x', 0, f32, 3), ('y', 4, f32, 1), ('z', 8, f32, 1)), 'count 3'),
                 (short, 'data has 47 bytes'), (far, 'beyond the 10000 m')]
        first = call(good)
        assert first.success and len(first.segments.segments) >= 3, first.message
        for cloud, expected in cases:
            response = call(cloud)
            assert not response.success and expected in response.message, response.message
            # the node goes on: the good cloud still gets the same segments
            response = call(good)
            assert response.success, response.message
            assert ([s.point_count for s in response.segments.segments]
                    == [s.point_count for s in first.segments.segments])
        # No frame id: segmented the same, the header kept as sent.
        response = call(_cloud(pts, rgb, frame=''))
        assert response.success and response.segments.header.frame_id == ''
        assert len(response.segments.segments) == len(first.segments.segments)
        # An unorganised cloud (height 1, points in any order) is segmented
        # too; without an image its HOG columns are NaN.
        flat = pts.reshape(-1, 3)
        order = np.random.default_rng(0).permutation(len(flat))
        response = call(_cloud(flat[order], rgb.reshape(-1, 3)[order]))
        assert response.success, response.message
        assert response.segments.cloud_height == 1 and len(response.segments.segments) >= 2
        feats = np.array([s.features for s in response.segments.segments])
        assert np.all(np.isnan(feats[:, 20:51])) and np.all(np.isfinite(feats[:, :20]))
        # The same bad clouds on the topic: dropped with a warning, the worker goes on.
        for cloud, _ in cases:
            pub.publish(cloud)
            _wait(lambda: False, executor, 0.2)
        arrays.clear()
        assert publish_until(lambda: arrays, 60), 'no segments after the bad clouds'
        assert len(arrays[-1].segments) == len(first.segments.segments)
        assert 'dropped a cloud: ' in log.read_text()
        assert proc.poll() is None, 'the node died'
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
    os.killpg(proc.pid, signal.SIGINT)
    assert proc.wait(timeout=20) == 0, log.read_text()[-3000:]
