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
