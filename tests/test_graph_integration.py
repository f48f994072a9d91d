"""sim_bridge and perception_node as separate processes, through the runner, over DDS."""
from __future__ import annotations

import signal
import threading

import numpy as np
import pytest

from graph_testing import wait_for

pytestmark = pytest.mark.integration


@pytest.fixture
def ros_node():
    """An rclpy node in the test process, spun on a background thread."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('graph_test_probe', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    yield node
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)
    thread.join(timeout=5)


def _call(node, srv_type, name, request, timeout=30.0, resend_s=10.0):
    """Call a service; a request unanswered after ``resend_s`` is sent again, until ``timeout``.

    A request sent just after the service is discovered can lose its answer: the server's
    reply writer may not have matched this client's reader yet, and Fast DDS then drops the
    reply ("client will not receive response", ros2/ros2#1017; the same race in Cyclone DDS,
    ros2/rmw_cyclonedds#187). The scene-graph test lost one answer for 60 s in 2 of about
    10 runs here. A node that does not answer at all still fails at ``timeout``.
    """
    client = node.create_client(srv_type, name)
    assert client.wait_for_service(timeout_sec=timeout), f'service {name} did not appear'
    for _ in range(max(1, int(np.ceil(timeout / resend_s)))):
        future = client.call_async(request)
        if wait_for(future.done, resend_s):
            return future.result()
        client.remove_pending_request(future)
        print(f'{name}: no answer in {resend_s} s, sending the request again', flush=True)
    raise AssertionError(f'service {name} did not answer in {timeout} s')


def test_segments_arrive_and_the_objects_on_the_table_are_found(launch_graph, ros_node):
    from scene_interfaces.msg import SegmentArray
    from sim_bridge.tabletop_world import TABLE_HEIGHT_M, TabletopWorld

    with TabletopWorld() as world:
        objects = [(o.name, np.asarray(o.position), np.asarray(o.size)) for o in world.objects]
    arrays = []
    ros_node.create_subscription(SegmentArray, '/segments', arrays.append, 10)
    graph = launch_graph('perception.launch.yaml')
    assert wait_for(lambda: len(arrays) >= 2, timeout=120), graph.output()[-3000:]

    msg = arrays[-1]
    assert msg.header.frame_id == 'world'
    assert msg.cloud_height == 480 and msg.cloud_width == 640
    centroids = np.array([[s.centroid.x, s.centroid.y, s.centroid.z] for s in msg.segments])
    sizes = np.array([[s.bbox_size.x, s.bbox_size.y, s.bbox_size.z] for s in msg.segments])
    for name, position, size in objects:
        # The camera sees each object from one side: its segment's centroid is
        # within the object's footprint plus a margin, above the table top.
        near = np.linalg.norm(centroids[:, :2] - position[:2], axis=1) < max(size[:2]) / 2 + 0.05
        above = (centroids[:, 2] > TABLE_HEIGHT_M) & (centroids[:, 2] < TABLE_HEIGHT_M + size[2] + 0.03)
        small = sizes.max(axis=1) < max(size) + 0.1
        assert np.any(near & above & small), f'{name} at {position} not found in {centroids}'
    # The table top itself is a large horizontal segment at table height.
    normals_z = np.array([abs(s.normal.z) for s in msg.segments])
    table = (np.abs(centroids[:, 2] - TABLE_HEIGHT_M) < 0.03) & (normals_z > 0.9) & (sizes[:, 0] > 1.0)
    assert table.any(), 'no table-top segment'
    assert graph.stop() == 0, graph.output()[-3000:]


def test_services_answer_bad_input_and_unavailable_capabilities(launch_graph, ros_node):
    from scene_interfaces.srv import Anticipate, ArrangeObjects, PlanPlacements, SegmentCloud
    from sensor_msgs.msg import PointCloud2, PointField

    graph = launch_graph('scene_graph.launch.yaml')
    empty = SegmentCloud.Request(cloud=PointCloud2())
    response = _call(ros_node, SegmentCloud, '/segment_cloud', empty, timeout=60)
    assert not response.success and 'no field' in response.message

    nan_cloud = PointCloud2(height=1, width=4, point_step=12, row_step=48, is_dense=False)
    nan_cloud.fields = [PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1)
                        for i, n in enumerate('xyz')]
    nan_cloud.data = np.full(12, np.nan, dtype='<f4').tobytes()
    response = _call(ros_node, SegmentCloud, '/segment_cloud', SegmentCloud.Request(cloud=nan_cloud))
    assert not response.success and 'no finite point' in response.message

    for srv_type, name in ((ArrangeObjects, '/arrange_objects'), (PlanPlacements, '/plan_placements'),
                           (Anticipate, '/anticipate')):
        response = _call(ros_node, srv_type, name, srv_type.Request(), timeout=60)
        if not response.success:
            assert response.message, f'{name} failed without saying why'
    # The perception node survived both bad clouds.
    response = _call(ros_node, SegmentCloud, '/segment_cloud', empty)
    assert not response.success
    assert graph.stop() == 0, graph.output()[-3000:]


def test_runner_stops_every_node_on_sigterm_leaving_no_orphans(launch_graph):
    import os

    names = ('sim_bridge', 'perception_node', 'ilcrf_node', 'anticipation_node', 'placing_node')
    graph = launch_graph('scene_graph.launch.yaml')
    # Wait until every node has logged from inside rclpy: all are up and spinning.
    assert wait_for(lambda: all(f'[{n}] [INFO]' in graph.output() for n in names), timeout=120), \
        graph.output()[-3000:]
    pids = graph.child_pids()
    assert len(pids) == 5
    code = graph.stop(signal.SIGTERM)
    assert code == 0, graph.output()[-3000:]

    def alive(pid):
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        return True

    assert not [p for p in pids if alive(p)], 'nodes left running after the runner stopped'
    out = graph.output()
    for name in names:
        assert f'[launch] {name} exited with code' in out and '(stopped)' in out
