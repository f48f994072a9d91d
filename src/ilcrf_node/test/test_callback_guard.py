"""An unexpected exception in a service callback or the parameter check is answered and the
node keeps serving.

The node runs in this process as its ``main`` runs it and is called over DDS (loopback) by
a client of its own context (``tests/service_testing.py``).
"""
import json
import sys
from pathlib import Path

import pytest

rclpy = pytest.importorskip('rclpy', reason='ROS 2 is not sourced')
node_module = pytest.importorskip('ilcrf_node.node', reason='scene_interfaces is not built/sourced')

from test_node_process import _scene  # noqa: E402

from perception_node.callback_guard import internal_error  # noqa: E402

sys.path.append(str(Path(__file__).resolve().parents[3] / 'tests'))
from service_testing import (INJECTED_PARAMETER_BUG, ErrorLog, injected_bug,  # noqa: E402
                             raise_once, serve)


def test_every_response_type_takes_the_internal_error_answer():
    import scene_interfaces.srv as srv
    from scene_interfaces.action import ArrangeObjects, ExecutePlacements
    from std_srvs.srv import Trigger
    types = [getattr(srv, n).Response for n in dir(srv) if hasattr(getattr(srv, n), 'Response')]
    assert len(types) == 11
    types += [Trigger.Response, ArrangeObjects.Result, ExecutePlacements.Result]
    for response_type in types:
        log = ErrorLog()
        try:
            raise RuntimeError('boom')
        except RuntimeError as exc:
            answer = internal_error(response_type, 'some_service', exc, log)
        assert type(answer) is response_type and answer.success is False
        assert answer.message.startswith('internal error in some_service: RuntimeError: boom; '
                                         'the node keeps serving')
        assert 'Traceback' in log.errors[0] and "RuntimeError('boom')" in log.errors[0]


@pytest.fixture
def served():
    with serve(node_module.IlcrfNode, 'gibbs_sweeps:=4') as served:
        yield served


def test_an_unexpected_error_is_answered_and_the_next_request_served(served, monkeypatch):
    from scene_interfaces.srv import ArrangeObjects
    request = ArrangeObjects.Request(scene_json=json.dumps(_scene()), object_classes=['monitor'],
                                     seed=1)
    good = served.call(ArrangeObjects, 'arrange_objects', request)
    assert good.success and len(good.placements) == 1, good.message
    monkeypatch.setattr(node_module, 'request_to_scene', raise_once(node_module.request_to_scene))
    bad = served.call(ArrangeObjects, 'arrange_objects', request)
    assert not bad.success and not bad.placements
    assert bad.message.startswith('internal error in arrange_objects: RuntimeError: injected bug')
    again = served.call(ArrangeObjects, 'arrange_objects', request)
    assert again.success, again.message
    assert again.placements[0].pose == good.placements[0].pose


def test_an_unexpected_error_aborts_an_action_goal_with_the_same_message(served, monkeypatch):
    from action_msgs.msg import GoalStatus
    from rclpy.action import ActionClient
    from scene_interfaces.action import ArrangeObjects as ArrangeObjectsAction
    monkeypatch.setattr(node_module, 'request_to_scene', raise_once(node_module.request_to_scene))
    action = ActionClient(served.caller, ArrangeObjectsAction, 'arrange_objects')
    assert action.wait_for_server(timeout_sec=20)
    goal = ArrangeObjectsAction.Goal(scene_json=json.dumps(_scene()), object_classes=['monitor'],
                                     seed=1)
    outcomes = []
    for _ in range(2):
        sent = action.send_goal_async(goal)
        served.executor.spin_until_future_complete(sent, timeout_sec=30)
        assert sent.done() and sent.result().accepted, 'goal not accepted within 30 s'
        result = sent.result().get_result_async()
        served.executor.spin_until_future_complete(result, timeout_sec=30)
        assert result.done(), 'no result within 30 s'
        outcomes.append(result.result())
    assert outcomes[0].status == GoalStatus.STATUS_ABORTED and not outcomes[0].result.success
    assert outcomes[0].result.message.startswith(
        'internal error in arrange_objects: RuntimeError: injected bug')
    assert outcomes[1].status == GoalStatus.STATUS_SUCCEEDED, outcomes[1].result.message
    action.destroy()


def test_an_unexpected_error_in_the_parameter_check_refuses_the_change(served, monkeypatch):
    real = node_module._check
    monkeypatch.setattr(node_module, '_check', injected_bug)
    refused = served.set_parameter('alpha_h', 2.5)
    assert not refused.successful
    assert refused.reason.startswith(INJECTED_PARAMETER_BUG), refused.reason
    assert served.node.get_parameter('alpha_h').value == 1.0
    monkeypatch.setattr(node_module, '_check', real)
    assert not served.set_parameter('alpha_h', -1.0).successful   # known bad: its own reason
    accepted = served.set_parameter('alpha_h', 2.5)
    assert accepted.successful, accepted.reason
    assert served.node.get_parameter('alpha_h').value == 2.5


def test_a_parameter_value_of_no_known_type_is_refused_not_fatal(served):
    """rclpy's own parameter services end the node on ParameterValue.type 99, unguarded."""
    from rcl_interfaces.msg import Parameter as ParameterMsg, ParameterValue
    from rcl_interfaces.srv import GetParameters, SetParameters, SetParametersAtomically
    from rclpy.parameter import Parameter
    bad = ParameterMsg(name='alpha_h', value=ParameterValue(type=99))
    good = Parameter('seed', value=7).to_parameter_msg()
    answer = served.call(SetParameters, '/ilcrf_node/set_parameters',
                         SetParameters.Request(parameters=[bad, good]))
    assert [r.successful for r in answer.results] == [False, True]
    assert answer.results[0].reason == (
        'alpha_h: value type 99 is no rcl_interfaces/ParameterType (0-9); not changed')
    late = Parameter('seed', value=9).to_parameter_msg()
    atomic = served.call(SetParametersAtomically, '/ilcrf_node/set_parameters_atomically',
                         SetParametersAtomically.Request(parameters=[late, bad]))
    assert not atomic.result.successful and 'value type 99' in atomic.result.reason
    values = served.call(GetParameters, '/ilcrf_node/get_parameters',
                         GetParameters.Request(names=['seed', 'alpha_h'])).values
    assert [values[0].integer_value, values[1].double_value] == [7, 1.0]   # 9 was not set
