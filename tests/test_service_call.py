"""The demo clients' service call sends an unanswered request again (ros2_ws/tools/service_call.py)."""
from __future__ import annotations

import sys
import threading
import time

import pytest

from graph_testing import WORKSPACE

pytestmark = pytest.mark.integration


def test_an_unanswered_request_is_sent_again_and_a_silent_service_times_out():
    rclpy = pytest.importorskip('rclpy', reason='ROS 2 is not importable: source ros2_ws/env.sh')
    from rclpy.callback_groups import ReentrantCallbackGroup
    from rclpy.executors import MultiThreadedExecutor
    from std_srvs.srv import Trigger
    sys.path.insert(0, str(WORKSPACE / 'tools'))
    from service_call import call

    rclpy.init()
    calls = []

    def first_too_late(request, response):   # the first answer comes after the client gave up
        calls.append(time.monotonic())
        if len(calls) == 1:
            time.sleep(1.5)
        response.success, response.message = True, f'answer {len(calls)}'
        return response

    server = rclpy.create_node('service_call_test_server')
    server.create_service(Trigger, 'late_trigger', first_too_late, callback_group=ReentrantCallbackGroup())
    executor = MultiThreadedExecutor(num_threads=2)
    executor.add_node(server)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    client = rclpy.create_node('service_call_test_client')
    try:
        answer = call(client, Trigger, 'late_trigger', Trigger.Request(), timeout=10.0, resend_s=0.5)
        assert answer.message == 'answer 2' and len(calls) == 2
        calls.clear()
        with pytest.raises(RuntimeError, match='did not answer within 1 s'):
            call(client, Trigger, 'late_trigger', Trigger.Request(), timeout=1.0, resend_s=5.0)
        time.sleep(1.0)   # the late answer is sent before the nodes go
    finally:
        executor.shutdown()
        client.destroy_node()
        server.destroy_node()
        rclpy.try_shutdown()
        spinner.join(timeout=5)
