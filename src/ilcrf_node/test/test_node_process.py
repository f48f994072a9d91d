"""Start ilcrf_node as a process and call arrange_objects over DDS (loopback only)."""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

rclpy = pytest.importorskip('rclpy', reason='ROS 2 is not sourced')
pytest.importorskip('scene_interfaces.srv', reason='scene_interfaces is not built/sourced')

from scene_interfaces.srv import ArrangeObjects  # noqa: E402

PKG = Path(__file__).resolve().parents[1]


def _scene():
    desk = {'id': 'desk_0', 'category': 'desk', 'position': [2.0, 3.4, 0.0], 'yaw': -1.5708,
            'size': [0.7, 1.2, 0.74], 'support': 'floor',
            'parts': [{'label': 'tableTop', 'shape': 'box', 'size': [0.7, 1.2, 0.04],
                       'offset': [0.0, 0.0, 0.72]}]}
    chair = {'id': 'chair_0', 'category': 'chair', 'position': [2.0, 2.75, 0.0], 'yaw': 1.5708,
             'size': [0.42, 0.42, 0.9], 'support': 'floor',
             'parts': [{'label': 'chairBase', 'shape': 'box', 'size': [0.42, 0.42, 0.42],
                        'offset': [0.0, 0.0, 0.21]},
                       {'label': 'chairBackRest', 'shape': 'box', 'size': [0.04, 0.42, 0.5],
                        'offset': [-0.2, 0.0, 0.65]}]}
    return {'format': 'hallucinated-humans-scene', 'version': 1, 'scene_id': 'office_seed0_arr0',
            'room': {'type': 'office', 'outline': [[0, 0], [4, 0], [4, 4], [0, 4]],
                     'height': 2.6}, 'furniture': [desk, chair], 'objects': []}


@pytest.fixture()
def node_process():
    env = dict(os.environ)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.setdefault('ROS_DOMAIN_ID', '42')
    env['PYTHONPATH'] = str(PKG) + os.pathsep + env.get('PYTHONPATH', '')
    proc = subprocess.Popen([sys.executable, '-m', 'ilcrf_node.node', '--ros-args', '-p',
                             'gibbs_sweeps:=12'], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.setdefault('ROS_DOMAIN_ID', env['ROS_DOMAIN_ID'])
    try:
        yield proc
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.mark.integration
def test_arrange_objects_service_answers_and_refuses(node_process):
    rclpy.init()
    try:
        node = rclpy.create_node('ilcrf_test_client')
        client = node.create_client(ArrangeObjects, 'arrange_objects')
        assert client.wait_for_service(timeout_sec=30), 'arrange_objects never appeared'

        def call(**kwargs):
            future = client.call_async(ArrangeObjects.Request(**kwargs))
            deadline = time.monotonic() + 60
            while not future.done() and time.monotonic() < deadline:
                rclpy.spin_once(node, timeout_sec=0.1)
            assert future.done(), 'no answer within 60 s'
            return future.result()

        ok = call(scene_json=json.dumps(_scene()), object_classes=['monitor'], seed=1)
        assert ok.success, ok.message
        assert len(ok.placements) == 1 and ok.placements[0].object_class == 'monitor'
        assert len(ok.heatmaps) == 1 and ok.humans
        bad = call(scene_json=json.dumps(_scene()), object_classes=['vase'])
        assert not bad.success and 'vase' in bad.message
        none = call(object_classes=['monitor'])
        assert not none.success and 'scene' in none.message
        node.destroy_node()
    finally:
        rclpy.shutdown()


@pytest.mark.integration
def test_arrange_objects_action_gives_feedback_every_sweep_and_cancels(node_process):
    from rclpy.action import ActionClient
    from scene_interfaces.action import ArrangeObjects as ArrangeObjectsAction

    rclpy.init()
    try:
        node = rclpy.create_node('ilcrf_action_client')
        client = ActionClient(node, ArrangeObjectsAction, 'arrange_objects')
        assert client.wait_for_server(timeout_sec=30), 'the arrange_objects action never appeared'

        def spin_until(future, timeout=60):
            deadline = time.monotonic() + timeout
            while not future.done() and time.monotonic() < deadline:
                rclpy.spin_once(node, timeout_sec=0.1)
            assert future.done(), f'no answer within {timeout} s'
            return future.result()

        feedback = []
        goal = ArrangeObjectsAction.Goal(scene_json=json.dumps(_scene()),
                                         object_classes=['monitor', 'keyboard'], seed=2)
        handle = spin_until(client.send_goal_async(goal, feedback_callback=feedback.append))
        assert handle.accepted
        result = spin_until(handle.get_result_async()).result
        assert result.success, result.message
        assert len(result.placements) == 2
        sweeps = [f.feedback.sweep for f in feedback]
        total = feedback[-1].feedback.total_sweeps
        assert total == 12 and sweeps == list(range(1, total + 1))   # gibbs_sweeps:=12, no loss

        # A goal cancelled after its first feedback ends cancelled, between two sweeps.
        first = []
        many = ArrangeObjectsAction.Goal(scene_json=json.dumps(_scene()), seed=3,
                                         object_classes=['monitor', 'keyboard', 'mouse', 'book',
                                                         'pen', 'phone', 'desk_light', 'laptop'],
                                         counts=[1, 1, 1, 3, 2, 1, 1, 1])
        handle = spin_until(client.send_goal_async(many, feedback_callback=first.append))
        deadline = time.monotonic() + 60
        while not first and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
        spin_until(handle.cancel_goal_async())
        outcome = spin_until(handle.get_result_async())
        from action_msgs.msg import GoalStatus
        assert first, 'no feedback before the goal ended'
        assert outcome.status == GoalStatus.STATUS_CANCELED, outcome.result.message
        assert not outcome.result.success and 'cancelled after sweep' in outcome.result.message
        client.destroy()
        node.destroy_node()
    finally:
        rclpy.shutdown()
