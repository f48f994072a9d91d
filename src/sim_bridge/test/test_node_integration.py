"""The sim_bridge node as a separate process, over DDS: topics, services, bad input."""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import threading
import time

import pytest

pytestmark = pytest.mark.integration

rclpy = pytest.importorskip('rclpy', reason='ROS 2 is not importable: source ros2_ws/env.sh')
try:
    from scene_interfaces.msg import SceneGroundTruth
    from scene_interfaces.srv import GenerateScene, LoadScene
except ImportError:   # pragma: no cover - depends on the environment
    pytest.skip('scene_interfaces is not built: run bash ros2_ws/setup.sh and source '
                'ros2_ws/env.sh', allow_module_level=True)


def _wait(predicate, timeout, interval=0.1):
    deadline = time.monotonic() + timeout
    while not predicate() and time.monotonic() < deadline:
        time.sleep(interval)
    return predicate()


@pytest.fixture(scope='module')
def node_process(tmp_path_factory):
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_DOMAIN_ID=os.environ.get('ROS_DOMAIN_ID', '45'))
    os.environ.update(ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=env['ROS_DOMAIN_ID'])
    log = open(tmp_path_factory.mktemp('sim') / 'sim_bridge.log', 'wb')
    proc = subprocess.Popen([sys.executable, '-m', 'sim_bridge.node', '--ros-args',
                             '-p', 'rate_hz:=5.0'], env=env, stdout=log,
                            stderr=subprocess.STDOUT, start_new_session=True)
    yield proc
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    log.close()


@pytest.fixture(scope='module')
def probe(node_process):
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import CameraInfo, PointCloud2

    from sim_bridge.node import LATCHED_QOS

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('sim_bridge_test_probe', context=context)
    received = {'clouds': [], 'truths': [], 'info': []}
    # Timing from the small camera_info, sent with every frame (big clouds may be dropped
    # by a best-effort reader on a busy machine).
    node.create_subscription(CameraInfo, '/camera/camera_info',
                             lambda m: received['info'].append(time.monotonic()),
                             qos_profile_sensor_data)
    node.create_subscription(PointCloud2, '/camera/depth/points',
                             lambda m: received['clouds'].append((time.monotonic(), m)),
                             qos_profile_sensor_data)
    node.create_subscription(SceneGroundTruth, '/sim/ground_truth',
                             lambda m: received['truths'].append(m), LATCHED_QOS)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    yield node, received
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)
    thread.join(timeout=5)


def _call(node, srv_type, name, request, timeout=60.0):
    client = node.create_client(srv_type, name)
    assert client.wait_for_service(timeout_sec=timeout), f'{name} did not appear'
    future = client.call_async(request)
    assert _wait(future.done, timeout), f'{name} did not answer'
    return future.result()


def test_cloud_and_ground_truth_arrive(probe, node_process):
    node, received = probe
    assert _wait(lambda: len(received['clouds']) >= 3 and received['truths'], 90), \
        'no cloud or ground truth from sim_bridge'
    _, cloud = received['clouds'][-1]
    assert (cloud.height, cloud.width) == (480, 640)
    assert [f.name for f in cloud.fields][:4] == ['x', 'y', 'z', 'rgb']
    truth = received['truths'][-1]
    assert len(truth.point_labels) == 640 * 480 == len(truth.point_instances)
    assert 'tableTop' in truth.label_names and truth.scene_id == 'tabletop_demo'
    stamps = {(m.header.stamp.sec, m.header.stamp.nanosec) for _, m in received['clouds']}
    assert any((t.header.stamp.sec, t.header.stamp.nanosec) in stamps for t in received['truths'])


def test_services_work_and_bad_input_is_answered(probe, node_process):
    node, received = probe
    bad = _call(node, GenerateScene, '/generate_scene',
                GenerateScene.Request(room_type='garage', seed=0, arrangement=0))
    assert not bad.success and 'room_type' in bad.message
    ok = _call(node, GenerateScene, '/generate_scene',
               GenerateScene.Request(room_type='office', seed=1, arrangement=0))
    assert ok.success and ok.scene_id == 'office_seed1_arr0', ok.message
    scene = json.loads(ok.scene_json)
    assert scene['room']['type'] == 'office'
    assert _wait(lambda: received['truths'] and received['truths'][-1].scene_id == ok.scene_id, 30)

    for request, words in ((LoadScene.Request(), 'exactly one'),
                           (LoadScene.Request(scene_json='{"format": '), 'malformed JSON'),
                           (LoadScene.Request(path='/nonexistent/scene.json'),
                            "path: cannot read the scene file '/nonexistent/scene.json': No such file")):
        answer = _call(node, LoadScene, '/load_scene', request)
        assert not answer.success and words in answer.message, answer.message
        assert '[Errno' not in answer.message, answer.message

    twin = dict(scene['furniture'][0], id='twin_of_' + scene['furniture'][0]['id'])
    overlapping = dict(scene, furniture=scene['furniture'] + [twin])
    unknown = dict(scene, objects=[dict(scene['objects'][0], category='vase')])
    for bad_scene, words in ((overlapping, 'overlapping furniture'),
                             (unknown, "unknown object class 'vase'")):
        answer = _call(node, LoadScene, '/load_scene',
                       LoadScene.Request(scene_json=json.dumps(bad_scene)))
        assert not answer.success and words in answer.message, answer.message
        assert answer.scene_id == ok.scene_id   # the loaded scene stays

    supports = {o['support'] for o in scene['objects']}
    leaf = next(o for o in scene['objects'] if o['id'] not in supports)
    from scene_interfaces.srv import AddObject, RemoveObject
    removed = _call(node, RemoveObject, '/remove_object', RemoveObject.Request(object_id=leaf['id']))
    assert removed.success and removed.scene_id == ok.scene_id, removed.message
    again = _call(node, RemoveObject, '/remove_object', RemoveObject.Request(object_id=leaf['id']))
    assert not again.success and leaf['id'] in again.message
    added = _call(node, AddObject, '/add_object', AddObject.Request(object_json=json.dumps(leaf)))
    assert added.success, added.message
    clash = _call(node, AddObject, '/add_object', AddObject.Request(object_json=json.dumps(leaf)))
    assert not clash.success
    malformed = _call(node, AddObject, '/add_object', AddObject.Request(object_json='{"class"'))
    assert not malformed.success and malformed.message

    from geometry_msgs.msg import Pose
    from scene_interfaces.srv import CheckPlacementStability
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = leaf['position']
    pose.orientation.z, pose.orientation.w = math.sin(leaf['yaw'] / 2), math.cos(leaf['yaw'] / 2)
    pose.position.z += 0.002
    stays = _call(node, CheckPlacementStability, '/check_placement_stability',
                  CheckPlacementStability.Request(object_id=leaf['id'], pose=pose, duration_s=0.5))
    assert stays.success and stays.stable, stays.message
    pose.position.z += 1.0
    falls = _call(node, CheckPlacementStability, '/check_placement_stability',
                  CheckPlacementStability.Request(object_id=leaf['id'], pose=pose, duration_s=0.6))
    assert falls.success and not falls.stable and falls.displacement_m > 0.3, falls.message
    nothing = _call(node, CheckPlacementStability, '/check_placement_stability',
                    CheckPlacementStability.Request(pose=pose))
    assert not nothing.success and 'object_id' in nothing.message

    from std_srvs.srv import Trigger
    reset = _call(node, Trigger, '/reset_scene', Trigger.Request())
    assert reset.success, reset.message
    assert node_process.poll() is None, 'the node died'


def test_camera_moves_and_refuses_poses_outside_the_room(probe, node_process):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    node, received = probe
    ok = _call(node, GenerateScene, '/generate_scene',
               GenerateScene.Request(room_type='bedroom', seed=2, arrangement=0))
    assert ok.success
    outline = json.loads(ok.scene_json)['room']['outline']
    xs, ys = [v[0] for v in outline], [v[1] for v in outline]

    def set_eye(eye):
        value = ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=eye)
        return _call(node, SetParameters, '/sim_bridge/set_parameters',
                     SetParameters.Request(parameters=[Parameter(name='camera_eye', value=value)]))
    outside = set_eye([max(xs) + 5.0, max(ys) + 5.0, 1.5]).results[0]
    assert not outside.successful and 'outside the room' in outside.reason
    assert node_process.poll() is None

    from geometry_msgs.msg import Point
    from scene_interfaces.srv import SetCameraPose
    centre = Point(x=(min(xs) + max(xs)) / 2, y=(min(ys) + max(ys)) / 2, z=1.5)
    far = Point(x=max(xs) + 5.0, y=max(ys) + 5.0, z=1.5)
    refused = _call(node, SetCameraPose, '/set_camera_pose', SetCameraPose.Request(eye=far, target=centre))
    assert not refused.success and 'outside the room' in refused.message
    for eye in ([0.9, 0.5], [0.5, 0.9]):   # two spots near the room's centre, one must be free
        eye = Point(x=centre.x + eye[0] - 0.7, y=centre.y + eye[1] - 0.7, z=1.6)
        moved = _call(node, SetCameraPose, '/set_camera_pose',
                      SetCameraPose.Request(eye=eye, target=Point(x=centre.x, y=centre.y, z=0.5)))
        if moved.success:
            break
    assert moved.success, moved.message
    p = moved.camera_pose.position
    assert abs(p.x - eye.x) < 1e-6 and abs(p.y - eye.y) < 1e-6 and abs(p.z - eye.z) < 1e-6


def test_publishing_continues_while_services_run(probe, node_process):
    node, received = probe
    start = time.monotonic()
    for seed in (3, 4):
        answer = _call(node, GenerateScene, '/generate_scene',
                       GenerateScene.Request(room_type='living_room', seed=seed, arrangement=0))
        assert answer.success, answer.message
    _wait(lambda: False, 2.0)
    times = [t for t in received['info'] if t >= start]
    assert len(times) >= 3
    gaps = [b - a for a, b in zip(times, times[1:])]
    # Building a room takes well under a second; a stall of the timer would show here.
    assert max(gaps) < 3.0, f'publishing stalled for {max(gaps):.1f} s'
    rate = (len(times) - 1) / (times[-1] - times[0])
    print(f'sim_bridge published at {rate:.2f} Hz during and after two generate_scene calls')


def test_bad_requests_are_answered_and_a_good_one_still_is(probe, node_process):
    """Each bad request gets success=False with the reason; the next good one its answer."""
    import numpy as np
    from geometry_msgs.msg import Point, Pose
    from scene_interfaces.msg import PlacingItem
    from scene_interfaces.srv import AddObject, CheckPlacementStability, RemoveObject, SetCameraPose

    from perception_node.pointcloud2 import arrays_to_cloud

    node, _ = probe
    ok = _call(node, GenerateScene, '/generate_scene',
               GenerateScene.Request(room_type='office', seed=1, arrangement=0))
    assert ok.success, ok.message
    scene = json.loads(ok.scene_json)
    supports = {o['support'] for o in scene['objects']}
    leaf = next(o for o in scene['objects'] if o['id'] not in supports)

    def pose(x, y, z, w=1.0):
        p = Pose()
        p.position.x, p.position.y, p.position.z = float(x), float(y), float(z)
        p.orientation.z, p.orientation.w = math.sin(leaf['yaw'] / 2), math.cos(leaf['yaw'] / 2)
        if w == 0.0:
            p.orientation.z = p.orientation.w = 0.0
        return p
    rest = pose(*leaf['position'][:2], leaf['position'][2] + 0.002)
    good = CheckPlacementStability.Request(object_id=leaf['id'], pose=rest, duration_s=0.3)
    first = _call(node, CheckPlacementStability, '/check_placement_stability', good)
    assert first.success and first.stable, first.message

    nan = float('nan')
    rng = np.random.default_rng(0)
    box = rng.uniform((-0.05, -0.05, 0.0), (0.05, 0.05, 0.05), size=(200_000, 3))
    far_item = dict(leaf, id='far_away', position=[1e4, 1e4, 0.0], support='floor')
    nan_item = dict(leaf, id='nan_item', position=[nan, 0.0, 0.0])
    centre = Point(x=leaf['position'][0], y=leaf['position'][1], z=1.5)
    cases = [
        (LoadScene, '/load_scene', LoadScene.Request(scene_json='[' * 100_000), 'nested deeper'),
        (LoadScene, '/load_scene', LoadScene.Request(path='/dev/zero'), 'not a regular file'),
        (LoadScene, '/load_scene', LoadScene.Request(path='/tmp'), 'not a regular file'),
        (LoadScene, '/load_scene', LoadScene.Request(scene_json=json.dumps(dict(
            scene, objects=[dict(leaf, id=f'copy_{k}') for k in range(300)]))),
         'more than the 200 accepted'),
        (GenerateScene, '/generate_scene', GenerateScene.Request(room_type='garage'), 'room_type'),
        (GenerateScene, '/generate_scene', GenerateScene.Request(room_type='office', seed=-1),
         'seed'),
        (AddObject, '/add_object', AddObject.Request(object_json='[' * 100_000), 'nested deeper'),
        (AddObject, '/add_object', AddObject.Request(object_json=json.dumps(nan_item)),
         'expected 3 finite numbers'),
        (AddObject, '/add_object', AddObject.Request(object_json=json.dumps(far_item)),
         'outside the room'),
        (RemoveObject, '/remove_object', RemoveObject.Request(object_id='no_such_thing'),
         "no object 'no_such_thing'"),
        (SetCameraPose, '/set_camera_pose', SetCameraPose.Request(
            eye=Point(x=nan, y=1.0, z=1.5), target=centre), 'eye: expected [x, y, z] finite'),
        (SetCameraPose, '/set_camera_pose', SetCameraPose.Request(eye=centre, target=centre),
         'coincide'),
        (CheckPlacementStability, '/check_placement_stability', CheckPlacementStability.Request(
            object_id=leaf['id'], pose=pose(nan, 0, 0)), 'position: expected (3,) finite'),
        (CheckPlacementStability, '/check_placement_stability', CheckPlacementStability.Request(
            object_id=leaf['id'], pose=pose(*leaf['position'], w=0.0)), 'zero quaternion'),
        (CheckPlacementStability, '/check_placement_stability', CheckPlacementStability.Request(
            object_id='no_such_thing', pose=rest), "no object 'no_such_thing'"),
        (CheckPlacementStability, '/check_placement_stability', CheckPlacementStability.Request(
            object=PlacingItem(cloud=arrays_to_cloud(np.zeros((0, 3), np.float32))), pose=rest),
         'empty'),
        (CheckPlacementStability, '/check_placement_stability', CheckPlacementStability.Request(
            object=PlacingItem(cloud=arrays_to_cloud(np.full((9, 3), nan, np.float32))),
            pose=rest), 'at least 4 finite'),
        # both given: the cloud was silently ignored for the scene object
        (CheckPlacementStability, '/check_placement_stability', CheckPlacementStability.Request(
            object_id=leaf['id'], object=PlacingItem(cloud=arrays_to_cloud(
                box[:100].astype(np.float32))), pose=rest), 'give exactly one'),
        # a cloud in millimetres was dropped as a body larger than the room, 'unstable'
        (CheckPlacementStability, '/check_placement_stability', CheckPlacementStability.Request(
            object=PlacingItem(cloud=arrays_to_cloud((box[:100] * 1000).astype(np.float32))),
            pose=rest), 'farther than the'),
        (CheckPlacementStability, '/check_placement_stability', CheckPlacementStability.Request(
            object_id=leaf['id'], pose=rest, duration_s=float('inf')), 'duration_s'),
        (CheckPlacementStability, '/check_placement_stability', CheckPlacementStability.Request(
            object_id=leaf['id'], pose=rest, duration_s=1e30), 'at most 10.0 s'),
        (CheckPlacementStability, '/check_placement_stability', CheckPlacementStability.Request(
            object_id=leaf['id'], pose=rest, duration_s=-1.0), 'duration_s'),
        (CheckPlacementStability, '/check_placement_stability', CheckPlacementStability.Request(
            object_id=leaf['id'], pose=pose(1e4, 1e4, 1.0)), 'outside the room'),
    ]
    for srv, name, request, words in cases:
        answer = _call(node, srv, name, request)
        assert not answer.success and words in answer.message, (name, answer.message)
        again = _call(node, CheckPlacementStability, '/check_placement_stability', good)
        assert again.success and again.stable, (name, again.message)
        assert again.final_pose == first.final_pose, name
    # A 200,000-point object cloud (pybullet.error killed the node) is dropped as its hull.
    big = _call(node, CheckPlacementStability, '/check_placement_stability',
                CheckPlacementStability.Request(object=PlacingItem(cloud=arrays_to_cloud(
                    box.astype(np.float32))), pose=pose(*leaf['position'][:2], 2.0),
                    duration_s=0.3))
    assert big.success, big.message
    assert node_process.poll() is None, 'the node died'
