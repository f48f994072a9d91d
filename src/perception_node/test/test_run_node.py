"""run_node, the main of every node: refused start-up parameters end the process with one
line and exit code 2; a bug keeps its traceback; Ctrl-C and SIGTERM stop the node cleanly,
letting a running callback finish; a second signal ends the process at once.

Each case runs in a process of its own, as a console script would.
"""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

pytest.importorskip('rclpy', reason='ROS 2 is not importable: source ros2_ws/env.sh')

PROGRAM = '''
import os
import signal
import threading
import time

import rclpy
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup, ReentrantCallbackGroup
from rclpy.node import Node
from std_msgs.msg import String
from perception_node.run_node import run_node


class Refusing(Node):
    def __init__(self):
        raise ValueError('top_k: expected int >= 1, got 0')


class Buggy(Node):
    def __init__(self):
        raise RuntimeError('a bug')


class Interrupted(Node):
    def __init__(self):
        super().__init__('interrupted_node')
        self._timer = self.create_timer(0.01, self.announce)

    def announce(self):
        self._timer.cancel()
        print('spinning', flush=True)

    def destroy_node(self):
        print('destroyed', flush=True)
        super().destroy_node()


class Working(Interrupted):
    """A callback that is still working when the stop signal comes, then publishes."""
    def __init__(self):
        super().__init__()
        self._publisher = self.create_publisher(String, 'run_node_test', 10)

    def announce(self):
        self._timer.cancel()
        print('spinning', flush=True)
        time.sleep(1.5)
        self._publisher.publish(String(data='finished'))
        print('published', flush=True)


class Acting(Interrupted):
    """An action goal that is still executing when the stop signal comes."""
    def __init__(self):
        super().__init__()
        from rclpy.action import ActionServer
        from scene_interfaces.action import ArrangeObjects
        self._result = ArrangeObjects.Result
        self._action = ActionServer(self, ArrangeObjects, 'run_node_test_action', self.execute)

    def execute(self, goal):
        print('executing', flush=True)
        time.sleep(3.0)
        goal.succeed()
        return self._result(success=True, message='finished')


class Told(Working):
    """Has on_stop_requested: told at the stop, while its callback still works."""
    def on_stop_requested(self):
        print('told', flush=True)


class ToldBadly(Working):
    def on_stop_requested(self):
        raise RuntimeError('a bug in the hook')


class Exclusive(Node):
    """Two timers of one callback group; prints how many of their callbacks ran at once."""
    group = MutuallyExclusiveCallbackGroup

    def __init__(self):
        super().__init__('group_node')
        self._lock, self._active, self._peak, self._done = threading.Lock(), 0, 0, 0
        group = self.group()
        self._timers = [self.create_timer(0.01, self.tick, callback_group=group)
                        for _ in range(2)]

    def tick(self):
        with self._lock:
            self._active += 1
            self._peak = max(self._peak, self._active)
        time.sleep(0.03)
        with self._lock:
            self._active -= 1
            self._done += 1
            if self._done == 20:
                print(f'at once: {{self._peak}}', flush=True)
                os.kill(os.getpid(), signal.SIGINT)


class Reentrant(Exclusive):
    group = ReentrantCallbackGroup


class Failing(Node):
    """A timer callback that raises (no callback_guard): the executor re-raises it."""
    def __init__(self):
        super().__init__('failing_node')
        self._timer = self.create_timer(0.05, self.fail)

    def fail(self):
        raise RuntimeError('a callback bug')


class External(Interrupted):
    """Shuts the context down from a callback (``rclpy.shutdown()``)."""
    def announce(self):
        self._timer.cancel()
        rclpy.shutdown()


class SignalledLate(Failing):
    """Fails, and a signal comes once the node (with the stop's guard condition) is gone."""
    def destroy_node(self):
        super().destroy_node()
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.5)


run_node({case}, '{name}', args=['prog', '--ros-args', '--log-level', '{level}'])
print('after: ok' if not rclpy.ok() else 'after: still initialised', flush=True)
'''


ACTION_CLIENT = '''
import time

import rclpy
from rclpy.action import ActionClient
from scene_interfaces.action import ArrangeObjects

rclpy.init()
node = rclpy.create_node('run_node_test_client')
client = ActionClient(node, ArrangeObjects, 'run_node_test_action')
assert client.wait_for_server(timeout_sec=30.0)
for _ in range(3):   # sent again if its response was lost to the discovery race
    sent = client.send_goal_async(ArrangeObjects.Goal())
    rclpy.spin_until_future_complete(node, sent, timeout_sec=10.0)
    if sent.done():
        break
result = sent.result().get_result_async()
print('requested', flush=True)
rclpy.spin_until_future_complete(node, result, timeout_sec=30.0)
print('result:', result.result().result.message if result.done() else 'none', flush=True)
'''


def _environment():
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    env.setdefault('ROS_DOMAIN_ID', str(50 + os.getpid() % 50))
    return env


def _start(case, name='test_node', level='info'):
    code = textwrap.dedent(PROGRAM).format(case=case, name=name, level=level)
    return subprocess.Popen([sys.executable, '-c', code], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=_environment())


def _run(case, **kwargs):
    process = _start(case, **kwargs)
    stdout, stderr = process.communicate(timeout=60)
    return subprocess.CompletedProcess(process.args, process.returncode, stdout, stderr)


def test_refused_start_up_parameters_end_with_one_line_and_exit_code_2():
    done = _run('Refusing', name='placing_node')
    assert done.returncode == 2, done.stderr
    assert '[placing_node]: cannot start: top_k: expected int >= 1, got 0' in done.stderr
    assert 'Traceback' not in done.stderr


def test_the_refusals_traceback_is_logged_at_debug_level():
    done = _run('Refusing', level='debug')
    assert done.returncode == 2 and 'Traceback' in done.stderr, done.stderr


def test_a_bug_at_start_up_keeps_its_traceback():
    done = _run('Buggy')
    assert done.returncode == 1
    assert 'Traceback' in done.stderr and 'RuntimeError: a bug' in done.stderr


def _stop(case, *signals):
    """Start ``case``, send ``signals`` once it spins; (returncode, stdout, stderr)."""
    process = _start(case)
    try:
        assert process.stdout.readline().strip() == 'spinning'
        for number in signals:
            process.send_signal(number)
            time.sleep(0.3)
        stdout, stderr = process.communicate(timeout=30)
    finally:
        process.kill()
    return process.returncode, stdout, stderr


@pytest.mark.parametrize('number', [signal.SIGINT, signal.SIGTERM])
def test_a_stop_signal_destroys_the_node_and_shuts_rclpy_down(number):
    returncode, stdout, stderr = _stop('Interrupted', number)
    assert returncode == 0, stderr
    assert 'Traceback' not in stderr, stderr
    assert stdout.split() == ['destroyed', 'after:', 'ok'], stdout


def test_a_callback_running_at_the_stop_finishes_and_publishes():
    """rclpy's own SIGINT handler invalidated the context first: the publish failed, and a
    message taken after destroy_node printed 'The following exception was never retrieved'."""
    returncode, stdout, stderr = _stop('Working', signal.SIGINT)
    assert returncode == 0, stderr
    assert stderr == '', stderr
    assert stdout.split() == ['published', 'destroyed', 'after:', 'ok'], stdout


def test_a_node_is_told_of_the_stop_before_its_running_callbacks_finish():
    returncode, stdout, stderr = _stop('Told', signal.SIGINT)
    assert returncode == 0, stderr
    assert stdout.split() == ['told', 'published', 'destroyed', 'after:', 'ok'], stdout


def test_a_failing_stop_hook_is_logged_and_the_callbacks_still_finish():
    returncode, stdout, stderr = _stop('ToldBadly', signal.SIGINT)
    assert returncode == 0, stderr
    assert 'on_stop_requested failed' in stderr and 'a bug in the hook' in stderr, stderr
    assert stdout.split() == ['published', 'destroyed', 'after:', 'ok'], stdout


def test_a_second_signal_ends_the_process_at_once():
    returncode, stdout, stderr = _stop('Working', signal.SIGINT, signal.SIGINT)
    assert returncode == -signal.SIGINT, (returncode, stderr)
    assert 'published' not in stdout, stdout


def test_an_action_goal_executing_at_the_stop_sends_its_result():
    """rclpy sends a goal's result from a task the goal's end hands the executor: with the
    stop loop ended, the goal was computed to its end and its client got no result."""
    pytest.importorskip('scene_interfaces', reason='source ros2_ws/env.sh')
    process = _start('Acting')
    client = None
    try:
        assert process.stdout.readline().strip() == 'spinning'
        client = subprocess.Popen([sys.executable, '-c', ACTION_CLIENT], stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, text=True, env=_environment())
        assert process.stdout.readline().strip() == 'executing'
        # the client asks for the result once the goal is accepted; a result request that
        # comes after the stop is not taken (no new request is), so the stop comes after it
        assert client.stdout.readline().strip() == 'requested'
        time.sleep(1.0)
        process.send_signal(signal.SIGINT)
        stdout, stderr = process.communicate(timeout=30)
        answer, client_errors = client.communicate(timeout=60)
    finally:
        for proc in (process, client):
            if proc is not None:
                proc.kill()
    assert process.returncode == 0, stderr
    assert 'Traceback' not in stderr and 'never retrieved' not in stderr, stderr
    assert stdout.split() == ['destroyed', 'after:', 'ok'], stdout
    assert answer.strip() == 'result: finished', (answer, client_errors)


@pytest.mark.parametrize('case, at_once', [('Exclusive', 1), ('Reentrant', 2)])
def test_callback_groups_keep_their_meaning(case, at_once):
    # the spin is run_node's own: a mutually exclusive group still runs one callback at a
    # time, a reentrant one as many as there are threads (2)
    done = _run(case)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[0] == f'at once: {at_once}', done.stdout


def test_an_exception_in_a_callback_still_ends_the_node():
    # as rclpy's executors do (callback_guard.py's premise): re-raised from the spin
    done = _run('Failing')
    assert done.returncode == 1, done.stderr
    assert 'Traceback' in done.stderr and 'RuntimeError: a callback bug' in done.stderr


def test_a_signal_after_the_node_is_destroyed_triggers_nothing():
    done = _run('SignalledLate')
    assert done.returncode == 1, done.stderr
    assert 'RuntimeError: a callback bug' in done.stderr
    assert 'Exception in thread' not in done.stderr, done.stderr


def test_a_shutdown_from_outside_ends_the_node_with_exit_code_1():
    # the spin made its next wait set on the shut-down context: an RCLError traceback ('the
    # given context is not valid'), twice, instead of the external shutdown's exit code 1
    done = _run('External')
    assert done.returncode == 1, done.stderr
    assert 'Traceback' not in done.stderr, done.stderr
    assert done.stdout.split() == ['destroyed'], done.stdout
