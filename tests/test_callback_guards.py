"""Every service, subscription, timer and parameter callback of every node is wrapped by
perception_node's callback_guard.py, and so are rclpy's own set_parameters services; no other
package holds a copy of that module; and the
wrappers answer, drop and throttle as they say (without ROS: a fake logger and clock)."""
from __future__ import annotations

import ast
import importlib.util
from pathlib import Path

import pytest
from service_testing import ErrorLog, injected_bug

SRC = Path(__file__).resolve().parents[1] / 'src'
NODES = ('ilcrf_node', 'perception_node', 'placing_node', 'anticipation_node', 'sim_bridge')
# Node method -> (position of the callback argument, its keyword, the wrapper it must go through)
WRAPPED = {'create_service': (2, 'callback', 'guarded'),
           'create_subscription': (2, 'callback', 'guarded_callback'),
           'create_timer': (1, 'callback', 'guarded_callback'),
           'add_on_set_parameters_callback': (0, 'callback', 'guarded_parameters')}


def _guard_module():
    path = SRC / 'perception_node' / 'perception_node' / 'callback_guard.py'
    spec = importlib.util.spec_from_file_location('callback_guard_under_test', path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_node_imports_the_one_callback_guard():
    copies = sorted(str(p.relative_to(SRC)) for p in SRC.glob('*/*/callback_guard.py'))
    assert copies == ['perception_node/perception_node/callback_guard.py'], copies
    for pkg in NODES:
        tree = ast.parse((SRC / pkg / pkg / 'node.py').read_text())
        modules = {(n.module, n.level) for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        own = ('callback_guard', 1) if pkg == 'perception_node' else None
        assert ('perception_node.callback_guard', 0) in modules or own in modules, f'{pkg}/node.py'
        if pkg != 'perception_node':
            package_xml = (SRC / pkg / 'package.xml').read_text()
            assert '<exec_depend>perception_node</exec_depend>' in package_xml, pkg


def _callback_argument(call, position, keyword):
    if len(call.args) > position:
        return call.args[position]
    return next((k.value for k in call.keywords if k.arg == keyword), None)


def test_every_callback_of_every_node_is_wrapped():
    seen = {method: 0 for method in WRAPPED}
    for pkg in NODES:
        tree = ast.parse((SRC / pkg / pkg / 'node.py').read_text())
        calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call)
                 and isinstance(n.func, ast.Attribute) and n.func.attr in WRAPPED]
        assert any(c.func.attr == 'create_service' for c in calls), pkg
        assert any(c.func.attr == 'add_on_set_parameters_callback' for c in calls), pkg
        for call in calls:
            position, keyword, wrapper = WRAPPED[call.func.attr]
            callback = _callback_argument(call, position, keyword)
            assert (isinstance(callback, ast.Call) and isinstance(callback.func, ast.Name)
                    and callback.func.id == wrapper), \
                f'{pkg}/node.py line {call.lineno}: {call.func.attr} without {wrapper}(...)'
            seen[call.func.attr] += 1
        guards = [n for n in ast.walk(tree) if isinstance(n, ast.Call)
                  and isinstance(n.func, ast.Name) and n.func.id == 'guard_parameter_services']
        assert len(guards) == 1 and isinstance(guards[0].args[0], ast.Name) \
            and guards[0].args[0].id == 'self', f'{pkg}/node.py: no guard_parameter_services(self)'
    # at least the calls of today (sim_bridge creates its 7 services in one loop): the walk
    # above did find them
    assert all(seen[m] >= n for m, n in {'create_service': 6, 'create_subscription': 4,
                                         'create_timer': 2,
                                         'add_on_set_parameters_callback': 5}.items()), seen


class _Result:
    def __init__(self, successful=True, reason=''):
        self.successful, self.reason = successful, reason


class _Param:
    def __init__(self, name):
        self.name = name


def test_a_raising_topic_callback_drops_the_message_and_logs_throttled():
    guard = _guard_module()
    now = [100.0]
    seen = []

    def on_msg(msg):
        if msg == 'bad':
            raise ValueError(f'cannot read {msg}')
        seen.append(msg)
        return 'done'

    log = ErrorLog()
    run = guard.guarded_callback(on_msg, log, 'camera/pose', every_s=5.0, clock=lambda: now[0])
    assert run('good') == 'done' and seen == ['good']
    assert run('bad') is None and len(log.errors) == 1
    assert log.errors[0].startswith('unexpected error in camera/pose, dropped:\nTraceback')
    assert "ValueError: cannot read bad" in log.errors[0]
    for _ in range(3):              # within 5 s: counted, not logged
        now[0] += 1.0
        assert run('bad') is None
    assert len(log.errors) == 1 and run('good') == 'done' and seen == ['good', 'good']
    now[0] += 2.5                   # 5.5 s after the first report
    run('bad')
    assert len(log.errors) == 2
    assert log.errors[1].startswith('unexpected error in camera/pose, dropped (3 more since the '
                                    'last report):\nTraceback')


def test_each_topic_callback_has_its_own_throttle():
    guard = _guard_module()
    log = ErrorLog()
    frames = guard.guarded_callback(injected_bug, log, 'skeleton_frames', clock=lambda: 0.0)
    timer = guard.guarded_callback(injected_bug, log, 'anticipation timer', clock=lambda: 0.0)
    frames('msg'), frames('msg'), timer()
    assert [e.split(',')[0] for e in log.errors] == ['unexpected error in skeleton_frames',
                                                     'unexpected error in anticipation timer']


def test_the_wrapped_callback_keeps_the_signature_rclpy_reads():
    import inspect
    guard = _guard_module()

    class Node:
        def on_msg(self, msg):
            pass

        def on_msg_info(self, msg, info):
            pass
    node = Node()
    inspect.signature(guard.guarded_callback(node.on_msg, ErrorLog(), 't')).bind(object())
    with pytest.raises(TypeError):   # so rclpy still tells the two kinds of callback apart
        inspect.signature(guard.guarded_callback(node.on_msg_info, ErrorLog(), 't')).bind(object())


def test_keyboard_interrupt_still_ends_the_node():
    guard = _guard_module()

    def interrupted(*_):
        raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        guard.guarded_callback(interrupted, ErrorLog(), 't')('msg')
    with pytest.raises(KeyboardInterrupt):
        guard.guarded_parameters(interrupted, ErrorLog(), _Result)([_Param('x')])


def test_a_raising_parameter_callback_refuses_the_change_with_the_reason():
    guard = _guard_module()
    log = ErrorLog()

    def check(parameters):
        if parameters[0].name == 'bad':
            raise KeyError('bad')
        return _Result(successful=True)
    wrapped = guard.guarded_parameters(check, log, _Result)
    assert wrapped([_Param('rate_hz')]).successful and not log.errors
    refused = wrapped([_Param('bad'), _Param('seed')])
    assert refused.successful is False
    assert refused.reason.startswith("internal error in set_parameters: KeyError: 'bad'; no "
                                     "parameter was changed")
    assert log.errors[0].startswith('unexpected error in set_parameters (bad, seed):\nTraceback')
