"""Start-up-only parameters are refused at run time, also when set together with the camera."""
import os

import pytest

rclpy = pytest.importorskip('rclpy', reason='ROS 2 is not sourced')
node_module = pytest.importorskip('sim_bridge.node', reason='scene_interfaces is not built/sourced')


@pytest.fixture
def sim_bridge():
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    rclpy.init(args=['--ros-args', '-p', 'publish_images:=false', '-p', 'textures:=false'],
               domain_id=50 + os.getpid() % 50)
    node = node_module.SimBridgeNode()
    yield node
    node.destroy_node()
    rclpy.shutdown()


def test_rate_hz_with_the_camera_is_refused_and_nothing_changes(sim_bridge):
    from rclpy.parameter import Parameter
    eye = list(sim_bridge.get_parameter('camera_eye').value)
    moved = [eye[0] + 0.1, eye[1], eye[2]]
    result = sim_bridge.set_parameters_atomically([Parameter('camera_eye', value=moved),
                                                   Parameter('rate_hz', value=1.0)])
    assert not result.successful and 'rate_hz' in result.reason
    assert sim_bridge.get_parameter('rate_hz').value == 5.0
    assert list(sim_bridge.get_parameter('camera_eye').value) == eye


def test_the_camera_alone_moves(sim_bridge):
    from rclpy.parameter import Parameter
    eye = list(sim_bridge.get_parameter('camera_eye').value)
    moved = [eye[0] + 0.1, eye[1], eye[2]]
    assert sim_bridge.set_parameters([Parameter('camera_eye', value=moved)])[0].successful
    assert sim_bridge._sim.camera_pose[:3, 3] == pytest.approx(moved)


def test_a_negative_noise_seed_is_refused_at_start_up_naming_it():
    # it ended the start-up with 'ValueError: expected non-negative integer', naming nothing
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    rclpy.init(args=['--ros-args', '-p', 'seed:=-1', '-p', 'publish_images:=false'],
               domain_id=50 + os.getpid() % 50)
    try:
        with pytest.raises(ValueError, match='seed: expected >= 0, got -1'):
            node_module.SimBridgeNode()
    finally:
        rclpy.shutdown()


def test_the_demo_room_answers_a_camera_it_cannot_hold_and_keeps_serving(sim_bridge):
    # only a NaN or eye == target was refused in the demo room; a camera inside the table
    # or behind a wall was accepted and rendered
    from geometry_msgs.msg import Point
    from rclpy.parameter import Parameter
    from scene_interfaces.srv import SetCameraPose

    eye = list(sim_bridge.get_parameter('camera_eye').value)
    pose = sim_bridge._sim.camera_pose
    result = sim_bridge.set_parameters([Parameter('camera_eye', value=[2.0, 0.1, 0.72])])[0]
    assert not result.successful and 'is inside the tableTop' in result.reason
    nan = float('nan')
    for where, words in (((nan, 0.0, 1.5), 'eye: expected [x, y, z] finite metres'),
                         ((9.0, 0.0, 1.5), 'outside the tabletop demo room')):
        response = sim_bridge._on_set_camera_pose(
            SetCameraPose.Request(eye=Point(x=where[0], y=where[1], z=where[2]),
                                  target=Point(x=2.0, y=0.0, z=0.74)), SetCameraPose.Response())
        assert not response.success and words in response.message, response.message
    assert list(sim_bridge.get_parameter('camera_eye').value) == eye
    assert (sim_bridge._sim.camera_pose == pose).all()
    response = sim_bridge._on_set_camera_pose(
        SetCameraPose.Request(eye=Point(x=1.0, y=-1.0, z=1.5), target=Point(x=2.0, z=0.74)),
        SetCameraPose.Response())
    assert response.success and response.camera_pose.position.x == 1.0, response.message


@pytest.mark.parametrize('param, match', [('camera_eye:=[.nan, 0.0, 1.6]', 'eye: expected'),
                                          ('camera_eye:=[2.0, 0.1, 0.72]', 'inside the tableTop'),
                                          ("frame_id:=''", 'frame_id: expected a tf2 frame')])
def test_a_bad_start_camera_or_frame_is_refused_at_start_up_naming_it(param, match):
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    rclpy.init(args=['--ros-args', '-p', param, '-p', 'publish_images:=false'],
               domain_id=50 + os.getpid() % 50)
    try:
        with pytest.raises(ValueError, match=match):
            node_module.SimBridgeNode()
    finally:
        rclpy.shutdown()


@pytest.mark.parametrize('room_type', ['office', 'attic'])
def test_a_start_up_scene_starts_whatever_the_demo_room_camera(room_type):
    # camera_eye/camera_target are the demo room's start camera; with room_type the room is
    # shown from its own view, yet a camera outside the demo room ended the start-up with
    # 'camera at (3.50, 1.00, 1.50) m is outside the tabletop demo room'. 'attic' is refused:
    # the node stays in the demo room, from its default camera, and the parameters say so.
    from sim_bridge.tabletop_world import DEFAULT_CAMERA_EYE
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    rclpy.init(args=['--ros-args', '-p', f'room_type:={room_type}', '-p',
                     'camera_eye:=[3.5, 1.0, 1.5]', '-p', 'publish_images:=false', '-p',
                     'textures:=false'], domain_id=50 + os.getpid() % 50)
    try:
        node = node_module.SimBridgeNode()
        try:
            shown = node._sim.camera_pose[:3, 3]
            assert node._sim.scene_id.startswith('office') == (room_type == 'office')
            assert node.get_parameter('camera_eye').value == pytest.approx(list(shown))
            if room_type == 'attic':
                assert node._sim.scene_id == 'tabletop_demo'
                assert shown == pytest.approx(DEFAULT_CAMERA_EYE)
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown()


def test_two_camera_changes_at_once_leave_the_parameters_showing_the_camera(sim_bridge,
                                                                            monkeypatch):
    # ros2 param set (parameter services' thread) and set_camera_pose (scene services' thread)
    # at once: rclpy stores a change's values after the callback that moved the camera
    # returned; the first change's values were stored after the second had moved it
    import threading

    from rclpy.parameter import Parameter
    eye = list(sim_bridge.get_parameter('camera_eye').value)
    first, second = [eye[0] + 0.1, eye[1], eye[2]], [eye[0] + 0.2, eye[1], eye[2]]
    moved, release = threading.Event(), threading.Event()
    real = sim_bridge._sim.move_camera

    def move_then_wait(new_eye, target):
        message = real(new_eye, target)
        if list(new_eye) == pytest.approx(first):
            moved.set()
            release.wait(5.0)   # the window between the callback and rclpy's store
        return message
    monkeypatch.setattr(sim_bridge._sim, 'move_camera', move_then_wait)
    a = threading.Thread(target=sim_bridge.set_parameters,
                         args=([Parameter('camera_eye', value=first)],))
    b = threading.Thread(target=sim_bridge.set_parameters_atomically,
                         args=([Parameter('camera_eye', value=second)],))
    a.start()
    assert moved.wait(5.0)
    b.start()
    b.join(0.5)   # without the node's lock, the second change is done by now
    release.set()
    a.join(5.0)
    b.join(5.0)
    shown = list(sim_bridge.get_parameter('camera_eye').value)
    assert shown == pytest.approx(list(sim_bridge._sim.camera_pose[:3, 3]))
    assert shown == pytest.approx(second)
