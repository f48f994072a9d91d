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


@pytest.fixture()
def action_client(node_process):
    """A node and an ArrangeObjects action client matched with the node's server."""
    from rclpy.action import ActionClient
    from scene_interfaces.action import ArrangeObjects as ArrangeObjectsAction

    rclpy.init()
    try:
        node = rclpy.create_node('ilcrf_action_client')
        client = ActionClient(node, ArrangeObjectsAction, 'arrange_objects')
        assert client.wait_for_server(timeout_sec=30), 'the arrange_objects action never appeared'
        yield node, client
        client.destroy()
        node.destroy_node()
    finally:
        rclpy.shutdown()


def _spin_until(node, future, timeout=60):
    deadline = time.monotonic() + timeout
    while not future.done() and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    assert future.done(), f'no answer within {timeout} s'
    return future.result()


def _send_goal(node, client, goal, timeout=60, resend_s=10):
    """The goal's handle and its feedback, received in a list of its own.

    A goal unanswered after ``resend_s`` is sent again: the first response can be
    lost to the discovery race (the server sees the client before the client's reader
    is matched). A lost goal may still run, so each send has its own feedback list.
    """
    deadline = time.monotonic() + timeout
    while True:
        received = []
        future = client.send_goal_async(goal, feedback_callback=received.append)
        until = min(deadline, time.monotonic() + resend_s)
        while not future.done() and time.monotonic() < until:
            rclpy.spin_once(node, timeout_sec=0.1)
        if future.done() or time.monotonic() >= deadline:
            break
    assert future.done(), f'no goal response within {timeout} s'
    return future.result(), received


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
        from scene_interfaces.msg import LabeledScene, Segment, SegmentArray, SegmentLabel
        scene = json.dumps(_scene())

        def edited(edit):
            data = _scene()
            edit(data)
            return json.dumps(data)

        def segments(label='tableTop', w=1.0):
            seg = Segment(id=1)
            seg.bbox_pose.position.x, seg.bbox_pose.position.y = 2.0, 2.0
            seg.bbox_pose.position.z, seg.bbox_pose.orientation.w = 0.4, w
            seg.bbox_size.x, seg.bbox_size.y, seg.bbox_size.z = 1.0, 0.6, 0.05
            return dict(scene_segments=SegmentArray(segments=[seg]), scene_labels=LabeledScene(
                labels=[SegmentLabel(segment_id=1, label=label)]))
        cases = [
            (dict(scene_json=scene, object_classes=['vase']), "unknown object type(s) ['vase']"),
            (dict(object_classes=['monitor']), 'exactly one of scene_json'),
            (dict(scene_json=scene), 'nothing to place'),
            (dict(scene_json=edited(lambda d: d.update(furniture=[])), object_classes=['monitor']),
             'empty room'),
            (dict(scene_json=edited(lambda d: d.pop('furniture')), object_classes=['monitor']),
             "missing field 'furniture'"),
            (dict(scene_json=edited(lambda d: d['furniture'][0].update(
                position=[float('nan'), 3.4, 0.0])), object_classes=['monitor']), 'finite'),
            (dict(scene_json=edited(lambda d: d['room'].update(
                outline=[[0, 0], [1e5, 0], [1e5, 1e5], [0, 1e5]])), object_classes=['monitor']),
             'more than the 20 m across'),
            (dict(scene_json='[' * 100_000, object_classes=['monitor']), 'nested deeper'),
            (dict(scene_json=scene, object_classes=['monitor'], counts=[4_000_000_000]),
             '4000000000 object instances'),
            (dict(scene_json=scene, object_classes=['monitor'] * 300), '300 object instances'),
            (dict(scene_json=scene, object_classes=['monitor'], seed=-5), 'seed: expected >= 0'),
            (dict(object_classes=['monitor'], **segments(label='spaceship')),
             "unknown label(s) ['spaceship']"),
            (dict(object_classes=['monitor'], **segments(w=0.0)), 'finite non-zero quaternion'),
        ]
        for request, words in cases:
            bad = call(**request)
            assert not bad.success and words in bad.message, bad.message
            # the node goes on: the good request gets the same answer as the first time
            again = call(scene_json=scene, object_classes=['monitor'], seed=1)
            assert again.success, again.message
            assert again.placements[0].pose == ok.placements[0].pose
        on_segments = call(object_classes=['monitor'], **segments())
        assert on_segments.success and on_segments.placements, on_segments.message
        from scene_interfaces.msg import PlacingItem
        with_clouds = call(scene_json=scene, object_classes=['monitor'], seed=1,
                           object_clouds=[PlacingItem(id='monitor_0', item_class='monitor')])
        assert with_clouds.success and 'object_clouds are not used' in with_clouds.message

        from scene_interfaces.srv import LabelScene
        label_client = node.create_client(LabelScene, 'label_scene')
        assert label_client.wait_for_service(timeout_sec=30)
        future = label_client.call_async(LabelScene.Request())
        deadline = time.monotonic() + 30
        while not future.done() and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.1)
        labelled = future.result()
        assert not labelled.success and 'not implemented' in labelled.message
        assert node_process.poll() is None, 'the node died'
        node.destroy_node()
    finally:
        rclpy.shutdown()


@pytest.mark.integration
def test_arrange_objects_action_gives_feedback_every_sweep_and_cancels(action_client):
    from scene_interfaces.action import ArrangeObjects as ArrangeObjectsAction

    node, client = action_client

    def spin_until(future, timeout=60):
        return _spin_until(node, future, timeout)

    def send_goal(goal):
        return _send_goal(node, client, goal)

    goal = ArrangeObjectsAction.Goal(scene_json=json.dumps(_scene()),
                                     object_classes=['monitor', 'keyboard'], seed=2)
    handle, feedback = send_goal(goal)
    assert handle.accepted
    result = spin_until(handle.get_result_async()).result
    assert result.success, result.message
    assert len(result.placements) == 2
    # Feedback that follows the result closely may arrive after it: listen a little longer.
    deadline = time.monotonic() + 2.0
    while len(feedback) < 12 and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    sweeps = [f.feedback.sweep for f in feedback]
    assert {f.feedback.total_sweeps for f in feedback} == {12}    # gibbs_sweeps:=12
    # One message a sweep, in order. The feedback topic is reliable with a history of 10
    # (rclpy's default): on a loaded machine a sample the writer's history dropped before
    # it was acknowledged is lost (seen once in ~30 runs), so a gap is allowed, not disorder.
    assert sweeps == sorted(set(sweeps)) and set(sweeps) <= set(range(1, 13)), sweeps
    assert len(sweeps) >= 9 and sweeps[-1] == 12, sweeps

    # A bad goal is aborted with the reason.
    from action_msgs.msg import GoalStatus
    handle, _ = send_goal(ArrangeObjectsAction.Goal(
        scene_json=json.dumps(_scene()), object_classes=['monitor'], counts=[1000]))
    outcome = spin_until(handle.get_result_async())
    assert outcome.status == GoalStatus.STATUS_ABORTED
    assert not outcome.result.success and '1000 object instances' in outcome.result.message

    # A goal cancelled after its first feedback ends cancelled, between two sweeps.
    many = ArrangeObjectsAction.Goal(scene_json=json.dumps(_scene()), seed=3,
                                     object_classes=['monitor', 'keyboard', 'mouse', 'book',
                                                     'pen', 'phone', 'desk_light', 'laptop'],
                                     counts=[1, 1, 1, 3, 2, 1, 1, 1])
    handle, first = send_goal(many)
    deadline = time.monotonic() + 60
    while not first and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    spin_until(handle.cancel_goal_async())
    outcome = spin_until(handle.get_result_async())
    from action_msgs.msg import GoalStatus
    assert first, 'no feedback before the goal ended'
    assert outcome.status == GoalStatus.STATUS_CANCELED, outcome.result.message
    assert not outcome.result.success and 'cancelled after sweep' in outcome.result.message


@pytest.mark.integration
def test_goals_at_once_leave_cancel_and_parameters_served(node_process, action_client):
    # Two executor threads: a running goal and one waiting for the sampler held both, so
    # a cancel (and every parameter request) waited until the running goal had ended.
    from action_msgs.msg import GoalStatus
    from rcl_interfaces.srv import GetParameters
    from scene_interfaces.action import ArrangeObjects as ArrangeObjectsAction

    from ilcrf_node.node import MAX_ACTIVE_GOALS

    node, client = action_client
    scene = json.dumps(_scene())
    long = ArrangeObjectsAction.Goal(scene_json=scene, object_classes=['book'], counts=[150],
                                     seed=4)
    short = ArrangeObjectsAction.Goal(scene_json=scene, object_classes=['monitor'], seed=5)
    running, feedback = _send_goal(node, client, long)
    deadline = time.monotonic() + 60
    while not feedback and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    assert feedback, 'no feedback from the running goal'   # it holds the sampler now
    waiting = [_send_goal(node, client, short)[0] for _ in range(MAX_ACTIVE_GOALS - 1)]
    assert running.accepted and all(h.accepted for h in waiting)
    refused, _ = _send_goal(node, client, short)
    assert not refused.accepted
    params = node.create_client(GetParameters, 'ilcrf_node/get_parameters')
    assert params.wait_for_service(timeout_sec=30)
    answer = _spin_until(node, params.call_async(GetParameters.Request(names=['seed'])))
    assert answer.values[0].integer_value == 0
    _spin_until(node, waiting[0].cancel_goal_async())
    _spin_until(node, running.cancel_goal_async())
    outcome = _spin_until(node, running.get_result_async())
    assert outcome.status == GoalStatus.STATUS_CANCELED, outcome.result.message
    outcome = _spin_until(node, waiting[0].get_result_async())
    assert outcome.status == GoalStatus.STATUS_CANCELED, outcome.result.message
    assert 'before it started' in outcome.result.message
    for handle in waiting[1:]:
        outcome = _spin_until(node, handle.get_result_async())
        assert outcome.status == GoalStatus.STATUS_SUCCEEDED, outcome.result.message
    assert node_process.poll() is None, 'the node died'
