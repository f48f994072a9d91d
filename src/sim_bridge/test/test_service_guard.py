"""An unexpected exception in a sim_bridge service is answered and the node keeps serving.

The node runs in this process as its ``main`` runs it and is called over DDS (loopback) by
a client of its own context (``tests/service_testing.py``).
"""
import sys
from pathlib import Path

import pytest

rclpy = pytest.importorskip('rclpy', reason='ROS 2 is not importable: source ros2_ws/env.sh')
node_module = pytest.importorskip('sim_bridge.node',
                                  reason='scene_interfaces not importable: source ros2_ws/env.sh')

sys.path.append(str(Path(__file__).resolve().parents[3] / 'tests'))
from service_testing import raise_once, serve  # noqa: E402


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
