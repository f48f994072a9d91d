"""ilcrf_node, placing_node and sim_bridge under calls at once and calls abandoned, over DDS.

Each node runs as its own process. Two clients calling one service at once get the answers
they get one after the other (the services serialise; no state of one request reaches the
other); a client process killed while its request or goal is served leaves the node serving
the next one with no thread more; fifteen requests (or goals) sent at once behind a long one
are all answered; a parameter change during a long request or goal leaves that one as it
started and holds for the next.
"""
from __future__ import annotations

import json
import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from graph_testing import WORKSPACE, wait_for

pytestmark = pytest.mark.integration

REPO = WORKSPACE.parent
ILCRF_TESTS = REPO / 'src' / 'ilcrf_node' / 'test'
GIBBS_SWEEPS = 12


def _start(name, log_dir, *parameters):
    exe = WORKSPACE / 'install' / name / 'lib' / name / name
    args = [str(exe), '--ros-args', *[a for p in parameters for a in ('-p', p)]]
    log = open(log_dir / f'{name}.log', 'wb')
    return subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                            start_new_session=True)


def _threads(proc):
    for line in Path(f'/proc/{proc.pid}/status').read_text().splitlines():
        if line.startswith('Threads:'):
            return int(line.split()[1])
    raise AssertionError(f'no Threads line for pid {proc.pid}')


@pytest.fixture(scope='module')
def nodes(installed_workspace, tmp_path_factory):
    """The three node processes, by name."""
    log_dir = tmp_path_factory.mktemp('concurrent')
    procs = {'ilcrf_node': _start('ilcrf_node', log_dir, f'gibbs_sweeps:={GIBBS_SWEEPS}'),
             'placing_node': _start('placing_node', log_dir, 'n_candidates:=100'),
             'sim_bridge': _start('sim_bridge', log_dir, 'rate_hz:=2.0', 'publish_images:=false',
                                  'textures:=false')}
    yield procs
    for proc in procs.values():
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
    for name, proc in procs.items():
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        assert proc.returncode == 0, (f'{name} ended with {proc.returncode}:\n'
                                      + (log_dir / f'{name}.log').read_text(errors='replace'))


@pytest.fixture(scope='module')
def client(nodes):
    """A client node in this process and its executor."""
    rclpy = pytest.importorskip('rclpy')
    from rclpy.executors import SingleThreadedExecutor
    rclpy.init()
    node = rclpy.create_node('concurrent_calls_test')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    yield node, executor
    executor.shutdown()
    node.destroy_node()
    rclpy.shutdown()


def _wait(executor, future, timeout=120.0):
    deadline = time.monotonic() + timeout
    while not future.done() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    assert future.done(), f'no answer within {timeout} s'
    return future.result()


def _clients(client, srv_type, name, n):
    """``n`` clients of one service, each of its own node (spun by the test's executor)."""
    import rclpy
    from rclpy.qos import QoSProfile
    node, executor = client
    clients = []
    for _ in range(n):   # names unique in the process (rosout warns of a second one)
        caller = rclpy.create_node(
            f"{name.strip('/').replace('/', '_')}_caller_{len(executor.get_nodes())}",
            context=node.context)
        executor.add_node(caller)
        # a queue of answers as deep as the services' queue of requests (see README)
        clients.append(caller.create_client(srv_type, name, qos_profile=QoSProfile(depth=32)))
    for c in clients:
        assert c.wait_for_service(timeout_sec=30.0), f'{name} never appeared'
    return clients


def _first_call(executor, client, request, timeout=120.0, resend_s=10.0):
    """A call right after discovery, sent again if its reply was lost to the discovery race."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        future = client.call_async(request)
        until = min(deadline, time.monotonic() + resend_s)
        while not future.done() and time.monotonic() < until:
            executor.spin_once(timeout_sec=0.05)
        if future.done():
            return future.result()
        client.remove_pending_request(future)
    raise AssertionError(f'no answer within {timeout} s')


def _send_goal(executor, action, goal, feedback=None, timeout=120.0, resend_s=10.0):
    """The goal's handle; a goal unanswered after ``resend_s`` is sent again (discovery race)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        future = action.send_goal_async(goal, feedback_callback=feedback)
        until = min(deadline, time.monotonic() + resend_s)
        while not future.done() and time.monotonic() < until:
            executor.spin_once(timeout_sec=0.05)
        if future.done():
            return future.result()
    raise AssertionError(f'no goal response within {timeout} s')


def _office():
    sys.path.insert(0, str(ILCRF_TESTS))
    from test_node_process import _scene
    return json.dumps(_scene())


def _placing_request(scale, z, object_class, check, repeat=1):
    """A single-object request: a box of 400 x ``repeat`` points on a 41 x 41 plane at ``z``."""
    from placing_node.conversion import points_to_cloud
    from scene_interfaces.msg import PlacingItem
    from scene_interfaces.srv import PlanPlacements
    g = np.arange(-0.2, 0.2001, 0.01)
    xx, yy = np.meshgrid(g, g)
    area = np.column_stack([xx.ravel(), yy.ravel(), z + 0.001 * np.sin(9 * xx.ravel())])
    rng = np.random.default_rng(2)
    n = 400 * repeat
    box = rng.uniform(-1, 1, (n, 3))
    box[np.arange(n), rng.integers(0, 3, n)] = rng.choice([-1.0, 1.0], n)
    request = PlanPlacements.Request(top_k=3, check_stability=check)
    request.header.frame_id = 'placing_area'
    request.objects = [PlacingItem(id='o', item_class=object_class,
                                   cloud=points_to_cloud(box * (0.04, 0.03, 0.02) * scale))]
    request.areas = [PlacingItem(id='a', item_class='flat', cloud=points_to_cloud(area))]
    return request


def _poses(answer):
    return [(p.object_class, p.pose, p.score) for p in answer.placements]


def test_two_callers_at_once_each_get_their_own_answer(client, nodes):
    from rclpy.action import ActionClient
    from scene_interfaces.action import ArrangeObjects as ArrangeAction
    from scene_interfaces.srv import ArrangeObjects, GenerateScene, PlanPlacements, RemoveObject
    node, executor = client
    # ilcrf_node: two service callers and a goal at once (one sampler, taken in turn)
    scene = _office()
    first = ArrangeObjects.Request(scene_json=scene, object_classes=['monitor', 'keyboard'], seed=1)
    second = ArrangeObjects.Request(scene_json=scene, object_classes=['book'], counts=[3], seed=2)
    callers = _clients(client, ArrangeObjects, 'arrange_objects', 2)
    alone = [_first_call(executor, c, r) for c, r in zip(callers, (first, second))]
    assert all(a.success for a in alone), [a.message for a in alone]
    action = ActionClient(node, ArrangeAction, 'arrange_objects')
    assert action.wait_for_server(timeout_sec=30.0)
    goal = ArrangeAction.Goal(scene_json=scene, object_classes=['book'], counts=[3], seed=2)
    _wait(executor, _send_goal(executor, action, goal).get_result_async())   # after discovery
    sent = action.send_goal_async(goal)
    futures = [c.call_async(r) for c, r in zip(callers, (first, second))]
    answers = [_wait(executor, f) for f in futures]
    result = _wait(executor, _wait(executor, sent).get_result_async()).result
    assert [_poses(a) for a in answers] == [_poses(a) for a in alone]
    assert _poses(result) == _poses(alone[1]) and result.humans == alone[1].humans
    assert [a.humans for a in answers] == [a.humans for a in alone]

    # placing_node: two callers with different clouds, one with the stability check
    requests = (_placing_request(1.0, 0.7, 'mug', True), _placing_request(1.5, 0.3, 'plate', False))
    callers = _clients(client, PlanPlacements, 'plan_placements', 2)
    alone = [_first_call(executor, c, r) for c, r in zip(callers, requests)]
    assert all(a.success for a in alone), [a.message for a in alone]
    futures = [c.call_async(r) for c, r in zip(callers, requests)]
    answers = [_wait(executor, f) for f in futures]
    assert [(_poses(a), a.message) for a in answers] == [(_poses(a), a.message) for a in alone]

    # sim_bridge: two rooms generated at once; an edit goes to the scene current when it is
    # served, and its answer names that scene
    rooms = (GenerateScene.Request(room_type='office', seed=1),
             GenerateScene.Request(room_type='kitchen', seed=2))
    callers = _clients(client, GenerateScene, 'generate_scene', 2)
    alone = [_first_call(executor, c, r) for c, r in zip(callers, rooms)]
    assert all(a.success for a in alone), [a.message for a in alone]
    futures = [c.call_async(r) for c, r in zip(callers, rooms)]
    answers = [_wait(executor, f) for f in futures]
    assert [(a.scene_id, a.scene_json) for a in answers] == \
        [(a.scene_id, a.scene_json) for a in alone]
    office_object = json.loads(alone[0].scene_json)['objects'][0]['id']
    remover, = _clients(client, RemoveObject, 'remove_object', 1)
    assert _first_call(executor, callers[0], rooms[0]).scene_id == 'office_seed1_arr0'
    kitchen = callers[1].call_async(rooms[1])
    removed = remover.call_async(RemoveObject.Request(object_id=office_object))
    kitchen, removed = _wait(executor, kitchen), _wait(executor, removed)
    assert kitchen.success
    # served in either order (two callers); the answer says which scene it was applied to
    if removed.scene_id == 'kitchen_seed2_arr0':
        assert not removed.success and 'kitchen_seed2_arr0' in removed.message
    else:
        assert removed.success and removed.scene_id == 'office_seed1_arr0', removed.message
    assert all(p.poll() is None for p in nodes.values())


def dying_request(kind):
    """(service type, name, request) of a long request of a client that will be killed."""
    from scene_interfaces.srv import ArrangeObjects, GenerateScene, PlanPlacements
    if kind == 'arrange_objects':
        return ArrangeObjects, 'arrange_objects', ArrangeObjects.Request(
            scene_json=_office(), object_classes=['book'], counts=[60], seed=4)
    if kind == 'plan_placements':   # 20,000 object points: each candidate moves them all
        return PlanPlacements, 'plan_placements', _placing_request(1.0, 0.7, 'mug', True, 50)
    return GenerateScene, 'generate_scene', GenerateScene.Request(room_type='living_room', seed=3)


_DYING_CLIENT = f'''
import sys, time
sys.path.insert(0, {str(Path(__file__).resolve().parent)!r})
import rclpy
import test_concurrent_calls as t
rclpy.init()
node = rclpy.create_node('dying_client')
kind = sys.argv[1]
if kind == 'goal':
    from rclpy.action import ActionClient
    from scene_interfaces.action import ArrangeObjects
    client = ActionClient(node, ArrangeObjects, 'arrange_objects')
    assert client.wait_for_server(timeout_sec=30.0)
    time.sleep(0.5)
    feedback = []
    goal = ArrangeObjects.Goal(scene_json=t._office(), seed=4, object_classes=['book'],
                               counts=[60])
    while not feedback:   # sent again if its response was lost to the discovery race
        sent = client.send_goal_async(goal, feedback_callback=feedback.append)
        until = time.monotonic() + 10.0
        while not feedback and time.monotonic() < until:
            rclpy.spin_once(node, timeout_sec=0.05)
    sent.result().get_result_async()
else:
    srv_type, name, request = t.dying_request(kind)
    client = node.create_client(srv_type, name)
    assert client.wait_for_service(timeout_sec=30.0)
    time.sleep(0.5)
    client.call_async(request)
print('waiting', flush=True)
rclpy.spin(node)
'''


def _kill_mid_call(kind, after_s):
    """Start a client process, let it send ``kind`` and wait ``after_s`` s, then SIGKILL it."""
    proc = subprocess.Popen([sys.executable, '-c', _DYING_CLIENT, kind], stdout=subprocess.PIPE,
                            text=True, start_new_session=True)
    try:
        ready, _, _ = select.select([proc.stdout], [], [], 60.0)
        assert ready and proc.stdout.readline().strip() == 'waiting', 'the client sent nothing'
        time.sleep(after_s)
    finally:
        proc.kill()
        proc.wait()


@pytest.mark.parametrize('node_name, kind, after_s', [
    ('ilcrf_node', 'arrange_objects', 1.5), ('ilcrf_node', 'goal', 0.5),
    ('placing_node', 'plan_placements', 0.5), ('sim_bridge', 'generate_scene', 0.05)])
def test_a_client_killed_mid_call_leaves_the_node_serving_with_no_thread_more(
        client, nodes, node_name, kind, after_s):
    from scene_interfaces.srv import ArrangeObjects, GenerateScene, PlanPlacements
    node, executor = client
    srv_type, name, request = {
        'ilcrf_node': (ArrangeObjects, 'arrange_objects', ArrangeObjects.Request(
            scene_json=_office(), object_classes=['monitor'], seed=7)),
        'placing_node': (PlanPlacements, 'plan_placements',
                         _placing_request(1.0, 0.7, 'mug', True)),
        'sim_bridge': (GenerateScene, 'generate_scene',
                       GenerateScene.Request(room_type='bedroom', seed=5))}[node_name]
    caller, = _clients(client, srv_type, name, 1)
    expected = _first_call(executor, caller, request)
    assert expected.success, expected.message
    proc = nodes[node_name]
    counts = []
    for _ in range(3):
        _kill_mid_call(kind, after_s)
        answer = _wait(executor, caller.call_async(request))
        assert answer.success and answer.message == expected.message
        if hasattr(answer, 'placements'):
            assert _poses(answer) == _poses(expected)
        counts.append(_threads(proc))
    print(f'{node_name} threads after each call killed mid-{kind}: {counts}')
    # the first abandoned call may start an executor thread more (a pool grows on demand up
    # to its size); later ones must not
    assert counts[1:] == counts[:1] * 2, counts
    assert proc.poll() is None


def _setter(client, node_name):
    """``set(**values)``: set parameters of ``node_name`` as ``ros2 param set`` does."""
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter
    setter, = _clients(client, SetParameters, f'/{node_name}/set_parameters', 1)

    def set_(**values):
        answer = _first_call(client[1], setter, SetParameters.Request(parameters=[
            Parameter(k, value=v).to_parameter_msg() for k, v in values.items()]))
        assert all(r.successful for r in answer.results), [r.reason for r in answer.results]
    return set_


def test_a_parameter_change_during_a_goal_or_request_holds_from_the_next(client, nodes):
    from rclpy.action import ActionClient
    from scene_interfaces.action import ArrangeObjects as ArrangeAction
    from scene_interfaces.srv import PlanPlacements
    node, executor = client
    action = ActionClient(node, ArrangeAction, 'arrange_objects')
    assert action.wait_for_server(timeout_sec=30.0)
    scene = _office()

    def run_goal(goal, during=None):
        feedback = []
        handle = _send_goal(executor, action, goal, feedback.append)
        assert handle.accepted
        while not feedback:
            executor.spin_once(timeout_sec=0.05)
        if during:
            during()
        result = _wait(executor, handle.get_result_async()).result
        assert result.success, result.message
        wait_for(lambda: executor.spin_once(timeout_sec=0.05) or
                 feedback[-1].feedback.sweep == feedback[-1].feedback.total_sweeps, 2.0)
        return {f.feedback.total_sweeps for f in feedback}

    long = ArrangeAction.Goal(scene_json=scene, object_classes=['book'], counts=[40], seed=4)
    set_ilcrf = _setter(client, 'ilcrf_node')
    try:
        assert run_goal(long, lambda: set_ilcrf(gibbs_sweeps=20, alpha_h=2.0)) == {GIBBS_SWEEPS}
        assert run_goal(ArrangeAction.Goal(scene_json=scene, object_classes=['monitor'])) == {20}
    finally:
        set_ilcrf(gibbs_sweeps=GIBBS_SWEEPS, alpha_h=1.0)

    request = _placing_request(1.0, 0.7, 'mug', True, 50)
    caller, = _clients(client, PlanPlacements, 'plan_placements', 1)
    set_placing = _setter(client, 'placing_node')
    _first_call(executor, caller, request)   # after discovery: the next one is timed
    # the change is answered by the parameter services' thread, which shares the GIL with the
    # request's: on a loaded machine its answer came after the request had ended (1 run in 6),
    # and the test proved nothing; it is then made again during a longer request
    try:
        for n_candidates in (100, 300, 900):
            set_placing(n_candidates=n_candidates, top_k=5)
            started = time.monotonic()
            alone = _wait(executor, caller.call_async(request))
            alone_s = time.monotonic() - started
            print(f'plan_placements of {n_candidates} candidates alone: {alone_s:.2f} s')
            running = caller.call_async(request)
            # the change must come once the request runs (a change taken before it would hold
            # for it): a third of the way through it
            wait_for(lambda: executor.spin_once(timeout_sec=0.05), alone_s / 3)
            set_placing(n_candidates=30, top_k=1)
            changed_during = not running.done()
            during = _wait(executor, running)
            if changed_during:
                break
        after = _wait(executor, caller.call_async(request))
    finally:
        set_placing(n_candidates=100, top_k=5)
    assert changed_during, 'each request ended before the change was made: make them longer'
    assert (_poses(during), during.message) == (_poses(alone), alone.message)
    assert 'of 30 simulated' in after.message, after.message
    assert 'of 30 simulated' not in during.message, during.message



@pytest.mark.parametrize('node_name', ['ilcrf_node', 'placing_node', 'sim_bridge'])
def test_fifteen_requests_behind_a_long_one_are_all_answered(client, nodes, node_name):
    # a service serves one at a time; its requests wait in its DDS queue, which kept rclpy's
    # default 10: the oldest of 15 waiting ones were dropped unanswered
    from scene_interfaces.srv import ArrangeObjects, GenerateScene, PlanPlacements
    node, executor = client
    srv_type, name, long, short = {
        'ilcrf_node': (ArrangeObjects, 'arrange_objects',
                       ArrangeObjects.Request(scene_json=_office(), object_classes=['book'],
                                              counts=[40], seed=4),
                       ArrangeObjects.Request(scene_json=_office(), object_classes=['monitor'],
                                              seed=3)),
        'placing_node': (PlanPlacements, 'plan_placements',
                         _placing_request(1.0, 0.7, 'mug', True, 50),
                         _placing_request(1.0, 0.7, 'mug', False)),
        'sim_bridge': (GenerateScene, 'generate_scene',
                       GenerateScene.Request(room_type='living_room', seed=3),
                       GenerateScene.Request(room_type='bedroom', seed=5))}[node_name]
    first, second = _clients(client, srv_type, name, 2)
    alone = _first_call(executor, second, short)
    _first_call(executor, first, short)   # after discovery
    running = first.call_async(long)
    futures = [second.call_async(short) for _ in range(15)]
    answers = [_wait(executor, f) for f in futures]
    assert _wait(executor, running).success
    assert all(a.success and a.message == alone.message for a in answers)
    assert nodes[node_name].poll() is None


def test_fifteen_goals_at_once_are_all_answered(client, nodes):
    # the action's goal service kept rclpy's default queue of 10: 3 of 15 goals sent at once
    # got no response (neither accepted nor rejected)
    from action_msgs.msg import GoalStatus
    from rclpy.action import ActionClient
    from scene_interfaces.action import ArrangeObjects as ArrangeAction

    from ilcrf_node.node import MAX_ACTIVE_GOALS, SERVICE_QUEUE
    node, executor = client
    # the client's own queue of goal responses must hold 15 as well (11 rejections come at once)
    action = ActionClient(node, ArrangeAction, 'arrange_objects',
                          goal_service_qos_profile=SERVICE_QUEUE)
    assert action.wait_for_server(timeout_sec=30.0)
    goal = ArrangeAction.Goal(scene_json=_office(), object_classes=['book'], counts=[20], seed=6)
    _wait(executor, _send_goal(executor, action, goal).get_result_async())   # after discovery
    handles = [_wait(executor, f, 30.0) for f in [action.send_goal_async(goal) for _ in range(15)]]
    accepted = [h for h in handles if h.accepted]
    assert MAX_ACTIVE_GOALS <= len(accepted) < len(handles)
    for handle in accepted:
        assert _wait(executor, handle.get_result_async()).status == GoalStatus.STATUS_SUCCEEDED
