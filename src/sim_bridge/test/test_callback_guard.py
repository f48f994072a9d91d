"""An unexpected exception in a sim_bridge callback is answered and the node keeps running.

In a service: answered ``internal error``; in the camera timer: that frame is dropped and the
next one published; in the parameter check: the change is refused with that reason.

The node runs in this process as its ``main`` runs it and is called over DDS (loopback) by
a client of its own context (``tests/service_testing.py``).
"""
import sys
import time
from pathlib import Path

import pytest

rclpy = pytest.importorskip('rclpy', reason='ROS 2 is not importable: source ros2_ws/env.sh')
node_module = pytest.importorskip('sim_bridge.node',
                                  reason='scene_interfaces not importable: source ros2_ws/env.sh')

sys.path.append(str(Path(__file__).resolve().parents[3] / 'tests'))
from service_testing import (INJECTED_PARAMETER_BUG, injected_bug, raise_once,  # noqa: E402
                             serve)


def test_an_unexpected_error_is_answered_and_the_next_request_served(monkeypatch):
    from std_srvs.srv import Trigger
    with serve(node_module.SimBridgeNode, 'rate_hz:=1.0', 'publish_images:=false',
               'publish_ground_truth:=false') as served:
        good = served.call(Trigger, 'reset_scene', Trigger.Request())
        assert good.success and good.message.startswith('rebuilt '), good.message
        monkeypatch.setattr(served.node._sim, 'reset', raise_once(served.node._sim.reset))
        bad = served.call(Trigger, 'reset_scene', Trigger.Request())
        assert not bad.success
        assert bad.message.startswith('internal error in reset_scene: RuntimeError: injected bug')
        again = served.call(Trigger, 'reset_scene', Trigger.Request())
    assert again.success and again.message == good.message, again.message


def test_an_unexpected_error_in_the_camera_timer_drops_that_frame_only(monkeypatch):
    from geometry_msgs.msg import PoseStamped
    with serve(node_module.SimBridgeNode, 'rate_hz:=5.0', 'publish_images:=false',
               'publish_ground_truth:=false') as served:
        capture = raise_once(served.node._sim.capture)
        monkeypatch.setattr(served.node._sim, 'capture', capture)
        deadline = time.monotonic() + 20
        while not capture.calls and time.monotonic() < deadline:
            time.sleep(0.05)
        assert capture.calls, 'the timer never rendered a frame'
        # subscribed after the tick that raised: this is a later frame
        pose = served.wait_for_message(PoseStamped, 'camera/pose')
    assert len(capture.calls) >= 2 and pose.header.frame_id == 'world'


def test_an_unexpected_error_in_the_parameter_check_refuses_the_change(monkeypatch):
    with serve(node_module.SimBridgeNode, 'rate_hz:=1.0', 'publish_images:=false',
               'publish_ground_truth:=false') as served:
        eye = list(served.node.get_parameter('camera_eye').value)
        moved = [eye[0] + 0.1, eye[1], eye[2]]
        real = served.node._sim.move_camera
        monkeypatch.setattr(served.node._sim, 'move_camera', injected_bug)
        refused = served.set_parameter('camera_eye', moved)
        assert not refused.successful
        assert refused.reason.startswith(INJECTED_PARAMETER_BUG), refused.reason
        assert list(served.node.get_parameter('camera_eye').value) == eye
        monkeypatch.setattr(served.node._sim, 'move_camera', real)
        accepted = served.set_parameter('camera_eye', moved)
        assert accepted.successful, accepted.reason
        assert list(served.node.get_parameter('camera_eye').value) == moved
