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
import time

import rclpy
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


run_node({case}, '{name}', args=['prog', '--ros-args', '--log-level', '{level}'])
print('after: ok' if not rclpy.ok() else 'after: still initialised', flush=True)
'''


def _start(case, name='test_node', level='info'):
    code = textwrap.dedent(PROGRAM).format(case=case, name=name, level=level)
    return subprocess.Popen([sys.executable, '-c', code], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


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


def test_a_second_signal_ends_the_process_at_once():
    returncode, stdout, stderr = _stop('Working', signal.SIGINT, signal.SIGINT)
    assert returncode == -signal.SIGINT, (returncode, stderr)
    assert 'published' not in stdout, stdout
